#include "commands.h"

namespace artvs::cli {

void addRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "(not yet implemented)");
  cmd->callback([] { throw CLI::RuntimeError("artvs render: not yet implemented", 2); });
}

}  // namespace artvs::cli
