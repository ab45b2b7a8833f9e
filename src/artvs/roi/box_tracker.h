#pragma once
// Single-object box trackers of the ROI mode (METHOD.md section 7; the paper's tracking table compares LightTrack,
// CSRT, KCF, MIL and optical flow). One interface over OpenCV contrib's CSRT and KCF, OpenCV's MIL and a pyramidal
// Lucas-Kanade box tracker; roi_tracking.h adds re-detection on top.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

enum class TrackerKind { Csrt, Kcf, Mil, OpticalFlow };

const char* trackerName(TrackerKind kind);              // "csrt", "kcf", "mil", "flow"
TrackerKind parseTrackerKind(const std::string& name);  // an Error for any other name
std::vector<TrackerKind> allTrackerKinds();

class BoxTracker {
 public:
  virtual ~BoxTracker() = default;
  virtual std::string name() const = 0;
  // Starts (or restarts) on `box` of `frame` (8-bit BGR or grey); an Error for an empty frame or a bad box.
  virtual void init(const cv::Mat& frame, const cv::Rect2d& box) = 0;
  // The box in the next frame; nullopt when the tracker reports the target lost (or was never started).
  virtual std::optional<cv::Rect2d> update(const cv::Mat& frame) = 0;
};

// Pyramidal Lucas-Kanade box tracker (the paper's "Optical Flow" row): corners inside the box tracked forward and
// backward, the box moved by the RANSAC similarity of the points that come back, corners re-seeded when few remain.
struct OpticalFlowParams {
  int max_corners = 200;
  int min_points = 8;             // fewer tracked points or similarity inliers: lost
  double max_fb_error = 1.0;      // forward-backward error in pixels for a point to count
  double ransac_threshold = 2.0;  // pixels
  int pyramid_levels = 3;
  cv::Size window{21, 21};
};

std::unique_ptr<BoxTracker> makeBoxTracker(TrackerKind kind, const OpticalFlowParams& flow = {});

}  // namespace artvs
