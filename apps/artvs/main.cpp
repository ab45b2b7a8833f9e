// The `artvs` command-line program: a thin layer over the library, one subcommand per file.
#include <exception>
#include <iostream>

#include <spdlog/spdlog.h>

#include "artvs/core/error.h"
#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"ART-VS: adaptive resolution tiling for ViT visual servoing"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "artvs 0.1.0");
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "debug logging");
  app.parse_complete_callback([&] { spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::info); });
  artvs::cli::addPosesCommand(app);
  artvs::cli::addSimCommand(app);
  artvs::cli::addReportCommand(app);
  artvs::cli::addExtractCommand(app);
  artvs::cli::addInfoCommand(app);
  artvs::cli::addServoCommand(app);
  artvs::cli::addRenderCommand(app);
  artvs::cli::addTrackBenchCommand(app);
  artvs::cli::addDetectCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const artvs::Error& e) {
    std::cerr << "artvs: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "artvs: unexpected error: " << e.what() << "\n";
    return 3;
  }
  return 0;
}
