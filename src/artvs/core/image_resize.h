#pragma once
// The one antialiased resize of the project (METHOD.md section 2), used for every network input (ViT and built-in
// backbones) and every tile: per axis, area averaging where the axis shrinks and bicubic where it grows; one
// OpenCV pass when both axes agree (or one keeps its size), one pass per axis when one shrinks and the other grows.
#include <opencv2/core.hpp>

namespace artvs {

// Returns `image` itself (no copy) when it already has `size`.
cv::Mat resizeAntialiased(const cv::Mat& image, cv::Size size);

}  // namespace artvs
