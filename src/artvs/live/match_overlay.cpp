#include "artvs/live/match_overlay.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace artvs {

namespace {

cv::Scalar tileColour(int tile) {
  if (tile < 0) return {0, 255, 0};
  // Golden-angle hues so that neighbouring tiles differ.
  cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((tile * 37) % 180, 230, 255)), bgr;
  cv::cvtColor(hsv, bgr, cv::COLOR_HSV2BGR);
  const auto c = bgr.at<cv::Vec3b>(0, 0);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

}  // namespace

cv::Mat drawMatchOverlay(const cv::Mat& desired, const cv::Mat& current, const Correspondences& matches) {
  const int h = std::max(desired.rows, current.rows);
  cv::Mat canvas(h, desired.cols + current.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  desired.copyTo(canvas(cv::Rect(0, 0, desired.cols, desired.rows)));
  current.copyTo(canvas(cv::Rect(desired.cols, 0, current.cols, current.rows)));
  const int r = std::max(3, h / 200), t = std::max(1, h / 500);
  for (const auto& m : matches) {
    const cv::Point2d a(m.desired.x(), m.desired.y()), b(m.current.x() + desired.cols, m.current.y());
    const cv::Scalar c = tileColour(m.tile);
    cv::line(canvas, a, b, c, t, cv::LINE_AA);
    cv::circle(canvas, a, r, c, t, cv::LINE_AA);
    cv::circle(canvas, b, r, c, t, cv::LINE_AA);
  }
  return canvas;
}

}  // namespace artvs
