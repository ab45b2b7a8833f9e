// The multi-rate loop's match tracking: the tracked set follows the frames, a refresh from an older frame is brought
// forward through the frames since before it replaces the set, a refresh that keeps too few points does not.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/servoing/match_tracking.h"
#include "common/random_texture.h"

namespace artvs {
namespace {

cv::Mat texture(cv::Size size, uint64_t seed) { return testing::randomTexture(size, seed); }

// Frame k of a scene sliding by (3, -2) px per frame.
cv::Mat frameAt(const cv::Mat& scene, int k) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 3.0 * k, 0, 1, -2.0 * k);
  cv::Mat out;
  cv::warpAffine(scene, out, m, scene.size(), cv::INTER_CUBIC, cv::BORDER_REFLECT);
  return out;
}

Correspondences matchesOnFrame(int k, int n) {
  Correspondences c;
  for (int i = 0; i < n; ++i) {
    Correspondence m;
    m.current = {80.0 + 25.0 * i + 3.0 * k, 100.0 + 12.0 * (i % 5) - 2.0 * k};
    m.desired = {70.0 + 25.0 * i, 95.0 + 12.0 * (i % 5)};
    m.tile = i;
    c.push_back(m);
  }
  return c;
}

// Every tracked match (its id in `tile`) is where the scene moved its point by frame k; its goal point unchanged.
void expectOnFrame(const Correspondences& got, int k, double tolerance) {
  const Correspondences on_k = matchesOnFrame(k, 32);
  for (const Correspondence& m : got) {
    const auto& want = on_k[static_cast<size_t>(m.tile)];
    EXPECT_LT((m.current - want.current).norm(), tolerance) << m.tile;
    EXPECT_EQ(m.desired, want.desired) << m.tile;
  }
}

TEST(MatchTracking, CarriesTheSetFromFrameToFrame) {
  const cv::Mat scene = texture({400, 300}, 7);
  MatchTracker t;
  t.addFrame(0, frameAt(scene, 0));
  ASSERT_EQ(t.refresh(0, matchesOnFrame(0, 10)), 10);
  EXPECT_EQ(t.sourceFrame(), 0);
  for (int k = 1; k <= 5; ++k) t.addFrame(k, frameAt(scene, k));
  ASSERT_EQ(t.matches().size(), 10u);
  expectOnFrame(t.matches(), 5, 0.1);
  EXPECT_EQ(t.sourceFrame(), 0);
  EXPECT_THROW(t.addFrame(5, frameAt(scene, 5)), Error);  // ids increase
}

TEST(MatchTracking, FullResolutionTrackingIsAsExact) {
  const cv::Mat scene = texture({400, 300}, 17);
  MatchTrackingParams p;
  p.scale = 1;
  MatchTracker t(p);
  t.addFrame(0, frameAt(scene, 0));
  ASSERT_EQ(t.refresh(0, matchesOnFrame(0, 10)), 10);
  for (int k = 1; k <= 3; ++k) t.addFrame(k, frameAt(scene, k));
  ASSERT_EQ(t.matches().size(), 10u);
  expectOnFrame(t.matches(), 3, 0.05);
  MatchTrackingParams bad;
  bad.scale = 0;
  EXPECT_THROW(MatchTracker{bad}, Error);
}

TEST(MatchTracking, ARefreshFromAnOlderFrameIsBroughtForward) {
  const cv::Mat scene = texture({400, 300}, 11);
  MatchTracker t;
  for (int k = 0; k <= 6; ++k) t.addFrame(k, frameAt(scene, k));
  // Computed on frame 2, taken at frame 6: its points are where the scene was at frame 2, and move to frame 6's.
  ASSERT_EQ(t.refresh(2, matchesOnFrame(2, 8)), 8);
  EXPECT_EQ(t.sourceFrame(), 2);
  ASSERT_EQ(t.matches().size(), 8u);
  expectOnFrame(t.matches(), 6, 0.1);
  // Frames before the one in flight are let go; a refresh on a frame no longer held is refused.
  t.keepFrom(4);
  EXPECT_EQ(t.heldFrames(), 3u);
  EXPECT_EQ(t.refresh(3, matchesOnFrame(3, 8)), -1);
  EXPECT_EQ(t.sourceFrame(), 2);
}

TEST(MatchTracking, TooFewPointsDoNotReplaceALiveSetAndALostSetIsDropped) {
  const cv::Mat scene = texture({400, 300}, 13);
  MatchTrackingParams p;
  p.min_points = 6;
  MatchTracker t(p);
  t.addFrame(0, frameAt(scene, 0));
  ASSERT_EQ(t.refresh(0, matchesOnFrame(0, 10)), 10);
  t.addFrame(1, frameAt(scene, 1));
  EXPECT_EQ(t.refresh(1, matchesOnFrame(1, 3)), 3);  // the method found 3: the set of 10 stays
  EXPECT_EQ(t.matches().size(), 10u);
  EXPECT_EQ(t.sourceFrame(), 0);
  // A frame of a different scene: every point fails the check, the set is dropped.
  t.addFrame(2, texture({400, 300}, 99));
  EXPECT_TRUE(t.matches().empty());
  EXPECT_GT(t.droppedSinceRefresh(), 10 - p.min_points);  // a point may pass by chance; too few to keep
}

}  // namespace
}  // namespace artvs
