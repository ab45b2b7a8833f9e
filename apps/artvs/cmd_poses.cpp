// artvs poses: the benchmark's initial camera poses (SIMULATION.md "Initial poses") as CSV.
#include <fstream>
#include <iomanip>
#include <iostream>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"
#include "commands.h"

namespace artvs::cli {

namespace {

struct PosesOptions {
  int trials = 500;
  int first = 0;  // 0: all of them
  std::string out;
};

void writePosesCsv(const PosesOptions& options, std::ostream& os) {
  PoseSamplerParams params;
  params.count = options.trials;
  const auto poses = sampleInitialPoses(params);
  if (options.first < 0 || options.first > options.trials)
    throw Error("--first must lie in 0 .. --trials (" + std::to_string(options.trials) + ")");
  const int count = options.first > 0 ? options.first : options.trials;
  const Pose desired = desiredCameraPose();
  os << "index,x,y,z,r00,r01,r02,r10,r11,r12,r20,r21,r22,et0_cm,er0_deg\n" << std::setprecision(17);
  for (int i = 0; i < count; ++i) {
    const Pose& wMc = poses[static_cast<size_t>(i)].wMc;
    os << i;
    for (int k = 0; k < 3; ++k) os << ',' << wMc.translation()[k];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) os << ',' << wMc.linear()(r, c);
    os << ',' << translationErrorCm(wMc, desired) << ',' << rotationErrorDeg(wMc, desired) << '\n';
  }
}

}  // namespace

void addPosesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "poses",
      "The benchmark's initial poses as CSV: world position and row-major world-from-camera rotation of "
      "the optical frame, and the initial errors against the desired pose");
  auto options = std::make_shared<PosesOptions>();
  cmd->add_option("--trials", options->trials, "N, a positive multiple of 4; the set depends on N (default 500)");
  cmd->add_option("--first", options->first, "only the first M poses of the N");
  cmd->add_option("--out", options->out, "CSV file (default: standard output)");
  cmd->callback([options] {
    if (options->out.empty()) {
      writePosesCsv(*options, std::cout);
      return;
    }
    std::ofstream file(options->out);
    if (!file) throw Error("cannot write '" + options->out + "'");
    writePosesCsv(*options, file);
    if (!file) throw Error("failed writing '" + options->out + "'");
  });
}

}  // namespace artvs::cli
