#pragma once
// Classical keypoint correspondences for the SIFT-, ORB- and AKAZE-IBVS baselines (METHOD.md section 8): OpenCV
// detectors with their default parameters, FLANN kd-tree + Lowe's ratio test for SIFT, brute-force Hamming with
// cross-check for ORB and AKAZE, keeping the K lowest-distance matches.
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>

#include "artvs/core/correspondence.h"

namespace artvs {

enum class ClassicalKind { Sift, Orb, Akaze };

ClassicalKind classicalKindFromName(const std::string& name);  // "sift", "orb", "akaze"; Error otherwise
std::string classicalKindName(ClassicalKind kind);

// Field names are the preset keys (configs/*.yaml).
struct ClassicalParams {
  int matches = 24;     // K
  double ratio = 0.75;  // Lowe's ratio (SIFT only)
};

struct ClassicalTiming {
  double detect_s = 0, match_s = 0;
  int candidates = 0;  // matches that passed the ratio test / cross-check
};

class ClassicalMatcher {
 public:
  explicit ClassicalMatcher(ClassicalKind kind, const ClassicalParams& params = {});
  // Detects and describes the desired image once.
  void setDesired(const cv::Mat& image);
  // Up to K correspondences, lowest descriptor distance first; empty when nothing matches.
  Correspondences match(const cv::Mat& image, ClassicalTiming* timing = nullptr) const;
  ClassicalKind kind() const { return kind_; }

 private:
  void detect(const cv::Mat& image, std::vector<cv::KeyPoint>& kps, cv::Mat& desc) const;

  ClassicalKind kind_;
  ClassicalParams params_;
  cv::Ptr<cv::Feature2D> detector_;
  cv::Ptr<cv::DescriptorMatcher> matcher_;
  std::vector<cv::KeyPoint> desired_kps_;
  cv::Mat desired_desc_;
};

}  // namespace artvs
