#include "commands.h"

namespace artvs::cli {

void addReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs report: not yet implemented", 2); });
}

}  // namespace artvs::cli
