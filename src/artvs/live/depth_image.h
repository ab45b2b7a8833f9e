#pragma once
// Depth images as cameras deliver them (REP 118) -> the library's depth (CV_32F metres, 0 or NaN invalid), and the
// checks a live frame must pass before a method sees it.
#include <string>

#include <opencv2/core.hpp>

#include "artvs/core/types.h"

namespace artvs {

// CV_16UC1 in millimetres (0 = invalid) -> metres; CV_32FC1 in metres is returned as is (shared). Error otherwise.
cv::Mat depthToMetres(const cv::Mat& depth);

// Why a live frame cannot be servoed on, or "" when it can: empty or non-8-bit-colour image, depth of another size
// than the image, intrinsics that do not describe this image, or no valid depth pixel at all.
std::string frameProblem(const cv::Mat& image, const cv::Mat& depth_m, const CameraIntrinsics& camera);

// Median of the valid depths (finite, > 0) at the given pixels; NaN when none is valid.
double medianDepthAt(const cv::Mat& depth_m, const std::vector<Eigen::Vector2d>& pixels);

}  // namespace artvs
