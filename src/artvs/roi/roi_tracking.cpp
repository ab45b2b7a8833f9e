#include "artvs/roi/roi_tracking.h"

#include <algorithm>
#include <cmath>

#include "artvs/core/error.h"
#include "artvs/roi/roi_box.h"

namespace artvs {

const char* roiSourceName(RoiSource source) {
  switch (source) {
    case RoiSource::Tracker: return "tracker";
    case RoiSource::Detector: return "detector";
    case RoiSource::Cached: return "cached";
    case RoiSource::Lost: return "lost";
  }
  return "?";
}

double boxProximity(const cv::Rect2d& box, const cv::Rect2d& last, cv::Size image) {
  const double dx = (box.x + box.width / 2) - (last.x + last.width / 2);
  const double dy = (box.y + box.height / 2) - (last.y + last.height / 2);
  return std::max(0.0, 1.0 - std::hypot(dx, dy) / std::hypot(image.width, image.height));
}

size_t chooseDetection(const std::vector<Detection>& detections, const std::optional<cv::Rect2d>& last, cv::Size image,
                       double proximity_weight) {
  if (detections.empty()) throw Error("chooseDetection: no detection");
  size_t best = 0;
  double best_value = -1;
  for (size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    const double value =
        last ? proximity_weight * boxProximity(d.box, *last, image) + (1 - proximity_weight) * d.score : d.score;
    if (value > best_value) {
      best_value = value;
      best = i;
    }
  }
  return best;
}

RoiTracking::RoiTracking(std::unique_ptr<BoxTracker> tracker, std::shared_ptr<TargetDetector> detector,
                         RoiTrackingParams params)
    : tracker_(std::move(tracker)), detector_(std::move(detector)), params_(std::move(params)) {
  if (!tracker_) throw Error("ROI tracking: no tracker");
  if (params_.cached_frames < 0) throw Error("ROI tracking: cached_frames must not be negative");
  if (!(params_.proximity_weight >= 0 && params_.proximity_weight <= 1))
    throw Error("ROI tracking: proximity_weight must lie in [0, 1]");
}

void RoiTracking::start(const cv::Mat& frame, const cv::Rect2d& box) {
  const cv::Rect2d b = clipBox(box, frame.size());
  tracker_->init(frame, b);
  last_ = b;
  tracking_ = true;
  cached_ = 0;
}

void RoiTracking::reset() {
  last_.reset();
  tracking_ = false;
  cached_ = 0;
  redetections_ = 0;
}

std::optional<std::string> RoiTracking::degenerate(const cv::Rect2d& box, cv::Size image) const {
  cv::Rect2d b;
  try {
    b = clipBox(box, image);
  } catch (const Error& e) {
    return std::string(e.what());
  }
  if (std::min(b.width, b.height) < params_.min_side) return "the tracked box degenerated (a side below min_side)";
  if (last_ && last_->area() > 0) {
    const double change = b.area() / last_->area();
    if (change > params_.max_area_change || change * params_.max_area_change < 1)
      return "the tracked box's area jumped by more than max_area_change";
  }
  return std::nullopt;
}

RoiUpdate RoiTracking::update(const cv::Mat& frame) {
  if (frame.empty()) throw Error("ROI tracking: empty frame");
  if (!tracking_) return redetect(frame, last_ ? "target lost" : "");
  const std::optional<cv::Rect2d> box = tracker_->update(frame);
  if (!box) return redetect(frame, tracker_->name() + " reported the target lost");
  if (const auto why = degenerate(*box, frame.size())) return redetect(frame, *why);
  last_ = clipBox(*box, frame.size());
  cached_ = 0;
  return {last_, RoiSource::Tracker, ""};
}

RoiUpdate RoiTracking::redetect(const cv::Mat& frame, std::string reason) {
  tracking_ = false;
  if (detector_) {
    try {
      const std::vector<Detection> found = detector_->detect(frame, params_.prompt);
      if (!found.empty()) {
        const Detection& d = found[chooseDetection(found, last_, frame.size(), params_.proximity_weight)];
        start(frame, d.box);
        if (!reason.empty()) ++redetections_;
        return {last_, RoiSource::Detector, reason};
      }
      reason += std::string(reason.empty() ? "" : "; ") + detector_->name() + " found no target";
    } catch (const Error& e) {
      reason += std::string(reason.empty() ? "" : "; ") + "detector failed: " + e.what();
    }
  } else {
    reason += std::string(reason.empty() ? "" : "; ") + "no detector to re-detect with";
  }
  if (last_ && cached_ < params_.cached_frames) {
    ++cached_;
    return {last_, RoiSource::Cached, reason};
  }
  return {std::nullopt, RoiSource::Lost, reason};
}

}  // namespace artvs
