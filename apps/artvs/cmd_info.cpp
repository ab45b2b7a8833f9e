#include "commands.h"

namespace artvs::cli {

void addInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs info: not yet implemented", 2); });
}

}  // namespace artvs::cli
