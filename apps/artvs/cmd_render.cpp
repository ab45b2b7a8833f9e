// artvs render: one simulated view of the poster scene as PNG (and optionally its depth as .npy), for debugging
// and figures.
#include <iostream>
#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/error.h"
#include "artvs/core/npy.h"
#include "artvs/core/random.h"
#include "artvs/simulation/cluttered_scene.h"
#include "artvs/simulation/perturbation.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "commands.h"

namespace artvs::cli {

namespace {

struct RenderOptions {
  std::string poster;  // empty: the default poster
  int pose_index = -1;
  int trials = 500;
  bool desired = false;
  bool perturb = false;
  uint64_t seed = 0;
  std::string overflow = "wrap";
  std::string out, depth_out;
  int clutter = -1;  // >= 0: the cluttered scene of this seed instead of the poster
};

void renderView(const RenderOptions& options) {
  PosterScene scene = loadPosterScene(options.poster);
  Pose wMc = desiredCameraPose();
  if (!options.desired) {
    PoseSamplerParams params;
    params.count = options.trials;
    const auto poses = sampleInitialPoses(params);
    if (options.pose_index < 0 || options.pose_index >= options.trials)
      throw Error("--pose-index must lie in 0 .. " + std::to_string(options.trials - 1));
    wMc = poses[static_cast<size_t>(options.pose_index)].wMc;
  }
  if (options.perturb) {
    PerturbationParams params;
    if (options.overflow == "wrap") params.overflow = Overflow::Wrap;
    else if (options.overflow == "clip") params.overflow = Overflow::Clip;
    else throw Error("--overflow must be wrap or clip, got '" + options.overflow + "'");
    // Trial I's texture under `artvs sim --perturb --seed S`: a failing trial's start view can be looked at.
    Rng rng(perturbationSeed(options.seed, options.desired ? 0 : options.pose_index));
    scene.texture = perturbTexture(scene.texture, rng, params);
  }
  RenderedFrame frame;
  if (options.clutter >= 0) {
    const ClutteredRenderer renderer(makeClutteredScene(static_cast<uint64_t>(options.clutter)), simulationCamera());
    ClutteredFrame f = renderer.render(wMc);
    for (size_t i = 0; i < f.boxes.size(); ++i)
      std::cout << "object " << i << (i == 0 ? " (target)" : "") << ": box " << f.boxes[i] << ", visible "
                << f.visible[i] << "\n";
    frame = {f.image, f.depth, cv::Mat()};
  } else {
    frame = Renderer(scene, simulationCamera()).render(wMc);
  }
  if (!cv::imwrite(options.out, frame.image)) throw Error("cannot write image '" + options.out + "'");
  if (!options.depth_out.empty()) {
    writeNpy(options.depth_out, {static_cast<size_t>(frame.depth.rows), static_cast<size_t>(frame.depth.cols)},
             frame.depth.ptr<float>());
  }
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("render", "Render one simulated view of the poster scene as PNG");
  auto options = std::make_shared<RenderOptions>();
  cmd->add_option("--poster", options->poster, "poster image (default: the Solvay 1927 photograph)");
  auto* index = cmd->add_option("--pose-index", options->pose_index, "initial pose I of the benchmark set");
  cmd->add_option("--trials", options->trials, "N of the pose set (default 500)")->needs(index);
  auto* desired = cmd->add_flag("--desired", options->desired, "the desired (goal) view");
  desired->excludes(index);
  auto* perturb = cmd->add_flag("--perturb", options->perturb, "perturb the texture (SIMULATION.md)");
  cmd->add_option("--seed", options->seed,
                  "run seed of `artvs sim`: the texture is perturbed as in trial I (trial 0 with --desired)")
      ->needs(perturb);
  cmd->add_option("--overflow", options->overflow, "8-bit conversion: wrap (reference) or clip")->needs(perturb);
  cmd->add_option("--clutter", options->clutter, "render the cluttered scene of this seed (ROI mode) instead")
      ->excludes(perturb);
  cmd->add_option("--out", options->out, "output PNG")->required();
  cmd->add_option("--depth-out", options->depth_out, "depth in metres as float32 .npy (NaN: no ground)");
  cmd->callback([options] {
    if (!options->desired && options->pose_index < 0)
      throw CLI::ValidationError("render", "give --desired or --pose-index");
    renderView(*options);
  });
}

}  // namespace artvs::cli
