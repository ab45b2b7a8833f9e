// What the rotation alignment options, the coarse match filter, the tiled match refinement, the coarse phase at
// 512 x 512 and the robust control law cost with the built-in backbone (issue 25). Alignment runs once per run, so
// it is set against one servo iteration; the filter and the refinement run every coarse or tiled iteration, so each
// is set against the same iteration without it (the target: at most +10 %); the coarse input size is a setting, set
// against both phases at their defaults. One rendered benchmark pose of the default poster, single-threaded, every
// case timed in this run (ratios, not absolute times, are the figures).
//
// Usage: bench_alignment [--repeats N]
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <vector>

#include "artvs/backbone/backbone.h"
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
  const Frame desired{renderer.render(desiredCameraPose()).image, cv::Mat(), std::nullopt};
  PoseSamplerParams sampler;
  const RenderedFrame current_view = renderer.render(sampleInitialPoses(sampler)[0].wMc);
  const Frame current{current_view.image, cv::Mat(), std::nullopt};
  BackboneOptions one_thread;
  one_thread.threads = 1;
  std::shared_ptr<Backbone> coarse = openBackbone("builtin", one_thread);
  std::shared_ptr<Backbone> tiles = openBackbone("builtin-centred", one_thread);

  const auto method = [&](const std::string& alignment, MatchFilter filter, Phase phase, bool refine = false,
                          int coarse_side = 0) {
    VitMethodParams p;
    applyAlignmentPreset(alignment, p);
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
  auto tiled = method("paper", MatchFilter::None, Phase::Tiled);
  auto refined = method("paper", MatchFilter::None, Phase::Tiled, true);
  tiled->match(current);  // caches the desired tiles
  refined->match(current);

  const double align_paper = medianSeconds(repeats, [&] { paper->alignRotation(current); });
  const double align_fine = medianSeconds(repeats, [&] { fine->alignRotation(current); });
  const double coarse_plain = medianSeconds(3 * repeats, [&] { paper->match(current); });
  const double coarse_filtered = medianSeconds(3 * repeats, [&] { filtered->match(current); });
  const double coarse_at_512 = medianSeconds(3 * repeats, [&] { coarse512->match(current); });
  const double tiled_step = medianSeconds(repeats, [&] { tiled->match(current); });
  const double tiled_refined = medianSeconds(repeats, [&] { refined->match(current); });
  // The control law on one tiled iteration's matches, plain and robust (Tukey weights): per iteration as well.
  const Correspondences tiled_matches = tiled->match(current).matches;
  IbvsParams robust_params;
  robust_params.robust = true;
  IbvsController plain_law(simulationCamera()), robust_law(simulationCamera(), robust_params);
  const double law_plain = medianSeconds(50 * repeats, [&] { plain_law.update(tiled_matches, current_view.depth); });
  const double law_robust = medianSeconds(50 * repeats, [&] { robust_law.update(tiled_matches, current_view.depth); });

  std::printf("built-in backbone, one thread, pose 0 of the default poster, medians of %d runs\n", repeats);
  std::printf("alignment paper (4 x 90 deg at 256):              %8.1f ms  (once per run)\n", 1e3 * align_paper);
  std::printf("alignment fine (12 x 30 deg, consistent, 512):    %8.1f ms  (once per run) = %.1f x paper\n",
              1e3 * align_fine, align_fine / align_paper);
  std::printf("coarse iteration, method only:                    %8.2f ms\n", 1e3 * coarse_plain);
  std::printf("coarse iteration with match_filter homography:    %8.2f ms  = %.3f x without\n", 1e3 * coarse_filtered,
              coarse_filtered / coarse_plain);
  std::printf("coarse iteration at 512 x 512 (size 512):         %8.2f ms  = %.3f x at 256, %.3f x a tiled one\n",
              1e3 * coarse_at_512, coarse_at_512 / coarse_plain, coarse_at_512 / tiled_step);
  std::printf("tiled iteration (6 x 6), method only:             %8.2f ms\n", 1e3 * tiled_step);
  std::printf("tiled iteration with refine_matches:              %8.2f ms  = %.3f x without\n", 1e3 * tiled_refined,
              tiled_refined / tiled_step);
  std::printf("IBVS law on its %zu matches, plain:                %8.3f ms\n", tiled_matches.size(), 1e3 * law_plain);
  std::printf("IBVS law, robust_control (Tukey weights):         %8.3f ms  = %.2f x plain, +%.5f x a tiled iteration\n",
              1e3 * law_robust, law_robust / law_plain, (law_robust - law_plain) / tiled_step);
  std::printf("fine alignment in coarse iterations:              %8.1f\n", align_fine / coarse_plain);
  return 0;
}
