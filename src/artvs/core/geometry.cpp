#include "artvs/core/geometry.h"

#include <algorithm>
#include <cmath>

namespace artvs {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

Pose expSE3(const Twist& twist) {
  const Eigen::Vector3d v = twist.head<3>();
  const Eigen::Vector3d w = twist.tail<3>();
  const double theta = w.norm();
  const Eigen::Matrix3d W = skew(w);
  Eigen::Matrix3d R, V;
  if (theta < 1e-9) {
    // Second-order Taylor terms keep the map smooth near zero rotation.
    R = Eigen::Matrix3d::Identity() + W + 0.5 * W * W;
    V = Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  } else {
    const double a = std::sin(theta) / theta;
    const double b = (1.0 - std::cos(theta)) / (theta * theta);
    const double c = (1.0 - a) / (theta * theta);
    R = Eigen::Matrix3d::Identity() + a * W + b * W * W;
    V = Eigen::Matrix3d::Identity() + b * W + c * W * W;
  }
  Pose T = Pose::Identity();
  T.linear() = R;
  T.translation() = V * v;
  return T;
}

Twist logSE3(const Pose& pose) {
  const Eigen::AngleAxisd aa(pose.rotation());
  const Eigen::Vector3d w = aa.angle() * aa.axis();
  const double theta = aa.angle();
  const Eigen::Matrix3d W = skew(w);
  Eigen::Matrix3d Vinv;
  if (theta < 1e-9) {
    Vinv = Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 12.0;
  } else {
    const double half = 0.5 * theta;
    const double k = (1.0 - half * std::cos(half) / std::sin(half)) / (theta * theta);
    Vinv = Eigen::Matrix3d::Identity() - 0.5 * W + k * W * W;
  }
  Twist t;
  t.head<3>() = Vinv * pose.translation();
  t.tail<3>() = w;
  return t;
}

Pose integrateBodyTwist(const Pose& wMc, const Twist& v, double dt) { return wMc * expSE3(v * dt); }

double translationErrorCm(const Pose& a, const Pose& b) { return 100.0 * (a.translation() - b.translation()).norm(); }

double rotationErrorDeg(const Pose& a, const Pose& b) {
  const Eigen::Matrix3d R = a.rotation().transpose() * b.rotation();
  const double c = std::clamp((R.trace() - 1.0) / 2.0, -1.0, 1.0);
  return std::acos(c) * 180.0 / M_PI;
}

Pose rollAboutOpticalAxis(const Pose& wMc, double angle_rad) {
  Pose r = Pose::Identity();
  r.linear() = Eigen::AngleAxisd(angle_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return wMc * r;
}

}  // namespace artvs
