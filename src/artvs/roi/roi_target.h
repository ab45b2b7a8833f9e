#pragma once
// Where the desired image's target comes from in the ROI mode (METHOD.md section 7, LIVE.md "ROI mode in the
// reference"): a box or a mask the user gives, or a detector (an open-vocabulary model behind the detector
// protocol) run once on the desired image. What follows it through the current frames: the same detector, or, for
// a user's box or mask, the built-in detector built from that region of the desired image.
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "artvs/roi/box_tracker.h"
#include "artvs/roi/roi_tracking.h"
#include "artvs/roi/target_detector.h"

namespace artvs {

// "x,y,w,h" in pixels; an Error naming `what` otherwise.
cv::Rect2d parseBox(const std::string& text, const std::string& what);

struct TargetSource {
  std::optional<cv::Rect2d> box;             // the target's box in the desired image
  cv::Mat mask;                              // or its mask (8-bit, the desired image's size; its box when no box)
  std::shared_ptr<TargetDetector> detector;  // or a detector: with neither box nor mask, it finds the target
  std::string prompt;                        // the detector's text prompt
  bool given() const { return box.has_value() || !mask.empty() || detector != nullptr; }
};

struct DesiredTarget {
  cv::Rect2d box;                            // clipped to the desired image
  cv::Mat mask;                              // empty: the box is the target
  std::shared_ptr<TargetDetector> detector;  // for the current frames (start and re-detection)
};

// The desired image's target from `source`: an Error for a box outside the image, a mask of the wrong size or
// type, a detector that finds nothing, or a region where the built-in detector has too few features.
DesiredTarget findDesiredTarget(const cv::Mat& desired, const TargetSource& source);

// The tracking of a run: `tracker` on the current frames, the target's detector for the start and re-detection.
std::unique_ptr<RoiTracking> makeRoiTracking(const DesiredTarget& target, TrackerKind tracker,
                                             RoiTrackingParams params = {});

}  // namespace artvs
