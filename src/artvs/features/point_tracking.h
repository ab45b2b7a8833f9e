#pragma once
// Pyramidal Lucas-Kanade point tracking with a forward-backward check (Kalal et al. 2010): a point is kept only when
// tracking it back from where it landed returns within max_fb_error_px of where it started, and it landed inside
// the image. Shared by the ROI mode's flow tracker and the multi-rate loop's match tracking.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

struct PointTrackingParams {
  cv::Size window{21, 21};
  int pyramid_levels = 3;        // 3 levels of a 21-pixel window follow motions of about 80 px between two images
  double max_fb_error_px = 1.0;  // forward-backward disagreement beyond this drops the point
  int max_iterations = 30;       // per level
  double epsilon = 0.01;         // px: a level's iterations stop below this update
};

// 8-bit grey view of an 8-bit grey or BGR image (shared, not copied, when already grey); Error otherwise.
cv::Mat trackingGrey(const cv::Mat& image);

// An image's LK pyramid with its derivatives (cv::buildOpticalFlowPyramid), built once per camera frame and used by
// every tracking to or from that frame: the pyramid and the Scharr derivatives are most of the cost, not the points.
// It holds its own copy of the pixels.
struct TrackingPyramid {
  std::vector<cv::Mat> levels;
  cv::Size size;
  bool empty() const { return levels.empty(); }
};
TrackingPyramid buildTrackingPyramid(const cv::Mat& grey, const PointTrackingParams& params = {});

// Tracks `points` from the image of pyramid `from` to that of `to` (both built with `params`, same size). tracked[i]
// is where point i landed and the returned keep[i] says whether it passed: both directions converged, the
// forward-backward check, and inside the image. Error when a pyramid is empty or the sizes differ.
std::vector<uint8_t> trackPoints(const TrackingPyramid& from, const TrackingPyramid& to,
                                 const std::vector<cv::Point2f>& points, std::vector<cv::Point2f>& tracked,
                                 const PointTrackingParams& params = {});

}  // namespace artvs
