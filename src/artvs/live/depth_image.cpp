#include "artvs/live/depth_image.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "artvs/core/error.h"

namespace artvs {

cv::Mat depthToMetres(const cv::Mat& depth) {
  if (depth.type() == CV_32FC1) return depth;
  if (depth.type() == CV_16UC1) {
    cv::Mat metres;
    depth.convertTo(metres, CV_32F, 1e-3);
    return metres;
  }
  throw Error("depth must be 16UC1 (millimetres) or 32FC1 (metres), got OpenCV type " + std::to_string(depth.type()));
}

std::string frameProblem(const cv::Mat& image, const cv::Mat& depth_m, const CameraIntrinsics& camera) {
  if (image.empty()) return "empty_image";
  if (image.depth() != CV_8U || (image.channels() != 3 && image.channels() != 1)) return "bad_image_encoding";
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return "bad_depth_encoding";
  if (depth_m.size() != image.size()) return "depth_size_mismatch";
  if (!camera.valid() || camera.width != image.cols || camera.height != image.rows) return "camera_info_mismatch";
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* row = depth_m.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; ++c)
      if (std::isfinite(row[c]) && row[c] > 0) return "";
  }
  return "no_valid_depth";
}

double medianDepthAt(const cv::Mat& depth_m, const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<double> z;
  for (const Eigen::Vector2d& p : pixels) {
    const int u = static_cast<int>(std::lround(p.x())), v = static_cast<int>(std::lround(p.y()));
    if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) continue;
    const float d = depth_m.at<float>(v, u);
    if (std::isfinite(d) && d > 0) z.push_back(d);
  }
  if (z.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(z.begin(), z.begin() + static_cast<long>(z.size() / 2), z.end());
  return z[z.size() / 2];
}

}  // namespace artvs
