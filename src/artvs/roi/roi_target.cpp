#include "artvs/roi/roi_target.h"

#include <cstdio>

#include "artvs/core/error.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/roi/roi_box.h"

namespace artvs {

cv::Rect2d parseBox(const std::string& text, const std::string& what) {
  cv::Rect2d b;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &b.x, &b.y, &b.width, &b.height, &tail) != 4)
    throw Error(what + " must be x,y,w,h in pixels, got '" + text + "'");
  return b;
}

DesiredTarget findDesiredTarget(const cv::Mat& desired, const TargetSource& source) {
  if (desired.empty()) throw Error("ROI target: the desired image is empty");
  if (!source.given()) throw Error("ROI target: give a box, a mask or a detector");
  DesiredTarget t;
  if (!source.box && source.mask.empty()) {
    const std::vector<Detection> found = source.detector->detect(desired, source.prompt);
    if (found.empty()) throw Error(source.detector->name() + " found no target in the desired image");
    t.box = clipBox(found.front().box, desired.size());  // best first
    t.mask = found.front().mask;
    t.detector = source.detector;
    return t;
  }
  if (!source.mask.empty()) {
    checkMask(source.mask, desired.size());
    t.mask = source.mask;
  }
  t.box = source.box ? clipBox(*source.box, desired.size()) : maskBox(t.mask);
  if (source.detector) {
    t.detector = source.detector;
  } else if (t.mask.empty()) {
    t.detector = std::make_shared<BuiltinTargetDetector>(desired, t.box);
  } else {
    t.detector = std::make_shared<BuiltinTargetDetector>(desired, t.mask);
  }
  return t;
}

std::unique_ptr<RoiTracking> makeRoiTracking(const DesiredTarget& target, TrackerKind tracker,
                                             RoiTrackingParams params) {
  return std::make_unique<RoiTracking>(makeBoxTracker(tracker), target.detector, std::move(params));
}

}  // namespace artvs
