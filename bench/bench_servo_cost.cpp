// Per-iteration cost and memory of the three ViT servoing configurations with random weights of the real
// DINOv3-S/16 or C-RADIOv3-B/16 size (speed does not depend on weight values; these runs never report servoing
// results):
//   coarse   ART-VS coarse phase: one 256 x 256 pass, global best buddies
//   tiled    ART-VS tiled phase: 36 tiles of 256 x 256 in one batch, tile-local best buddies
//   full     ViT-VS single pass at the full 1440 x 1072 (90 x 67 patches)
//   tiled-scheduled  the tiled phase with tile_schedule (tile_schedule.h): after a full pass, the tiles that fed
//            its kept matches plus a rotating share, a full pass every 10th (10 timed iterations: one cycle)
// Each case runs in its own child process so that its peak resident memory is its own; all in one run.
// Usage: bench_servo_cost [--coarse-fraction F] [--iterations N] [--precision f32|bf16] [--model dinov3|cradio]
//   F: share of ART-VS iterations spent in the coarse phase (from `artvs report`'s switch iteration / iterations).
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "artvs/backbone/vit_backbone.h"
#include "artvs/core/memory.h"
#include "artvs/core/timer.h"
#include "artvs/engine/vit_config.h"
#include "artvs/engine/vit_weights.h"
#include "artvs/servoing/ibvs.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"

using namespace artvs;

namespace {

struct CaseResult {
  double backbone_s = 0, matching_s = 0, control_s = 0;  // per iteration
  double peak_mb = 0;
  double workspace_mb = 0;  // scratch the method and its backbone keep between iterations
  int iterations = 0;
  double tiles = 0;  // tiles encoded per iteration
};

bool g_radio = false;  // --model cradio

CaseResult runCase(const std::string& name, int iterations, Precision precision) {
  const PosterScene scene = loadPosterScene();
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(scene, camera);
  const RenderedFrame d = renderer.render(desiredCameraPose());
  // A current view a few centimetres from the goal, as in the late servoing phases.
  Pose near = desiredCameraPose();
  near.translation() += Eigen::Vector3d(0.02, -0.015, 0.03);
  const RenderedFrame c = renderer.render(near);

  const ViTConfig config = g_radio ? cradioV3BaseConfig() : dinov3SmallConfig();
  BackboneOptions options;
  options.precision = precision;
  auto backbone = std::make_shared<ViTBackbone>(config, randomViTWeights(config, 1), options,
                                                g_radio ? "cradiov3-b16-random" : "dinov3-s16-random");
  VitMethodParams p;
  std::unique_ptr<ServoMethod> method;
  if (name == "full") {
    p.size = {1440, 1072};
    method = std::make_unique<VitVsMethod>(backbone, p);
  } else {
    if (name == "tiled" || name == "tiled-scheduled") p.phase = Phase::Tiled;
    p.tile_schedule = name == "tiled-scheduled";
    method = std::make_unique<ArtVsMethod>(backbone, p);
  }
  method->setDesired(Frame{d.image, d.depth, std::nullopt}, 1);
  IbvsController control(camera);
  const Frame current{c.image, c.depth, std::nullopt};
  method->match(current);  // warm-up; in the tiled case this also encodes and caches the desired tiles
  CaseResult r;
  for (int i = 0; i < iterations; ++i) {
    Stopwatch sw;
    const MethodStep step = method->match(current);
    const double total = sw.seconds();
    sw.restart();
    control.update(step.matches, current.depth);
    r.control_s += sw.seconds();
    r.backbone_s += step.detect_s;
    r.matching_s += total - step.detect_s;
    r.tiles += step.tiles;
  }
  r.iterations = iterations;
  r.backbone_s /= iterations;
  r.matching_s /= iterations;
  r.control_s /= iterations;
  r.tiles /= iterations;
  r.peak_mb = static_cast<double>(peakResidentBytes()) / (1024.0 * 1024.0);
  r.workspace_mb = static_cast<double>(method->workspaceBytes()) / (1024.0 * 1024.0);
  return r;
}

// Runs a case in a child process and reads its result back through a pipe.
CaseResult isolated(const std::string& name, int iterations, Precision precision) {
  int fds[2];
  if (pipe(fds) != 0) std::exit(1);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const CaseResult r = runCase(name, iterations, precision);
    if (write(fds[1], &r, sizeof r) != static_cast<ssize_t>(sizeof r)) _exit(2);
    _exit(0);
  }
  close(fds[1]);
  CaseResult r;
  const ssize_t n = read(fds[0], &r, sizeof r);
  int status = 0;
  waitpid(pid, &status, 0);
  close(fds[0]);
  if (n != static_cast<ssize_t>(sizeof r) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "case %s failed\n", name.c_str());
    std::exit(1);
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double coarse_fraction = 0.25;
  int iterations = 3;
  Precision precision = Precision::F32;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--coarse-fraction") && i + 1 < argc) coarse_fraction = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--iterations") && i + 1 < argc) iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--precision") && i + 1 < argc)
      precision = std::strcmp(argv[++i], "bf16") ? Precision::F32 : Precision::BF16;
    else if (!std::strcmp(argv[i], "--model") && i + 1 < argc &&
             (!std::strcmp(argv[i + 1], "cradio") || !std::strcmp(argv[i + 1], "dinov3")))
      g_radio = !std::strcmp(argv[++i], "cradio");
    else {
      std::fprintf(stderr,
                   "usage: %s [--coarse-fraction F] [--iterations N] [--precision f32|bf16] [--model dinov3|cradio]\n",
                   argv[0]);
      return 2;
    }
  }
  std::printf("%s random weights, %s, %d timed iterations per case (after one warm-up)\n",
              g_radio ? "C-RADIOv3-B/16" : "DINOv3-S/16", precision == Precision::F32 ? "f32" : "bf16", iterations);
  const char* names[] = {"coarse", "tiled", "full", "tiled-scheduled"};
  CaseResult r[4];
  for (int k = 0; k < 4; ++k) r[k] = isolated(names[k], k == 0 ? 5 * iterations : k == 3 ? 10 : iterations, precision);
  std::printf(
      "| case | backbone [ms] | matching [ms] | control [ms] | total [ms] | FPS | peak RSS [MB] | workspace [MB] |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  double total[4];
  for (int k = 0; k < 4; ++k) {
    total[k] = r[k].backbone_s + r[k].matching_s + r[k].control_s;
    std::printf("| %s | %.1f | %.1f | %.2f | %.1f | %.2f | %.0f | %.1f |\n", names[k], 1e3 * r[k].backbone_s,
                1e3 * r[k].matching_s, 1e3 * r[k].control_s, 1e3 * total[k], 1.0 / total[k], r[k].peak_mb,
                r[k].workspace_mb);
  }
  const double art = coarse_fraction * total[0] + (1 - coarse_fraction) * total[1];
  std::printf("ART-VS effective per-iteration time with %.0f%% coarse iterations: %.1f ms (%.2f FPS)\n",
              100 * coarse_fraction, 1e3 * art, 1.0 / art);
  std::printf("effective FPS ratio ART-VS / full-resolution ViT-VS: %.2f (paper, RTX 4060 Ti: over 13)\n",
              total[2] / art);
  std::printf("peak memory ratio ART-VS (tiled) / full-resolution: %.2f (paper, VRAM: 0.73)\n",
              std::max(r[0].peak_mb, r[1].peak_mb) / r[2].peak_mb);
  std::printf("tile-scheduled tiled iteration: %.1f tiles of %.0f, %.2fx cheaper than the all-tiles pass\n", r[3].tiles,
              r[1].tiles, total[1] / total[3]);
  if (g_radio)  // Table I: ART-VS AM-Radio-6x6 used 2778 MB of GPU memory (unperturbed row)
    std::printf("ART-VS peak memory against the paper's 2778 MB (AM-Radio-6x6, GPU): %.2f\n",
                std::max(r[0].peak_mb, r[1].peak_mb) / 2778.0);
  return 0;
}
