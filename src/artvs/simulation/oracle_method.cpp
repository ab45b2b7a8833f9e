#include "artvs/simulation/oracle_method.h"

#include <cmath>
#include <limits>

#include "artvs/core/error.h"

namespace artvs {

OracleMethod::OracleMethod(const PosterScene& scene, const CameraIntrinsics& camera, int points)
    : width_m_(scene.width_m), height_m_(scene.height_m), poster_z_(scene.poster_z), camera_(camera), count_(points) {}

void OracleMethod::setDesired(const Frame& desired, uint64_t seed) {
  if (!desired.ground_truth_wMc) throw Error("oracle method needs the ground-truth pose of the desired frame");
  desired_wMc_ = *desired.ground_truth_wMc;
  Rng rng(seed);
  points_.clear();
  for (int i = 0; i < count_; ++i)
    points_.emplace_back(rng.uniform(-height_m_ / 2, height_m_ / 2), rng.uniform(-width_m_ / 2, width_m_ / 2),
                         poster_z_);
}

std::vector<std::pair<bool, Eigen::Vector2d>> OracleMethod::project(const Pose& wMc) const {
  const Pose cMw = wMc.inverse();
  std::vector<std::pair<bool, Eigen::Vector2d>> out;
  for (const auto& X : points_) {
    const Eigen::Vector3d p = cMw * X;
    if (p.z() <= 1e-6) {
      out.emplace_back(false, Eigen::Vector2d::Zero());
      continue;
    }
    const Eigen::Vector2d uv = camera_.project(p);
    const bool inside = uv.x() >= 0 && uv.y() >= 0 && uv.x() <= camera_.width - 1 && uv.y() <= camera_.height - 1;
    out.emplace_back(inside, uv);
  }
  return out;
}

std::optional<RotationAlignment> OracleMethod::alignRotation(const Frame& current) {
  if (!current.ground_truth_wMc) throw Error("oracle method needs the ground-truth pose of the current frame");
  const auto cur = project(*current.ground_truth_wMc), des = project(desired_wMc_);
  const Eigen::Vector2d centre(camera_.cx, camera_.cy);
  RotationAlignment out;
  double best_err = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 360; a += 90) {
    // Rotating the image by a (from x towards y) maps p to c + R(a) (p - c).
    const Eigen::Rotation2Dd R(a * M_PI / 180.0);
    double sum = 0;
    int n = 0;
    for (size_t i = 0; i < cur.size(); ++i) {
      if (!des[i].first) continue;
      sum += (centre + R * (cur[i].second - centre) - des[i].second).norm();
      ++n;
    }
    const double err = n ? sum / n : std::numeric_limits<double>::infinity();
    out.candidates.push_back({static_cast<double>(a), n ? -err : -1.0, n});  // score: minus the mean pixel error
    if (err < best_err) {
      best_err = err;
      out.angle = a;
    }
  }
  return out;
}

MethodStep OracleMethod::match(const Frame& current) {
  if (!current.ground_truth_wMc) throw Error("oracle method needs the ground-truth pose of the current frame");
  const auto cur = project(*current.ground_truth_wMc), des = project(desired_wMc_);
  MethodStep step;
  for (size_t i = 0; i < cur.size(); ++i) {
    if (!cur[i].first || !des[i].first) continue;
    Correspondence c;
    c.current = cur[i].second;
    c.desired = des[i].second;
    c.score = 1.0;
    step.matches.push_back(c);
  }
  step.candidates = static_cast<int>(step.matches.size());
  return step;
}

MethodMakers simulationMethods(const PosterScene& scene, const CameraIntrinsics& camera) {
  return {{"oracle", [scene, camera](const MethodConfig& c) -> std::unique_ptr<ServoMethod> {
             return std::make_unique<OracleMethod>(scene, camera, c.vit.matches);
           }}};
}

}  // namespace artvs
