#pragma once
// The IBVS features of one iteration (METHOD.md section 6): every usable correspondence as normalised current
// (x, y) and desired (x*, y*) coordinates with the depth Z at the current point. Built once per iteration from the
// correspondences and the depth map, then read by the control law and by the simulator's trace.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"
#include "artvs/core/types.h"

namespace artvs {

struct PointFeatures {
  Eigen::VectorXd x, y, xd, yd, Z;
  std::vector<int> match_index;  // the correspondence each point came from
  int dropped_depth = 0;         // correspondences without a usable depth (outside the map, NaN, out of range)
  int size() const { return static_cast<int>(x.size()); }
};

// Depth is CV_32F metres at the current-image size; a point is kept when its current pixel (rounded) lies in the map
// with a depth in [min_depth, max_depth] and all four coordinates are finite. An empty or non-CV_32F depth map keeps
// nothing (every correspondence counts as dropped).
PointFeatures pointFeatures(const Correspondences& matches, const cv::Mat& depth, const CameraIntrinsics& camera,
                            double min_depth, double max_depth);

}  // namespace artvs
