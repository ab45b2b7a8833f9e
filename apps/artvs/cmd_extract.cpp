#include "commands.h"

namespace artvs::cli {

void addExtractCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("extract", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs extract: not yet implemented", 2); });
}

}  // namespace artvs::cli
