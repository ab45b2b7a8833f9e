#include "commands.h"

namespace artvs::cli {

void addServoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("servo", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs servo: not yet implemented", 2); });
}

}  // namespace artvs::cli
