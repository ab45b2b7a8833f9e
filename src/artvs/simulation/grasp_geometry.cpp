#include "artvs/simulation/grasp_geometry.h"

#include <algorithm>
#include <cmath>

namespace artvs {

bool GraspObject::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = wMo.inverse() * p;
  if (shape == Shape::Cylinder)
    return std::abs(q.x()) <= length / 2 && q.y() * q.y() + (q.z() - radius) * (q.z() - radius) <= radius * radius;
  return std::abs(q.x()) <= size.x() / 2 && std::abs(q.y()) <= size.y() / 2 && q.z() >= 0 && q.z() <= size.z();
}

namespace {

constexpr double kSampleStep = 0.002;  // m between the points sampled in each open finger

// Calls f(world point) over a grid in both open fingers; stops and returns true as soon as f does.
template <typename F>
bool anyFingerPoint(const Pose& wMg, const ParallelGripper& g, F&& f) {
  auto steps = [](double extent) { return std::max(1, static_cast<int>(std::ceil(extent / kSampleStep))); };
  const int nx = steps(g.finger_thickness), ny = steps(g.finger_width), nz = steps(g.finger_length);
  for (const double side : {-1.0, 1.0})
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j <= ny; ++j)
        for (int k = 0; k <= nz; ++k) {
          const Eigen::Vector3d local(side * (g.stroke / 2 + g.finger_thickness * i / nx),
                                      -g.finger_width / 2 + g.finger_width * j / ny, -g.finger_length * k / nz);
          if (f(wMg * local)) return true;
        }
  return false;
}

Eigen::Vector3d flat(const Eigen::Vector3d& v) { return Eigen::Vector3d(v.x(), v.y(), 0.0); }

}  // namespace

GraspJudgement judgeGrasp(const Pose& wMg, const GraspObject& target, const std::vector<GraspObject>& others,
                          double table_z, const ParallelGripper& gripper) {
  GraspJudgement j;
  const Eigen::Vector3d centre = wMg.translation();
  const Eigen::Vector3d closing = flat(wMg.linear().col(0)), axis = flat(target.wMo.linear().col(0));
  const Eigen::Vector3d q = target.wMo.inverse() * centre;
  j.axial_m = q.x();
  j.lateral_m = q.y();
  j.tip_height_m = centre.z() - table_z;
  // The closing axis should run across the object's long axis: its yaw off that is asin |closing . axis|.
  const double along = closing.norm() > 1e-9 && axis.norm() > 1e-9
                           ? std::abs(closing.normalized().dot(axis.normalized()))
                           : 1.0;  // a vertical closing axis closes on nothing
  j.yaw_error_deg = std::asin(std::min(1.0, along)) * 180.0 / M_PI;
  auto fail = [&j](const char* reason) {
    j.reason = reason;
    return j;
  };
  if (j.yaw_error_deg > gripper.yaw_tolerance_deg) return fail("yaw");
  if (q.x() < target.grasp_min + gripper.finger_width / 2 || q.x() > target.grasp_max - gripper.finger_width / 2)
    return fail("off_grasp_extent");
  // The open jaws must straddle the object: along the closing axis its half-chord is halfWidth / cos(yaw).
  const double cos_yaw = std::cos(j.yaw_error_deg * M_PI / 180.0);
  if ((std::abs(q.y()) + target.halfWidth()) / cos_yaw > gripper.stroke / 2) return fail("jaw_on_object");
  if (anyFingerPoint(wMg, gripper, [&](const Eigen::Vector3d& p) { return target.contains(p); }))
    return fail("jaw_on_object");
  if (centre.z() > table_z + target.waistHeight() - gripper.min_depth_below_waist) return fail("too_high");
  double lowest = INFINITY;
  anyFingerPoint(wMg, gripper, [&](const Eigen::Vector3d& p) {
    lowest = std::min(lowest, p.z());
    return false;
  });
  if (lowest < table_z) return fail("table_collision");
  for (size_t i = 0; i < others.size(); ++i)
    if (anyFingerPoint(wMg, gripper, [&](const Eigen::Vector3d& p) { return others[i].contains(p); })) {
      j.collided_with = static_cast<int>(i);
      return fail("collision");
    }
  j.success = true;
  j.reason = "ok";
  return j;
}

}  // namespace artvs
