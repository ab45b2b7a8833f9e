#pragma once
// The `oracle` method: 24 random poster points projected into both views with the ground-truth poses. Perfect
// correspondences validate the loop (renderer, law, integration, judging) independently of any matcher.
#include "artvs/core/random.h"
#include "artvs/servoing/method_factory.h"
#include "artvs/servoing/servo_method.h"
#include "artvs/simulation/scene.h"

namespace artvs {

class OracleMethod final : public ServoMethod {
 public:
  OracleMethod(const PosterScene& scene, const CameraIntrinsics& camera, int points = 24);
  std::string name() const override { return "oracle"; }
  void setDesired(const Frame& desired, uint64_t seed) override;
  // The multiple of 90 degrees that minimises the mean pixel error of the ground-truth points.
  std::optional<RotationAlignment> alignRotation(const Frame& current) override;
  MethodStep match(const Frame& current) override;

 private:
  // Projections of the world points into a camera at wMc; false where a point is behind it or outside the image.
  std::vector<std::pair<bool, Eigen::Vector2d>> project(const Pose& wMc) const;

  double width_m_, height_m_, poster_z_;
  CameraIntrinsics camera_;
  int count_;
  std::vector<Eigen::Vector3d> points_;
  Pose desired_wMc_ = Pose::Identity();
};

// The simulator's own methods, for MethodFactory: "oracle" (K = vit.matches ground-truth points of `scene`).
MethodMakers simulationMethods(const PosterScene& scene, const CameraIntrinsics& camera);

}  // namespace artvs
