#include "artvs/features/classical_matcher.h"

#include <algorithm>
#include <cstdlib>

#include <opencv2/flann.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/timer.h"

namespace artvs {

ClassicalKind classicalKindFromName(const std::string& name) {
  if (name == "sift") return ClassicalKind::Sift;
  if (name == "orb") return ClassicalKind::Orb;
  if (name == "akaze") return ClassicalKind::Akaze;
  throw Error("unknown classical method '" + name + "' (expected sift, orb or akaze)");
}

std::string classicalKindName(ClassicalKind kind) {
  switch (kind) {
    case ClassicalKind::Sift: return "sift";
    case ClassicalKind::Orb: return "orb";
    case ClassicalKind::Akaze: return "akaze";
  }
  return "?";
}

ClassicalMatcher::ClassicalMatcher(ClassicalKind kind, const ClassicalParams& params) : kind_(kind), params_(params) {
  switch (kind) {
    case ClassicalKind::Sift:
      detector_ = cv::SIFT::create();
      // FLANN kd-tree (5 trees, 50 checks: the parameters of OpenCV's matching tutorial that the reference follows).
      matcher_ = cv::makePtr<cv::FlannBasedMatcher>(cv::makePtr<cv::flann::KDTreeIndexParams>(5),
                                                    cv::makePtr<cv::flann::SearchParams>(50));
      break;
    case ClassicalKind::Orb:
      detector_ = cv::ORB::create();
      matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING, /*crossCheck=*/true);
      break;
    case ClassicalKind::Akaze:
      detector_ = cv::AKAZE::create();
      matcher_ = cv::BFMatcher::create(cv::NORM_HAMMING, /*crossCheck=*/true);
      break;
  }
}

void ClassicalMatcher::detect(const cv::Mat& image, std::vector<cv::KeyPoint>& kps, cv::Mat& desc) const {
  if (image.empty()) throw Error("classical matcher: empty image");
  cv::Mat grey;
  if (image.channels() == 3) cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  else grey = image;
  detector_->detectAndCompute(grey, cv::noArray(), kps, desc);
}

void ClassicalMatcher::setDesired(const cv::Mat& image) {
  detect(image, desired_kps_, desired_desc_);
  matcher_->clear();
  if (kind_ != ClassicalKind::Sift || desired_desc_.rows < 2) return;
  // FLANN draws its randomized kd-trees from std::rand and cv::theRNG. Seeding both here makes the index, and so
  // every match against it, a function of the desired image alone: a trial replayed alone gives the record it gave
  // in a sharded run. Built once per desired image instead of once per frame.
  constexpr unsigned kFlannSeed = 0x5eed;
  const cv::RNG caller_rng = cv::theRNG();
  cv::theRNG() = cv::RNG(kFlannSeed);
  std::srand(kFlannSeed);
  matcher_->add(std::vector<cv::Mat>{desired_desc_});
  matcher_->train();
  cv::theRNG() = caller_rng;
}

Correspondences ClassicalMatcher::match(const cv::Mat& image, ClassicalTiming* timing) const {
  Stopwatch sw;
  std::vector<cv::KeyPoint> kps;
  cv::Mat desc;
  detect(image, kps, desc);
  const double detect_s = sw.seconds();
  sw.restart();
  std::vector<cv::DMatch> good;
  // FLANN's kd-tree needs at least two descriptors on each side for a 2-NN query.
  if (!desc.empty() && !desired_desc_.empty() && desc.rows >= 2 && desired_desc_.rows >= 2) {
    if (kind_ == ClassicalKind::Sift) {
      std::vector<std::vector<cv::DMatch>> knn;
      matcher_->knnMatch(desc, knn, 2);  // against the index built in setDesired
      for (const auto& pair : knn)
        if (pair.size() == 2 && pair[0].distance < params_.ratio * pair[1].distance) good.push_back(pair[0]);
    } else {
      matcher_->match(desc, desired_desc_, good);
    }
  }
  std::stable_sort(good.begin(), good.end(),
                   [](const cv::DMatch& a, const cv::DMatch& b) { return a.distance < b.distance; });
  const int candidates = static_cast<int>(good.size());
  if (static_cast<int>(good.size()) > params_.matches) good.resize(static_cast<size_t>(params_.matches));
  Correspondences out;
  out.reserve(good.size());
  for (const auto& m : good) {
    Correspondence c;
    const auto& pc = kps[static_cast<size_t>(m.queryIdx)].pt;
    const auto& pd = desired_kps_[static_cast<size_t>(m.trainIdx)].pt;
    c.current = {pc.x, pc.y};
    c.desired = {pd.x, pd.y};
    c.score = -m.distance;
    out.push_back(c);
  }
  if (timing) {
    timing->detect_s = detect_s;
    timing->match_s = sw.seconds();
    timing->candidates = candidates;
  }
  return out;
}

}  // namespace artvs
