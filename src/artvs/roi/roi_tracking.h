#pragma once
// The current frame's ROI (METHOD.md section 7, LIVE.md "ROI mode in the reference"): one detection at the start,
// then a box tracker; when it reports loss or its box degenerates, re-detect and restart it; when that fails too,
// reuse the last box for up to `cached_frames` frames, then report the target lost. Among several detections the
// one with the best 0.7 proximity to the last box + 0.3 score wins.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "artvs/roi/box_tracker.h"
#include "artvs/roi/target_detector.h"

namespace artvs {

struct RoiTrackingParams {
  int cached_frames = 10;         // frames the last box is reused for once tracker and detector both fail
  double proximity_weight = 0.7;  // detection choice: weight * proximity + (1 - weight) * score
  double min_side = 8;            // a tracked box with a shorter side (pixels) has degenerated
  double max_area_change = 4;     // ... or one whose area changed by more than this factor in one frame
  std::string prompt;             // passed to the detector (open-vocabulary models)
};

enum class RoiSource { Tracker, Detector, Cached, Lost };
const char* roiSourceName(RoiSource source);  // "tracker", "detector", "cached", "lost"

struct RoiUpdate {
  std::optional<cv::Rect2d> box;  // none: the target is lost (servo publishes zero with `reason`)
  RoiSource source = RoiSource::Lost;
  std::string reason;  // why the tracker's box was not used (loss, degenerate box, detector error), else empty
};

// Proximity of a box to the last one: 1 - (distance of the centres) / (image diagonal), at least 0.
double boxProximity(const cv::Rect2d& box, const cv::Rect2d& last, cv::Size image);
// The detection to follow: the highest weight * proximity + (1 - weight) * score, or the highest score when there
// is no last box. An Error for an empty list.
size_t chooseDetection(const std::vector<Detection>& detections, const std::optional<cv::Rect2d>& last, cv::Size image,
                       double proximity_weight = 0.7);

class RoiTracking {
 public:
  // detector: may be null when the caller gives the first box (start) and accepts no re-detection.
  RoiTracking(std::unique_ptr<BoxTracker> tracker, std::shared_ptr<TargetDetector> detector,
              RoiTrackingParams params = {});
  // Starts the tracker on a known box (the user's, or the desired frame's target box).
  void start(const cv::Mat& frame, const cv::Rect2d& box);
  // The ROI of the next frame. Before start(): detect.
  RoiUpdate update(const cv::Mat& frame);
  void reset();
  int redetections() const { return redetections_; }

 private:
  RoiUpdate redetect(const cv::Mat& frame, std::string reason);
  std::optional<std::string> degenerate(const cv::Rect2d& box, cv::Size image) const;

  std::unique_ptr<BoxTracker> tracker_;
  std::shared_ptr<TargetDetector> detector_;
  RoiTrackingParams params_;
  std::optional<cv::Rect2d> last_;
  bool tracking_ = false;
  int cached_ = 0;
  int redetections_ = 0;
};

}  // namespace artvs
