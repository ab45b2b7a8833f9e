#pragma once
// Each subcommand of the `artvs` program lives in its own cmd_*.cpp and registers itself on the CLI11 app.
#include <CLI/CLI.hpp>

namespace artvs::cli {

void addPosesCommand(CLI::App& app);    // artvs poses: the benchmark's initial poses as CSV
void addSimCommand(CLI::App& app);      // artvs sim: simulated servoing trials -> JSONL
void addReportCommand(CLI::App& app);   // artvs report: Table I from JSONL files
void addExtractCommand(CLI::App& app);  // artvs extract: backbone features of one image -> .npy
void addInfoCommand(CLI::App& app);     // artvs info: architecture of a checkpoint
void addServoCommand(CLI::App& app);    // artvs servo: one servo step on the user's own images
void addRenderCommand(CLI::App& app);   // artvs render: a simulated view as PNG (debugging, figures)

}  // namespace artvs::cli
