#include "artvs/servoing/view_rectification.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

constexpr int kMinSamples = 64;
constexpr double kMaxTiltDeg = 80;

template <typename T>
void accumulate(const cv::Mat& depth, const CameraIntrinsics& camera, int step, Eigen::Vector3d& sum,
                Eigen::Matrix3d& outer, int& n) {
  for (int v = step / 2; v < depth.rows; v += step) {
    const T* row = depth.ptr<T>(v);
    for (int u = step / 2; u < depth.cols; u += step) {
      const double z = static_cast<double>(row[u]);
      if (!std::isfinite(z) || z <= 0) continue;
      const Eigen::Vector3d x((u - camera.cx) / camera.fx * z, (v - camera.cy) / camera.fy * z, z);
      sum += x;
      outer += x * x.transpose();
      ++n;
    }
  }
}

}  // namespace

double ViewPlane::tiltDeg() const { return std::acos(std::clamp(normal.z(), -1.0, 1.0)) * 180.0 / M_PI; }

std::optional<ViewPlane> fitViewPlane(const cv::Mat& depth, const CameraIntrinsics& camera, int step) {
  if (depth.empty() || !camera.valid() || step < 1) return std::nullopt;
  if (depth.channels() != 1 || (depth.depth() != CV_32F && depth.depth() != CV_64F))
    throw Error("fitViewPlane: depth must be single-channel CV_32F or CV_64F");
  if (depth.cols != camera.width || depth.rows != camera.height)
    throw Error("fitViewPlane: the depth map's size differs from the camera's");
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  int n = 0;
  if (depth.depth() == CV_32F) accumulate<float>(depth, camera, step, sum, outer, n);
  else accumulate<double>(depth, camera, step, sum, outer, n);
  if (n < kMinSamples) return std::nullopt;
  const Eigen::Vector3d mean = sum / n;
  const Eigen::Matrix3d covariance = outer / n - mean * mean.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  if (eig.info() != Eigen::Success) return std::nullopt;
  // The normal is the direction of least spread; the two others must spread (not a line of points).
  const Eigen::Vector3d values = eig.eigenvalues();  // ascending
  if (!(values(1) > 1e-12) || !(values(1) > 4 * values(0))) return std::nullopt;
  ViewPlane plane;
  plane.normal = eig.eigenvectors().col(0).normalized();
  if (plane.normal.z() < 0) plane.normal = -plane.normal;
  plane.distance = plane.normal.dot(mean);
  if (!(plane.distance > 0) || plane.tiltDeg() > kMaxTiltDeg) return std::nullopt;
  return plane;
}

cv::Matx33d rectifyingHomography(const ViewPlane& plane, const CameraIntrinsics& camera, double zoom) {
  if (!camera.valid() || !(zoom > 0) || !std::isfinite(zoom)) throw Error("rectifyingHomography: bad camera or zoom");
  // The swing taking the optical axis onto the normal: the virtual camera's axes in the view's camera frame.
  const Eigen::Matrix3d swing =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), plane.normal).toRotationMatrix();
  Eigen::Matrix3d k;
  k << camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1;
  // The view's optical axis in the virtual camera, imaged at the centre of the output.
  const Eigen::Vector3d axis = swing.transpose() * Eigen::Vector3d::UnitZ();
  const double fx = zoom * camera.fx, fy = zoom * camera.fy;
  Eigen::Matrix3d k_out;
  k_out << fx, 0, 0.5 * (camera.width - 1) - fx * axis.x() / axis.z(), 0, fy,
      0.5 * (camera.height - 1) - fy * axis.y() / axis.z(), 0, 0, 1;
  const Eigen::Matrix3d h = k_out * swing.transpose() * k.inverse();
  cv::Matx33d out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out(r, c) = h(r, c);
  return out;
}

cv::Mat warpView(const cv::Mat& image, const cv::Matx33d& homography) {
  cv::Mat out;
  cv::warpPerspective(image, out, homography, image.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
                      cv::Scalar::all(255));
  return out;
}

}  // namespace artvs
