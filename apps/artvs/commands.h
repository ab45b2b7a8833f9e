#pragma once
// Each subcommand of the `artvs` program lives in its own cmd_*.cpp and registers itself on the CLI11 app.
#include <string>

#include <CLI/CLI.hpp>

#include "artvs/backbone/backbone.h"
#include "artvs/servoing/method_factory.h"

namespace artvs::cli {

// The backbone flags --pos-interp, --precision and --threads of the commands that open a backbone (extract, servo),
// as text until parsed by backboneOptions(); `artvs sim` takes the same keys through its settings table.
struct BackboneFlags {
  std::string pos_interp, precision;  // precision empty: f32 for extract, the machine's for servo
  int threads = 0;
};
void addBackboneFlags(CLI::App* cmd, BackboneFlags& flags);
BackboneOptions backboneOptions(const BackboneFlags& flags);
// The one line on stderr at start of sim and servo saying which precision the ViT engine computes in and why;
// nothing for methods without it (the built-in backbones, classical methods).
void announcePrecision(const MethodConfig& config, bool named);

void addPosesCommand(CLI::App& app);       // artvs poses: the benchmark's initial poses as CSV
void addSimCommand(CLI::App& app);         // artvs sim: simulated servoing trials -> JSONL
void addReportCommand(CLI::App& app);      // artvs report: Table I from JSONL files
void addExtractCommand(CLI::App& app);     // artvs extract: backbone features of one image -> .npy
void addInfoCommand(CLI::App& app);        // artvs info: architecture of a checkpoint
void addServoCommand(CLI::App& app);       // artvs servo: one servo step on the user's own images
void addRenderCommand(CLI::App& app);      // artvs render: a simulated view as PNG (debugging, figures)
void addTrackBenchCommand(CLI::App& app);  // artvs track-bench: the ROI tracking benchmark
void addDetectCommand(CLI::App& app);      // artvs detect: the built-in target detector, once or served

}  // namespace artvs::cli
