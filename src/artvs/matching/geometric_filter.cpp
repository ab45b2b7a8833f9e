#include "artvs/matching/geometric_filter.h"

#include <opencv2/calib3d.hpp>

namespace artvs {

const char* matchFilterName(MatchFilter filter) { return filter == MatchFilter::Homography ? "homography" : "none"; }

std::vector<bool> homographyInliers(const Correspondences& matches, double tolerance_px) {
  std::vector<bool> keep(matches.size(), true);
  if (matches.size() < 8) return keep;
  std::vector<cv::Point2f> from, to;
  for (const Correspondence& c : matches) {
    from.emplace_back(static_cast<float>(c.current.x()), static_cast<float>(c.current.y()));
    to.emplace_back(static_cast<float>(c.desired.x()), static_cast<float>(c.desired.y()));
  }
  std::vector<uchar> mask;
  const cv::Mat h = cv::findHomography(from, to, cv::RANSAC, tolerance_px, mask, 2000, 0.995);
  if (h.empty() || mask.size() != matches.size()) return keep;
  for (size_t i = 0; i < keep.size(); ++i) keep[i] = mask[i] != 0;
  return keep;
}

}  // namespace artvs
