// What the rotation alignment options, the coarse match filter, the tiled match refinement, the coarse phase at
// 512 x 512, the armed coarse fallback, the alignment at 1024 (and rescored) and the robust control law cost with
// the built-in backbone (issue 25). Alignment runs once per run, so it is set against one servo iteration; the
// filter, the refinement and the armed fallback run every coarse or tiled iteration, so each is set against the
// same iteration without it (the target: at most +10 %); the coarse input size is a setting, set against both
// phases at their defaults. One rendered benchmark pose of the default poster, single-threaded, every case timed in
// this run (ratios, not absolute times, are the figures).
//
// Usage: bench_alignment [--repeats N]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <utility>
#include <vector>

#include "artvs/backbone/backbone.h"
#include "artvs/core/geometry.h"
#include "artvs/core/timer.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

// Median seconds of `repeats` calls.
double medianSeconds(int repeats, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < repeats; ++i) {
    Stopwatch sw;
    f();
    t.push_back(sw.seconds());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Medians of `repeats` calls of f and of g, the calls alternating so that a change of the machine's load hits both.
std::pair<double, double> medianSecondsInterleaved(int repeats, const std::function<void()>& f,
                                                   const std::function<void()>& g) {
  std::vector<double> tf, tg;
  for (int i = 0; i < repeats; ++i) {
    Stopwatch sw;
    f();
    tf.push_back(sw.seconds());
    sw.restart();
    g();
    tg.push_back(sw.seconds());
  }
  std::sort(tf.begin(), tf.end());
  std::sort(tg.begin(), tg.end());
  return {tf[tf.size() / 2], tg[tg.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 7;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::max(1, std::atoi(argv[++i]));
  if (!std::filesystem::exists(defaultPosterPath())) {
    std::fprintf(stderr, "bench_alignment: the default poster (visp-images-data) is not installed\n");
    return 2;
  }
  const Renderer renderer(loadPosterScene(), simulationCamera());
  // Depth and intrinsics ride along for the depth-rectified alignment; the other settings do not read them.
  const RenderedFrame desired_view = renderer.render(desiredCameraPose());
  Frame desired{desired_view.image, desired_view.depth, std::nullopt};
  desired.camera = simulationCamera();
  PoseSamplerParams sampler;
  const Pose start_wMc = sampleInitialPoses(sampler)[0].wMc;
  const RenderedFrame start_view = renderer.render(start_wMc);
  Frame current{start_view.image, start_view.depth, std::nullopt};  // alignment's input
  current.camera = simulationCamera();
  BackboneOptions one_thread;
  one_thread.threads = 1;
  std::shared_ptr<Backbone> coarse = openBackbone("builtin", one_thread);
  std::shared_ptr<Backbone> tiles = openBackbone("builtin-centred", one_thread);

  const auto method = [&](const std::string& alignment, MatchFilter filter, Phase phase, bool refine = false,
                          int coarse_side = 0, int fallback_side = 0, int align_side = 0) {
    VitMethodParams p;
    applyAlignmentPreset(alignment, p);
    if (align_side > 0) p.align_size = align_side;
    p.coarse_fallback_size = fallback_side;
    p.coarse_fallback_after = 1 << 30;  // armed, never due: the cost of a run whose native pass works
    p.size = {coarse_side, coarse_side};
    p.match_filter = filter;
    p.phase = phase;
    p.refine_matches = refine;
    auto m = std::make_unique<ArtVsMethod>(coarse, p, tiles);
    m->setDesired(desired, 1);
    return m;
  };
  auto paper = method("paper", MatchFilter::None, Phase::Coarse);
  auto fine = method("fine", MatchFilter::None, Phase::Coarse);
  auto filtered = method("paper", MatchFilter::Homography, Phase::Coarse);
  auto coarse512 = method("paper", MatchFilter::None, Phase::Coarse, false, 512);
  auto armed = method("paper", MatchFilter::None, Phase::Coarse, false, 0, 512);
  auto fine1024 = method("fine", MatchFilter::None, Phase::Coarse, false, 0, 0, 1024);
  auto rescored = method("fine-1024-rescored", MatchFilter::None, Phase::Coarse);
  auto rectified = method("fine-1024-rectified", MatchFilter::None, Phase::Coarse);
  if (rectified->alignRotation(current)->rectified_tilt < 0) {
    std::fprintf(stderr, "bench_alignment: the rectified alignment did not rectify pose 0\n");
    return 1;
  }
  auto tiled = method("paper", MatchFilter::None, Phase::Tiled);
  auto refined = method("paper", MatchFilter::None, Phase::Tiled, true);
  // The servo iterations see the view after the alignment's roll, as in a run (before it, the native pass of this
  // pose finds almost no best buddies and the armed fallback would take over).
  const double roll_deg = fine->alignRotation(current)->angle;
  const RenderedFrame current_view = renderer.render(rollAboutOpticalAxis(start_wMc, -roll_deg * M_PI / 180.0));
  const Frame servo{current_view.image, cv::Mat(), std::nullopt};
  if (armed->match(servo).coarse_fallback) {
    std::fprintf(stderr, "bench_alignment: the native pass failed on the aligned view; the armed case is void\n");
    return 1;
  }
  tiled->match(servo);  // caches the desired tiles
  refined->match(servo);

  const double align_paper = medianSeconds(repeats, [&] { paper->alignRotation(current); });
  const double align_fine = medianSeconds(repeats, [&] { fine->alignRotation(current); });
  const auto [align_fine_1024, align_rescored] = medianSecondsInterleaved(
      std::max(1, repeats / 2), [&] { fine1024->alignRotation(current); }, [&] { rescored->alignRotation(current); });
  const auto [align_rescored_b, align_rectified] = medianSecondsInterleaved(
      std::max(1, repeats / 2), [&] { rescored->alignRotation(current); }, [&] { rectified->alignRotation(current); });
  // Each per-iteration option timed against its baseline call by call (the ratios are the figures).
  const auto [coarse_plain, coarse_filtered] = medianSecondsInterleaved(
      3 * repeats, [&] { paper->match(servo); }, [&] { filtered->match(servo); });
  const auto [coarse_plain_b, coarse_at_512] = medianSecondsInterleaved(
      3 * repeats, [&] { paper->match(servo); }, [&] { coarse512->match(servo); });
  const auto [coarse_plain_c, coarse_armed] = medianSecondsInterleaved(
      3 * repeats, [&] { paper->match(servo); }, [&] { armed->match(servo); });
  const auto [tiled_step, tiled_refined] = medianSecondsInterleaved(
      repeats, [&] { tiled->match(servo); }, [&] { refined->match(servo); });
  // The control law on one tiled iteration's matches, plain and robust (Tukey weights): per iteration as well.
  const Correspondences tiled_matches = tiled->match(servo).matches;
  IbvsParams robust_params;
  robust_params.robust = true;
  IbvsParams model_params = robust_params;
  model_params.robust_residual = RobustResidual::Model;
  IbvsController plain_law(simulationCamera()), robust_law(simulationCamera(), robust_params),
      model_law(simulationCamera(), model_params);
  const double law_plain = medianSeconds(50 * repeats, [&] { plain_law.update(tiled_matches, current_view.depth); });
  const double law_robust = medianSeconds(50 * repeats, [&] { robust_law.update(tiled_matches, current_view.depth); });
  const double law_model = medianSeconds(50 * repeats, [&] { model_law.update(tiled_matches, current_view.depth); });

  std::printf("built-in backbone, one thread, pose 0 of the default poster, medians of %d runs\n", repeats);
  std::printf("alignment paper (4 x 90 deg at 256):              %8.1f ms  (once per run)\n", 1e3 * align_paper);
  std::printf("alignment fine (12 x 30 deg, consistent, 512):    %8.1f ms  (once per run) = %.1f x paper\n",
              1e3 * align_fine, align_fine / align_paper);
  std::printf("alignment fine at 1024 x 1024 (align_size 1024):  %8.1f ms  (once per run) = %.1f x paper\n",
              1e3 * align_fine_1024, align_fine_1024 / align_paper);
  std::printf("alignment fine-1024-rescored (3 rescored at 1024): %8.1f ms  (once per run) = %.3f x fine at 1024\n",
              1e3 * align_rescored, align_rescored / align_fine_1024);
  std::printf("alignment fine-1024-rectified (rescored, rectified): %6.1f ms  (once per run) = %.3f x rescored\n",
              1e3 * align_rectified, align_rectified / align_rescored_b);
  std::printf("coarse iteration, method only:                    %8.2f ms\n", 1e3 * coarse_plain);
  std::printf("coarse iteration with match_filter homography:    %8.2f ms  = %.3f x without\n", 1e3 * coarse_filtered,
              coarse_filtered / coarse_plain);
  std::printf("coarse iteration at 512 x 512 (size 512):         %8.2f ms  = %.3f x at 256, %.3f x a tiled one\n",
              1e3 * coarse_at_512, coarse_at_512 / coarse_plain_b, coarse_at_512 / tiled_step);
  std::printf("coarse iteration, coarse_fallback_size 512 armed:  %8.2f ms  = %.3f x without (native pass works)\n",
              1e3 * coarse_armed, coarse_armed / coarse_plain_c);
  std::printf("tiled iteration (6 x 6), method only:             %8.2f ms\n", 1e3 * tiled_step);
  std::printf("tiled iteration with refine_matches:              %8.2f ms  = %.3f x without\n", 1e3 * tiled_refined,
              tiled_refined / tiled_step);
  std::printf("IBVS law on its %zu matches, plain:                %8.3f ms\n", tiled_matches.size(), 1e3 * law_plain);
  std::printf("IBVS law, robust_control (Tukey weights):         %8.3f ms  = %.2f x plain, +%.5f x a tiled iteration\n",
              1e3 * law_robust, law_robust / law_plain, (law_robust - law_plain) / tiled_step);
  std::printf(
      "IBVS law, robust_residual model (3 refits):       %8.3f ms  = %.2f x plain, +%.5f x a tiled iteration, "
      "+%.5f x a coarse one\n",
      1e3 * law_model, law_model / law_plain, (law_model - law_plain) / tiled_step,
      (law_model - law_plain) / coarse_plain);
  std::printf("fine alignment in coarse iterations:              %8.1f\n", align_fine / coarse_plain);
  return 0;
}
