#pragma once
// Target detectors of the ROI mode (METHOD.md section 7): given a frame (and a text prompt for open-vocabulary
// models), the boxes, optional masks and scores of the target. Two kinds run here: the built-in detector, which
// finds the desired image's ROI in a frame from classical features, and an external process that speaks the JSON
// lines protocol of docs/detector-protocol.md (a user's LangSAM, SAM3 or Grounding DINO wrapper).
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace artvs {

struct Detection {
  cv::Rect2d box;    // full-image pixels, x y w h
  double score = 0;  // in [0, 1], higher is surer
  cv::Mat mask;      // optional: 8-bit, the frame's size, non-zero on the target
};

class TargetDetector {
 public:
  virtual ~TargetDetector() = default;
  virtual std::string name() const = 0;
  // Every detection of the target in `frame` (8-bit BGR), best first; empty when there is none. Errors (a dead or
  // hung process, a malformed answer) are artvs::Error with the reason; callers fall back (RoiTracking).
  virtual std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt) = 0;
};

}  // namespace artvs
