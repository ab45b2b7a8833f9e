#include "artvs/simulation/poses.h"

#include <cmath>

#include "artvs/core/error.h"
#include "artvs/core/random.h"

namespace artvs {

namespace {

// Columns: the optical axes expressed in the link frame (optical z = link x, x = -link y, y = -link z).
Eigen::Matrix3d linkRoptical() {
  Eigen::Matrix3d m;
  m << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return m;
}

// The reference's look-at rotation in the link frame (x forward), SIMULATION.md "Initial poses" step 3.
Eigen::Matrix3d lookAtLinkRotation(const Eigen::Vector3d& position, const Eigen::Vector3d& focus) {
  const Eigen::Vector3d forward = (focus - position).normalized();
  const Eigen::Vector3d right = (-forward.cross(Eigen::Vector3d(-1.0, 0.0, 0.0))).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  Eigen::Matrix3d R;
  R.col(0) = forward;
  R.col(1) = -right;
  R.col(2) = up;
  return R;
}

}  // namespace

Eigen::Matrix3d linkFromOptical(const Eigen::Matrix3d& wRoptical) { return wRoptical * linkRoptical().transpose(); }

Eigen::Matrix3d opticalFromLink(const Eigen::Matrix3d& wRlink) { return wRlink * linkRoptical(); }

std::vector<InitialPose> sampleInitialPoses(const PoseSamplerParams& params) {
  if (params.count <= 0 || params.count % 4 != 0)
    throw Error("initial pose count must be a positive multiple of 4, got " + std::to_string(params.count));
  const int n = params.count, per_circle = n / 4;
  NumpyRandom random(params.seed);

  // Step 1: all positions first, row-major (x, y, z per sample), as numpy.uniform(lo, hi, (N, 3)).
  std::vector<Eigen::Vector3d> positions(static_cast<size_t>(n));
  for (auto& p : positions)
    for (int k = 0; k < 3; ++k)
      p[k] = random.uniform(params.centre[k] - 0.5 * params.box[k], params.centre[k] + 0.5 * params.box[k]);

  // Step 2: per circle, its angles; the look-at point lies on the poster plane z = 0.01.
  std::vector<Eigen::Vector3d> focus(static_cast<size_t>(n));
  for (int c = 0; c < 4; ++c) {
    const double radius = params.circle_step * (c + 1);
    for (int i = 0; i < per_circle; ++i) {
      const double theta = random.uniform(-M_PI, M_PI);
      focus[static_cast<size_t>(c * per_circle + i)] = {radius * std::cos(theta), radius * std::sin(theta), 0.01};
    }
  }

  // Step 3: look-at orientation, then the deterministic roll numpy.linspace(-max, +max, N / 4)[i mod N / 4].
  const double max_roll = params.max_roll_deg * M_PI / 180.0;
  std::vector<InitialPose> poses(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    const int k = i % per_circle;
    const double roll = per_circle == 1
                            ? -max_roll
                            : (k == per_circle - 1 ? max_roll : -max_roll + k * (2.0 * max_roll / (per_circle - 1)));
    const auto s = static_cast<size_t>(i);
    const Eigen::Matrix3d wRlink = lookAtLinkRotation(positions[s], focus[s]) *
                                   Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
    poses[s].wMc = Pose::Identity();
    poses[s].wMc.linear() = opticalFromLink(wRlink);
    poses[s].wMc.translation() = positions[s];
    poses[s].look_at = focus[s];
  }
  return poses;
}

}  // namespace artvs
