#pragma once
// The default poster scene seen by the benchmark camera, built once per test binary: what the simulation tests servo
// in.
#include "artvs/simulation/poses.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

namespace artvs::testing {

struct PosterWorld {
  PosterScene scene = loadPosterScene();
  CameraIntrinsics camera = simulationCamera();
  Pose desired_wMc = desiredCameraPose();
  Renderer renderer{scene, camera};
  Frame desired() const {
    auto r = renderer.render(desired_wMc);
    return Frame{r.image, r.depth, desired_wMc};
  }
};

inline const PosterWorld& posterWorld() {
  static const PosterWorld w;
  return w;
}

}  // namespace artvs::testing
