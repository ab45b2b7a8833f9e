#include "commands.h"

namespace artvs::cli {

void addPosesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("poses", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs poses: not yet implemented", 2); });
}

}  // namespace artvs::cli
