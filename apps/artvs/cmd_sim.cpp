#include "commands.h"

namespace artvs::cli {

void addSimCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs sim: not yet implemented", 2); });
}

}  // namespace artvs::cli
