// Point tracking (pyramidal LK with the forward-backward check): exact under a known shift and a known homography,
// points that leave the image or whose neighbourhood changes are dropped.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/features/point_tracking.h"
#include "common/random_texture.h"

namespace artvs {
namespace {

cv::Mat texture(cv::Size size, uint64_t seed) { return testing::randomTexture(size, seed); }

std::vector<cv::Point2f> grid(cv::Size size, int n, float margin) {
  std::vector<cv::Point2f> p;
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k)
      p.emplace_back(margin + (static_cast<float>(size.width) - 2 * margin) * static_cast<float>(i) / (n - 1),
                     margin + (static_cast<float>(size.height) - 2 * margin) * static_cast<float>(k) / (n - 1));
  return p;
}

cv::Point2f apply(const cv::Matx33d& h, const cv::Point2f& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x, p.y, 1);
  return {static_cast<float>(q[0] / q[2]), static_cast<float>(q[1] / q[2])};
}

TEST(PointTracking, CarriesPointsUnderAKnownHomography) {
  const cv::Mat a = texture({480, 360}, 3);
  // A shift with a little rotation, scale and perspective, as between two frames of a servo run.
  const cv::Matx33d h(1.01, -0.02, 4.5, 0.015, 0.99, -3.25, 2e-5, -1e-5, 1);
  cv::Mat b;
  cv::warpPerspective(a, b, cv::Mat(h), a.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  const auto points = grid(a.size(), 7, 40);
  std::vector<cv::Point2f> tracked;
  const auto keep = trackPoints(buildTrackingPyramid(a), buildTrackingPyramid(b), points, tracked);
  ASSERT_EQ(keep.size(), points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(keep[i]) << i;
    EXPECT_LT(cv::norm(tracked[i] - apply(h, points[i])), 0.1) << i;
  }
}

TEST(PointTracking, DropsPointsThatLeaveTheImageOrChange) {
  const cv::Mat a = texture({320, 240}, 5);
  const cv::Matx33d shift(1, 0, 12, 0, 1, 0, 0, 0, 1);  // 12 px right
  cv::Mat b;
  cv::warpPerspective(a, b, cv::Mat(shift), a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  // A new texture over one region of b: the point there cannot be followed back to where it started.
  texture({60, 60}, 99).copyTo(b(cv::Rect(130, 90, 60, 60)));
  const std::vector<cv::Point2f> points = {{40, 40}, {315, 120}, {148, 120}, {250, 200}};
  std::vector<cv::Point2f> tracked;
  const auto keep = trackPoints(buildTrackingPyramid(a), buildTrackingPyramid(b), points, tracked);
  EXPECT_TRUE(keep[0]);
  EXPECT_FALSE(keep[1]);  // would land at x = 327, outside
  EXPECT_FALSE(keep[2]);  // its neighbourhood is new
  EXPECT_TRUE(keep[3]);
  EXPECT_LT(cv::norm(tracked[0] - cv::Point2f(52, 40)), 0.05);
  EXPECT_LT(cv::norm(tracked[3] - cv::Point2f(262, 200)), 0.05);
}

TEST(PointTracking, BadImagesAreErrors) {
  const cv::Mat a = texture({64, 48}, 1);
  std::vector<cv::Point2f> out;
  const TrackingPyramid p = buildTrackingPyramid(a);
  EXPECT_THROW(buildTrackingPyramid(cv::Mat()), Error);
  EXPECT_THROW(trackPoints(p, TrackingPyramid(), {{1, 1}}, out), Error);
  EXPECT_THROW(trackPoints(p, buildTrackingPyramid(texture({48, 64}, 1)), {{1, 1}}, out), Error);
  EXPECT_THROW(trackingGrey(cv::Mat(4, 4, CV_32F)), Error);
  EXPECT_TRUE(trackPoints(p, p, {}, out).empty());
}

}  // namespace
}  // namespace artvs
