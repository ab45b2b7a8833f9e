// Per-iteration cost of the classical baselines on rendered 1440 x 1080 frames, split into detection (keypoints and
// descriptors), matching (ratio test / cross-check, top K) and control (IBVS law). Uses the Hollywood poster when
// ../shared is present, else the default poster.
#include <filesystem>

#include <benchmark/benchmark.h>

#include "artvs/core/timer.h"
#include "artvs/features/classical_matcher.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"

namespace {

using namespace artvs;

struct Views {
  CameraIntrinsics camera = simulationCamera();
  RenderedFrame desired, current;
  Views() {
    const std::string hollywood = std::string(ARTVS_SHARED_DIR) + "/benchmark/hollywood/poster.png";
    const PosterScene scene = loadPosterScene(std::filesystem::exists(hollywood) ? hollywood : "");
    const Renderer r(scene, camera);
    desired = r.render(desiredCameraPose());
    Pose near = desiredCameraPose();  // mid-trajectory view: 8 cm off, slightly rolled
    near.translation() += Eigen::Vector3d(0.05, -0.04, 0.05);
    near.linear() = near.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    current = r.render(near);
  }
};

const Views& views() {
  static const Views v;
  return v;
}

void BM_Classical(benchmark::State& state, ClassicalKind kind) {
  const Views& v = views();
  ClassicalMatcher matcher(kind);
  matcher.setDesired(v.desired.image);
  IbvsController control(v.camera);
  double detect = 0, match = 0, ctrl = 0;
  int matches = 0;
  for (auto _ : state) {
    ClassicalTiming t;
    const Correspondences c = matcher.match(v.current.image, &t);
    Stopwatch sw;
    benchmark::DoNotOptimize(control.update(c, v.current.depth));
    ctrl += sw.seconds();
    detect += t.detect_s;
    match += t.match_s;
    matches = static_cast<int>(c.size());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["detect_ms"] = 1e3 * detect / n;
  state.counters["match_ms"] = 1e3 * match / n;
  state.counters["control_ms"] = 1e3 * ctrl / n;
  state.counters["FPS"] = n / (detect + match + ctrl);
  state.counters["matches"] = matches;
}

}  // namespace

BENCHMARK_CAPTURE(BM_Classical, orb, artvs::ClassicalKind::Orb)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Classical, akaze, artvs::ClassicalKind::Akaze)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_CAPTURE(BM_Classical, sift, artvs::ClassicalKind::Sift)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK_MAIN();
