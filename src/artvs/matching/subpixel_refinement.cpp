#include "artvs/matching/subpixel_refinement.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {

namespace {

cv::Mat greyWindow(const cv::Mat& image, const cv::Rect& r) {
  cv::Mat grey;
  cv::cvtColor(image(r), grey, cv::COLOR_BGR2GRAY);
  return grey;
}

// Offset in (-0.5, 0.5) of a parabola's vertex through three samples around a maximum.
double vertex(float left, float centre, float right) {
  const double d = static_cast<double>(left) - 2.0 * centre + right;
  return d < 0 ? 0.5 * (static_cast<double>(left) - right) / d : 0.0;
}

}  // namespace

Correspondences refineMatches(const cv::Mat& desired, const cv::Mat& current, const Correspondences& matches,
                              const MatchRefinementParams& p) {
  if (desired.empty() || desired.type() != CV_8UC3 || current.empty() || current.type() != CV_8UC3)
    throw Error("refineMatches: both images must be 8-bit BGR");
  if (p.half_window < 1 || p.search_px < 1) throw Error("refineMatches: window and search must be positive");
  const cv::Rect desired_bounds(0, 0, desired.cols, desired.rows), current_bounds(0, 0, current.cols, current.rows);
  const int h = p.half_window, s = p.search_px;
  Correspondences out;
  out.reserve(matches.size());
  for (const Correspondence& m : matches) {
    const cv::Point d(static_cast<int>(std::lround(m.desired.x())), static_cast<int>(std::lround(m.desired.y())));
    const cv::Point c(static_cast<int>(std::lround(m.current.x())), static_cast<int>(std::lround(m.current.y())));
    const cv::Rect templ(d.x - h, d.y - h, 2 * h + 1, 2 * h + 1);
    const cv::Rect search(c.x - h - s, c.y - h - s, 2 * (h + s) + 1, 2 * (h + s) + 1);
    if ((templ & desired_bounds) != templ || (search & current_bounds) != search) {
      out.push_back(m);
      continue;
    }
    const cv::Mat t = greyWindow(desired, templ);
    cv::Scalar mean, stddev;
    cv::meanStdDev(t, mean, stddev);
    if (stddev[0] < 2.0) {  // a flat window has no place to find: keep the pair as matched
      out.push_back(m);
      continue;
    }
    cv::Mat ncc;
    cv::matchTemplate(greyWindow(current, search), t, ncc, cv::TM_CCOEFF_NORMED);
    double best = 0;
    cv::Point at;
    cv::minMaxLoc(ncc, nullptr, &best, nullptr, &at);
    if (!(best >= p.min_ncc)) continue;  // also drops NaN (a flat window)
    double dx = 0, dy = 0;
    if (at.x > 0 && at.x < ncc.cols - 1)
      dx = vertex(ncc.at<float>(at.y, at.x - 1), ncc.at<float>(at.y, at.x), ncc.at<float>(at.y, at.x + 1));
    if (at.y > 0 && at.y < ncc.rows - 1)
      dy = vertex(ncc.at<float>(at.y - 1, at.x), ncc.at<float>(at.y, at.x), ncc.at<float>(at.y + 1, at.x));
    Correspondence r = m;
    // The desired point's window centre sits at (at + h) in the search window, whose origin is (c - h - s).
    r.current = Eigen::Vector2d(c.x - s + at.x + dx, c.y - s + at.y + dy) + (m.desired - Eigen::Vector2d(d.x, d.y));
    out.push_back(r);
  }
  return out;
}

}  // namespace artvs
