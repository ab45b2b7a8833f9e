#include "artvs/roi/feature_detector.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/roi_box.h"

namespace artvs {
namespace {

cv::Mat greyImage(const cv::Mat& image, const std::string& what) {
  if (image.empty()) throw Error("feature detector: the " + what + " is empty");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    throw Error("feature detector: the " + what + " must be 8-bit BGR or grey (got type " +
                std::to_string(image.type()) + ")");
  if (image.channels() == 1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// Twice the signed area of a polygon (shoelace); positive when its corners turn as the image box's do.
double signedArea2(const std::vector<cv::Point2f>& quad) {
  double sum = 0;
  for (size_t i = 0; i < quad.size(); ++i) {
    const cv::Point2f& a = quad[i];
    const cv::Point2f& b = quad[(i + 1) % quad.size()];
    sum += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  return sum;
}

}  // namespace

TargetFeatures targetFeaturesFromName(const std::string& name) {
  if (name == "akaze") return TargetFeatures::Akaze;
  if (name == "orb") return TargetFeatures::Orb;
  throw Error("unknown detector features '" + name + "' (expected akaze or orb)");
}

std::string targetFeaturesName(TargetFeatures features) { return features == TargetFeatures::Orb ? "orb" : "akaze"; }

FeatureTargetDetector::FeatureTargetDetector(const cv::Mat& reference, const cv::Rect2d& box,
                                             const FeatureDetectorParams& params)
    : params_(params) {
  if (reference.empty()) throw Error("feature detector: the reference image is empty");
  box_ = clipBox(box, reference.size());
  mask_ = cv::Mat::zeros(reference.size(), CV_8UC1);
  mask_(pixelRect(box_, reference.size())).setTo(255);
  describeTarget(reference);
}

FeatureTargetDetector::FeatureTargetDetector(const cv::Mat& reference, const cv::Mat& mask,
                                             const FeatureDetectorParams& params)
    : params_(params) {
  if (reference.empty()) throw Error("feature detector: the reference image is empty");
  checkMask(mask, reference.size());
  box_ = maskBox(mask);
  mask_ = (mask > 0);  // 0 / 255 whatever the mask's foreground value
  describeTarget(reference);
}

void FeatureTargetDetector::describeTarget(const cv::Mat& reference) {
  if (params_.min_inliers < 4) throw Error("feature detector: min_inliers must be at least 4 (a homography)");
  if (!(params_.ratio > 0 && params_.ratio <= 1)) throw Error("feature detector: the ratio must lie in (0, 1]");
  if (!(params_.max_area_ratio >= 1)) throw Error("feature detector: max_area_ratio must be at least 1");
  if (params_.full_score_inliers < 1) throw Error("feature detector: full_score_inliers must be positive");
  if (params_.features == TargetFeatures::Orb) {
    // ORB keeps its N strongest corners per image: more than the default 500, so that a target that fills a small
    // part of the frame keeps enough of its own.
    features_ = cv::ORB::create(2000);
  } else {
    features_ = cv::AKAZE::create();
  }
  matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING);
  features_->detectAndCompute(greyImage(reference, "reference image"), mask_, reference_kps_, reference_desc_);
  if (static_cast<int>(reference_kps_.size()) < params_.min_inliers)
    throw Error("feature detector: the target has " + std::to_string(reference_kps_.size()) + " " +
                targetFeaturesName(params_.features) + " features, fewer than min_inliers = " +
                std::to_string(params_.min_inliers) + " (a larger or more textured target is needed)");
}

std::string FeatureTargetDetector::name() const { return "features-" + targetFeaturesName(params_.features); }

std::vector<Detection> FeatureTargetDetector::detect(const cv::Mat& frame, const std::string& /*prompt*/) {
  const cv::Mat grey = greyImage(frame, "frame");
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  features_->detectAndCompute(grey, cv::noArray(), kps, desc);
  if (desc.rows < 2) return {};
  std::vector<std::vector<cv::DMatch>> knn;
  matcher_->knnMatch(reference_desc_, desc, knn, 2);
  std::vector<cv::Point2f> from, to;
  for (const auto& pair : knn) {
    if (pair.size() < 2 || !(pair[0].distance < params_.ratio * pair[1].distance)) continue;
    from.push_back(reference_kps_[static_cast<size_t>(pair[0].queryIdx)].pt);
    to.push_back(kps[static_cast<size_t>(pair[0].trainIdx)].pt);
  }
  if (static_cast<int>(from.size()) < params_.min_inliers) return {};
  std::vector<unsigned char> inlier_flags;
  const cv::Mat h = cv::findHomography(from, to, cv::RANSAC, params_.ransac_px, inlier_flags, 2000, 0.995);
  if (h.empty()) return {};
  const int inliers = cv::countNonZero(inlier_flags);
  if (inliers < params_.min_inliers) return {};

  // Degenerate fits: a corner mapped through infinity (w of another sign than the box centre's), a folded or
  // mirrored quad, an absurd scale.
  const cv::Matx33d hm(h);
  const double centre_w = (hm * cv::Vec3d(box_.x + box_.width / 2, box_.y + box_.height / 2, 1))[2];
  const std::array<cv::Point2d, 4> corners{cv::Point2d(box_.x, box_.y), cv::Point2d(box_.x + box_.width, box_.y),
                                           cv::Point2d(box_.x + box_.width, box_.y + box_.height),
                                           cv::Point2d(box_.x, box_.y + box_.height)};
  std::vector<cv::Point2f> quad;
  for (const cv::Point2d& c : corners) {
    const cv::Vec3d p = hm * cv::Vec3d(c.x, c.y, 1);
    if (!(p[2] * centre_w > 1e-12) || !std::isfinite(p[0] / p[2]) || !std::isfinite(p[1] / p[2])) return {};
    quad.emplace_back(static_cast<float>(p[0] / p[2]), static_cast<float>(p[1] / p[2]));
  }
  if (!cv::isContourConvex(quad)) return {};
  const double area = signedArea2(quad) / 2;
  const double ratio = area / box_.area();
  if (!(ratio >= 1 / params_.max_area_ratio && ratio <= params_.max_area_ratio)) return {};

  double x0 = quad[0].x, y0 = quad[0].y, x1 = x0, y1 = y0;
  for (const cv::Point2f& p : quad) {
    x0 = std::min<double>(x0, p.x), y0 = std::min<double>(y0, p.y);
    x1 = std::max<double>(x1, p.x), y1 = std::max<double>(y1, p.y);
  }
  const cv::Rect2d box = cv::Rect2d(x0, y0, x1 - x0, y1 - y0) & cv::Rect2d(0, 0, frame.cols, frame.rows);
  if (box.width < 1 || box.height < 1) return {};  // the target lies outside the frame
  Detection d;
  d.box = box;
  d.score =
      std::clamp(static_cast<double>(inliers) / std::min(referenceFeatures(), params_.full_score_inliers), 0.0, 1.0);
  cv::warpPerspective(mask_, d.mask, h, frame.size(), cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
  // The box of the warped mask: as tight as a segmenter's (a mask target's box corners would add background).
  const cv::Rect tight = cv::boundingRect(d.mask);
  if (tight.area() > 0) d.box = cv::Rect2d(tight);
  return {d};
}

template <class Target>
void BuiltinTargetDetector::build(const cv::Mat& reference, const Target& target, int min_inliers) {
  std::string why;
  for (const TargetFeatures f : {TargetFeatures::Akaze, TargetFeatures::Orb}) {
    FeatureDetectorParams params;
    params.features = f;
    params.min_inliers = min_inliers;
    try {
      stages_.emplace_back(reference, target, params);
    } catch (const Error& e) {
      if (why.empty()) why = e.what();
      if (std::string(e.what()).find("fewer than min_inliers") == std::string::npos) throw;  // bad input
    }
  }
  if (stages_.empty()) throw Error(why);
}

BuiltinTargetDetector::BuiltinTargetDetector(const cv::Mat& reference, const cv::Rect2d& box, int min_inliers) {
  build(reference, box, min_inliers);
}

BuiltinTargetDetector::BuiltinTargetDetector(const cv::Mat& reference, const cv::Mat& mask, int min_inliers) {
  build(reference, mask, min_inliers);
}

std::string BuiltinTargetDetector::name() const {
  const std::string prefix = "features-";
  std::string n = prefix;
  for (size_t i = 0; i < stages_.size(); ++i) {
    if (i > 0) n.push_back('+');
    n.append(stages_[i].name(), prefix.size());
  }
  return n;
}

std::vector<Detection> BuiltinTargetDetector::detect(const cv::Mat& frame, const std::string& prompt) {
  for (FeatureTargetDetector& stage : stages_)
    if (std::vector<Detection> found = stage.detect(frame, prompt); !found.empty()) return found;
  return {};
}

}  // namespace artvs
