#pragma once
// The built-in target detector of the ROI mode (METHOD.md section 7, issue 26): finds the desired image's target
// (a box or a mask) in a frame from classical features and a RANSAC homography. No model, no prompt: it finds the
// same planar-ish object it was shown, not a named class.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "artvs/roi/target_detector.h"

namespace artvs {

enum class TargetFeatures { Akaze, Orb };

TargetFeatures targetFeaturesFromName(const std::string& name);  // "akaze", "orb"; Error otherwise
std::string targetFeaturesName(TargetFeatures features);

struct FeatureDetectorParams {
  TargetFeatures features = TargetFeatures::Akaze;
  int min_inliers = 12;          // fewer RANSAC inliers: no detection
  double ratio = 0.8;            // Lowe's ratio test on the two nearest frame descriptors
  double ransac_px = 3.0;        // RANSAC reprojection threshold
  double max_area_ratio = 16;    // projected box area / reference box area must lie in [1/max, max]
  int full_score_inliers = 100;  // score = inliers / min(reference features, this), clamped to [0, 1]
};

class FeatureTargetDetector : public TargetDetector {
 public:
  // `reference`: the desired image, 8-bit BGR (or grey); the target is `box` (clipped to the image) or the non-zero
  // pixels of `mask` (8-bit single channel, the image's size; its box is the mask's bounding box). Describes the
  // target once; an Error when an input is bad or the target has fewer than min_inliers features.
  FeatureTargetDetector(const cv::Mat& reference, const cv::Rect2d& box, const FeatureDetectorParams& params = {});
  FeatureTargetDetector(const cv::Mat& reference, const cv::Mat& mask, const FeatureDetectorParams& params = {});

  std::string name() const override;  // "features-akaze" or "features-orb"
  // At most one detection: mask = the reference mask warped into the frame by the homography, box = its bounding
  // rect (for a box target: the mapped box corners' bounding rect, clipped to the frame). Empty when the target is not
  // found (too few inliers, a degenerate homography, a box outside the frame). The prompt is ignored.
  std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt = {}) override;

  // Reference (target) keypoints; a detection needs min_inliers of them to agree.
  int referenceFeatures() const { return static_cast<int>(reference_kps_.size()); }
  cv::Rect2d referenceBox() const { return box_; }

 private:
  void describeTarget(const cv::Mat& reference);

  FeatureDetectorParams params_;
  cv::Ptr<cv::Feature2D> features_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
  cv::Rect2d box_;
  cv::Mat mask_;  // reference size, 255 on the target
  std::vector<cv::KeyPoint> reference_kps_;
  cv::Mat reference_desc_;
};

// The ROI mode's built-in detector: AKAZE first, ORB where AKAZE finds nothing. On the start views of the
// cluttered-scene servo trials (every 25th pose) AKAZE alone misses 3 of the first 10 targets, ORB alone 4, and the
// pair 2. A feature type that finds too few features on the target is left out; an Error when both do.
class BuiltinTargetDetector : public TargetDetector {
 public:
  BuiltinTargetDetector(const cv::Mat& reference, const cv::Rect2d& box, int min_inliers = 12);
  BuiltinTargetDetector(const cv::Mat& reference, const cv::Mat& mask, int min_inliers = 12);
  std::string name() const override;  // "features-akaze+orb" (or one of the two)
  std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt = {}) override;

 private:
  template <class Target>
  void build(const cv::Mat& reference, const Target& target, int min_inliers);
  std::vector<FeatureTargetDetector> stages_;
};

}  // namespace artvs
