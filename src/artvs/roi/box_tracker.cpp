#include "artvs/roi/box_tracker.h"

#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/tracking.hpp>
#include <opencv2/video/tracking.hpp>

#include "artvs/core/error.h"
#include "artvs/features/point_tracking.h"
#include "artvs/roi/roi_box.h"

namespace artvs {
namespace {

void checkFrame(const cv::Mat& frame, const std::string& tracker) {
  if (frame.empty() || frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw Error(tracker + " tracker: the frame must be a non-empty 8-bit BGR or grey image");
}

// OpenCV's trackers (CSRT, KCF from contrib; MIL from video). A fresh instance per init: they keep their model.
class OpenCvBoxTracker : public BoxTracker {
 public:
  explicit OpenCvBoxTracker(TrackerKind kind) : kind_(kind) {}
  std::string name() const override { return trackerName(kind_); }

  void init(const cv::Mat& frame, const cv::Rect2d& box) override {
    checkFrame(frame, name());
    const cv::Rect r = pixelRect(box, frame.size());
    switch (kind_) {
      case TrackerKind::Csrt: tracker_ = cv::TrackerCSRT::create(); break;
      case TrackerKind::Kcf: tracker_ = cv::TrackerKCF::create(); break;
      default: tracker_ = cv::TrackerMIL::create(); break;
    }
    tracker_->init(frame, r);
  }

  std::optional<cv::Rect2d> update(const cv::Mat& frame) override {
    checkFrame(frame, name());
    if (!tracker_) return std::nullopt;
    cv::Rect r;
    if (!tracker_->update(frame, r) || r.width <= 0 || r.height <= 0) return std::nullopt;
    return cv::Rect2d(r);
  }

 private:
  TrackerKind kind_;
  cv::Ptr<cv::Tracker> tracker_;
};

class OpticalFlowBoxTracker : public BoxTracker {
 public:
  explicit OpticalFlowBoxTracker(const OpticalFlowParams& p) : p_(p) {}
  std::string name() const override { return trackerName(TrackerKind::OpticalFlow); }

  void init(const cv::Mat& frame, const cv::Rect2d& box) override {
    checkFrame(frame, name());
    grey_ = trackingGrey(frame).clone();
    pyramid_ = buildTrackingPyramid(grey_, trackingParams());
    box_ = clipBox(box, frame.size());
    seed();
  }

  std::optional<cv::Rect2d> update(const cv::Mat& frame) override {
    checkFrame(frame, name());
    if (grey_.empty() || points_.size() < static_cast<size_t>(p_.min_points)) return std::nullopt;
    const cv::Mat grey = trackingGrey(frame);
    if (grey.size() != grey_.size()) throw Error("flow tracker: the frame size changed");
    // Each frame's pyramid is built once: it is the next update's starting one.
    TrackingPyramid pyramid = buildTrackingPyramid(grey, trackingParams());
    std::vector<cv::Point2f> next;
    const std::vector<uint8_t> keep = trackPoints(pyramid_, pyramid, points_, next, trackingParams());
    std::vector<cv::Point2f> from, to;
    for (size_t i = 0; i < points_.size(); ++i)
      if (keep[i]) {
        from.push_back(points_[i]);
        to.push_back(next[i]);
      }
    grey_ = grey.clone();
    pyramid_ = std::move(pyramid);
    if (from.size() < static_cast<size_t>(p_.min_points)) return lose();
    std::vector<uchar> inlier;
    const cv::Mat m = cv::estimateAffinePartial2D(from, to, inlier, cv::RANSAC, p_.ransac_threshold);
    if (m.empty() || cv::countNonZero(inlier) < p_.min_points) return lose();
    // A similarity moves the box's centre and scales its sides (a box has no rotation to follow).
    const double a = m.at<double>(0, 0), b = m.at<double>(1, 0);
    const double scale = std::hypot(a, b);
    const cv::Point2d c(box_.x + box_.width / 2, box_.y + box_.height / 2);
    const cv::Point2d nc(a * c.x - b * c.y + m.at<double>(0, 2), b * c.x + a * c.y + m.at<double>(1, 2));
    const double w = box_.width * scale, h = box_.height * scale;
    try {
      box_ = clipBox({nc.x - w / 2, nc.y - h / 2, w, h}, grey.size());
    } catch (const Error&) {
      return lose();  // moved out of the image
    }
    points_.clear();
    for (size_t i = 0; i < to.size(); ++i)
      if (inlier[i] && box_.contains(to[i])) points_.push_back(to[i]);
    if (points_.size() < static_cast<size_t>(p_.max_corners / 2)) seed();
    return box_;
  }

 private:
  PointTrackingParams trackingParams() const {
    PointTrackingParams t;
    t.window = p_.window;
    t.pyramid_levels = p_.pyramid_levels;
    t.max_fb_error_px = p_.max_fb_error;
    return t;
  }

  void seed() {
    cv::Mat mask = cv::Mat::zeros(grey_.size(), CV_8UC1);
    mask(pixelRect(box_, grey_.size())).setTo(255);
    points_.clear();
    cv::goodFeaturesToTrack(grey_, points_, p_.max_corners, 0.01, 5, mask);
  }

  std::optional<cv::Rect2d> lose() {
    points_.clear();
    return std::nullopt;
  }

  OpticalFlowParams p_;
  cv::Mat grey_;             // for seeding new corners
  TrackingPyramid pyramid_;  // of grey_
  cv::Rect2d box_;
  std::vector<cv::Point2f> points_;
};

}  // namespace

const char* trackerName(TrackerKind kind) {
  switch (kind) {
    case TrackerKind::Csrt: return "csrt";
    case TrackerKind::Kcf: return "kcf";
    case TrackerKind::Mil: return "mil";
    case TrackerKind::OpticalFlow: return "flow";
  }
  return "?";
}

TrackerKind parseTrackerKind(const std::string& name) {
  for (TrackerKind k : allTrackerKinds())
    if (name == trackerName(k)) return k;
  throw Error("tracker: expected csrt, kcf, mil or flow, got '" + name + "'");
}

std::vector<TrackerKind> allTrackerKinds() {
  return {TrackerKind::Csrt, TrackerKind::Kcf, TrackerKind::Mil, TrackerKind::OpticalFlow};
}

std::unique_ptr<BoxTracker> makeBoxTracker(TrackerKind kind, const OpticalFlowParams& flow) {
  if (kind == TrackerKind::OpticalFlow) return std::make_unique<OpticalFlowBoxTracker>(flow);
  return std::make_unique<OpenCvBoxTracker>(kind);
}

}  // namespace artvs
