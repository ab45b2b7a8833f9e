#include "artvs/live/twist_frame.h"

namespace artvs {

Twist twistAtPoint(const Twist& twist_c, const Pose& bMc, const Eigen::Vector3d& point_b) {
  const Eigen::Matrix3d R = bMc.rotation();
  const Eigen::Vector3d w_b = R * twist_c.tail<3>();
  Twist out;
  out.head<3>() = R * twist_c.head<3>() + w_b.cross(point_b - bMc.translation());
  out.tail<3>() = w_b;
  return out;
}

Twist twistInFrame(const Twist& twist_c, const Pose& bMc) {
  return twistAtPoint(twist_c, bMc, Eigen::Vector3d::Zero());
}

}  // namespace artvs
