#pragma once
// The picture a user checks matches by: desired image left, current image right, one line per correspondence
// (green in the coarse phase, one hue per tile in the tiled phase). `artvs servo --out` and the ROS debug image.
#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"

namespace artvs {

cv::Mat drawMatchOverlay(const cv::Mat& desired, const cv::Mat& current, const Correspondences& matches);

}  // namespace artvs
