#pragma once
// Small value types shared by every module: twists, intrinsics.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace artvs {

using Vector6d = Eigen::Matrix<double, 6, 1>;

// Camera-frame velocity (vx, vy, vz, wx, wy, wz) in the optical frame (x right, y down, z forward), m/s and rad/s.
using Twist = Vector6d;

// A rigid transform aMb: maps points expressed in frame b into frame a.
using Pose = Eigen::Isometry3d;

// Pinhole intrinsics in pixels, with the image size they belong to.
struct CameraIntrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;

  // Normalised image coordinates of pixel (u, v).
  Eigen::Vector2d normalise(const Eigen::Vector2d& uv) const { return {(uv.x() - cx) / fx, (uv.y() - cy) / fy}; }
  // Pixel of a point given in the camera frame (z > 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p) const { return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy}; }
  bool valid() const { return fx > 0 && fy > 0 && width > 0 && height > 0; }
};

}  // namespace artvs
