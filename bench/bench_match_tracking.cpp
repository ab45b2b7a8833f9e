// The multi-rate loop's per-frame cost at 1440 x 1080 (docs/camera-rate.md): carrying N tracked matches to a new
// frame (grey conversion, forward and backward pyramidal LK), for N = 24, 48, 96, and bringing a refresh forward
// through the 11 frames a 0.72 s computation spans at 15 Hz. Frames of the default poster along a servo approach
// (0.5 cm and 0.3 degrees between frames). Medians of repeated runs, printed beside the 66.7 ms frame period.
// Usage: bench_match_tracking [--repeats R]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "artvs/core/geometry.h"
#include "artvs/core/timer.h"
#include "artvs/servoing/match_tracking.h"
#include "artvs/simulation/oracle_method.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"

using namespace artvs;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 15;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
    else {
      std::fprintf(stderr, "usage: %s [--repeats R]\n", argv[0]);
      return 2;
    }
  }
  const PosterScene scene = loadPosterScene();
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(scene, camera);
  const Pose goal = desiredCameraPose();
  std::vector<cv::Mat> frames;
  std::vector<Pose> poses;
  for (int k = 0; k <= 12; ++k) {
    Pose p = rollAboutOpticalAxis(goal, 0.1 - 0.005 * k);
    p.translation() += Eigen::Vector3d(0.04 - 0.005 * k, 0.02 - 0.002 * k, 0.08 - 0.005 * k);
    poses.push_back(p);
    frames.push_back(renderer.render(p).image);
  }
  const RenderedFrame d = renderer.render(goal);
  std::printf("1440 x 1080 frames of the default poster, %d repeats, medians\n", repeats);
  std::printf("| points | carry to a new frame [ms] | of the frame period | kept | bring forward 11 frames [ms] |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const int n : {24, 48, 96}) {
    OracleMethod oracle(scene, camera, n);  // n ground-truth matches spread over the poster
    oracle.setDesired(Frame{d.image, d.depth, goal}, 1);
    const Correspondences m = oracle.match(Frame{frames[0], cv::Mat(), poses[0]}).matches;
    std::vector<double> carry, forward;
    size_t kept = 0;
    for (int r = 0; r < repeats; ++r) {
      MatchTracker t;
      t.addFrame(0, frames[0]);
      t.refresh(0, m);
      Stopwatch sw;
      t.addFrame(1, frames[1]);
      carry.push_back(sw.seconds());
      kept = t.matches().size();
      MatchTracker f;
      for (int k = 0; k <= 11; ++k) f.addFrame(k, frames[static_cast<size_t>(k)]);
      sw.restart();
      f.refresh(0, m);
      forward.push_back(sw.seconds());
    }
    const double c = median(carry);
    std::printf("| %d | %.2f | %.1f%% | %zu/%zu | %.1f |\n", n, 1e3 * c, 100 * c * 15.0, kept, m.size(),
                1e3 * median(forward));
  }
  return 0;
}
