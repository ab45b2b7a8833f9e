#include "artvs/features/point_tracking.h"

#include <cmath>

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "artvs/core/error.h"

namespace artvs {

cv::Mat trackingGrey(const cv::Mat& image) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw Error("point tracking: expected a non-empty 8-bit grey or BGR image");
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

TrackingPyramid buildTrackingPyramid(const cv::Mat& grey, const PointTrackingParams& params) {
  if (grey.empty() || grey.type() != CV_8UC1) throw Error("point tracking: expected a non-empty 8-bit grey image");
  TrackingPyramid p;
  p.size = grey.size();
  // Never a view of `grey` (tryReuseInputImage off): the pyramid outlives the caller's buffer.
  cv::buildOpticalFlowPyramid(grey, p.levels, params.window, params.pyramid_levels, true, cv::BORDER_REFLECT_101,
                              cv::BORDER_CONSTANT, false);
  return p;
}

std::vector<uint8_t> trackPoints(const TrackingPyramid& from, const TrackingPyramid& to,
                                 const std::vector<cv::Point2f>& points, std::vector<cv::Point2f>& tracked,
                                 const PointTrackingParams& params) {
  if (from.empty() || to.empty()) throw Error("point tracking: empty pyramid");
  if (from.size != to.size) throw Error("point tracking: the images differ in size");
  tracked.clear();
  std::vector<uint8_t> keep(points.size(), 0);
  if (points.empty()) return keep;
  std::vector<cv::Point2f> back;
  std::vector<uchar> status, back_status;
  std::vector<float> err;
  const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, params.max_iterations, params.epsilon);
  cv::calcOpticalFlowPyrLK(from.levels, to.levels, points, tracked, status, err, params.window, params.pyramid_levels,
                           stop);
  cv::calcOpticalFlowPyrLK(to.levels, from.levels, tracked, back, back_status, err, params.window,
                           params.pyramid_levels, stop);
  const float right = static_cast<float>(to.size.width - 1), bottom = static_cast<float>(to.size.height - 1);
  for (size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f& p = tracked[i];
    keep[i] = status[i] && back_status[i] && std::isfinite(p.x) && std::isfinite(p.y) &&
              cv::norm(back[i] - points[i]) <= params.max_fb_error_px && p.x >= 0 && p.y >= 0 && p.x <= right &&
              p.y <= bottom;
  }
  return keep;
}

}  // namespace artvs
