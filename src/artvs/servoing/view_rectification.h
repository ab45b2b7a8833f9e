#pragma once
// Depth-rectified rotation alignment (OURS, option `align_rectify`): a view of a tilted plane is foreshortened, and a
// descriptor compares it poorly with the desired view. With the view's depth and intrinsics, the plane is fitted
// and the view is warped to that of a virtual camera at the same centre looking straight at the plane (a pure
// rotation, so the warp is exact for any scene, not only planar ones), zoomed to a chosen distance. The rotation is
// the swing of the optical axis onto the plane normal: it has no twist about the axis, so the roll between two
// rectified views is the roll (swing-twist) between the cameras when the desired camera faces the plane.
#include <optional>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"

namespace artvs {

// The dominant plane of a view, in its camera frame: points X with normal . X = distance; the normal points away
// from the camera (normal.z() > 0), distance > 0.
struct ViewPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double distance = 0;
  double tiltDeg() const;  // angle between the optical axis and the normal
};

// Least-squares plane through the depth map's finite, positive depths (metres along the optical axis), sampled every
// `step` pixels. None when fewer than 64 samples are usable, the fit is degenerate, or the plane is seen edge-on
// (tilt above 80 degrees). `depth`: CV_32F or CV_64F, the size camera.width x camera.height.
std::optional<ViewPlane> fitViewPlane(const cv::Mat& depth, const CameraIntrinsics& camera, int step = 8);

// The homography taking the view's pixels to those of the rectified view: the virtual camera looks along
// plane.normal, has `zoom` times the view's focal lengths, and images the view's optical axis at the image centre.
cv::Matx33d rectifyingHomography(const ViewPlane& plane, const CameraIntrinsics& camera, double zoom);

// `image` warped by `homography` into an image of the same size, bilinear, uncovered area white (as rotateImage).
cv::Mat warpView(const cv::Mat& image, const cv::Matx33d& homography);

}  // namespace artvs
