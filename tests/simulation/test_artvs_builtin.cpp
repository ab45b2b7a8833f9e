#include <gtest/gtest.h>

#include "artvs/backbone/backbone.h"
#include "artvs/core/geometry.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/trial.h"

using namespace artvs;

// Easy poses: the benchmark's generator with a smaller box, inner circles and small rolls.
static std::vector<InitialPose> easyPoses() {
  PoseSamplerParams p;
  p.count = 8;
  p.box = {0.12, 0.12, 0.06};
  p.circle_step = 0.01;
  p.max_roll_deg = 10;
  return sampleInitialPoses(p);
}

TEST(EasyPoses, AreEasy) {
  const Pose desired = desiredCameraPose();
  for (const auto& p : easyPoses()) {
    EXPECT_LT(translationErrorCm(p.wMc, desired), 15.0);
    EXPECT_LT(rotationErrorDeg(p.wMc, desired), 30.0);
  }
}

TEST(ArtVsBuiltinSlow, ConvergesOnEasyPosesBelowOneCentimetre) {
  const PosterScene scene = loadPosterScene();
  const CameraIntrinsics camera = simulationCamera();
  const Pose desired_wMc = desiredCameraPose();
  const Renderer renderer(scene, camera);
  const RenderedFrame d = renderer.render(desired_wMc);
  const Frame desired{d.image, d.depth, desired_wMc};
  // The built-in default pairing of `artvs sim --backbone builtin`: plain coarse, centred tiles.
  std::shared_ptr<Backbone> backbone = openBackbone("builtin"), tiles = openBackbone("builtin-centred");
  TrialConfig cfg;
  cfg.max_iterations = 400;
  const auto poses = easyPoses();
  for (size_t i = 0; i < 4; ++i) {
    ArtVsMethod method(backbone, {}, tiles);
    const TrialResult r = runTrial(method, desired, desired_wMc, renderer, poses[i].wMc, i, cfg);
    EXPECT_TRUE(r.converged) << "pose " << i << ": " << r.stop_reason << ", et " << r.et_cm << " cm, rotation "
                             << r.rotation_deg << ", iterations " << r.iterations;
    EXPECT_LT(r.et_cm, 1.0) << "pose " << i;
    EXPECT_GE(r.switch_iteration, 0) << "pose " << i << " never reached the tiled phase";
  }
}
