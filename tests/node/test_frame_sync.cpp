// Frame synchronisation: the three streams of one instant pair by stamp, only the newest complete frame comes out,
// and parts of older instants are dropped once a later frame is complete.
#include <gtest/gtest.h>

#include "artvs/node/frame_sync.h"

namespace artvs::node {
namespace {

ImageMessage image(StampNs t) {
  ImageMessage m;
  m.header.stamp_ns = t;
  return m;
}
CameraInfoMessage info(StampNs t) {
  CameraInfoMessage m;
  m.header.stamp_ns = t;
  return m;
}

TEST(FrameSync, PairsEqualStampsInAnyArrivalOrder) {
  FrameSync sync;
  EXPECT_FALSE(sync.addDepth(image(10)));
  EXPECT_FALSE(sync.addColour(image(10)));
  const auto f = sync.addInfo(info(10));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->colour.header.stamp_ns, 10);
  EXPECT_EQ(f->depth.header.stamp_ns, 10);
  EXPECT_EQ(f->info.header.stamp_ns, 10);
  EXPECT_FALSE(sync.addInfo(info(10)));  // served: a resend does not make a frame again
}

TEST(FrameSync, StampsApartPairOnlyWithinTheSlop) {
  FrameSync exact;
  exact.addColour(image(100));
  exact.addDepth(image(101));
  EXPECT_FALSE(exact.addInfo(info(100)));
  FrameSync loose(5);
  loose.addColour(image(100));
  loose.addDepth(image(96));  // 4 ns apart: within the slop
  const auto f = loose.addInfo(info(105));
  ASSERT_TRUE(f);
  EXPECT_EQ(f->depth.header.stamp_ns, 96);
  EXPECT_FALSE(loose.addColour(image(200)) || loose.addDepth(image(210)) || loose.addInfo(info(200)));
}

TEST(FrameSync, TheNewestCompleteFrameWinsAndOlderPartsAreDropped) {
  FrameSync sync;
  sync.addColour(image(1));
  sync.addColour(image(2));
  sync.addDepth(image(1));
  sync.addDepth(image(2));
  const auto f = sync.addInfo(info(2));  // frame 2 completes; frame 1 lacks only its info
  ASSERT_TRUE(f);
  EXPECT_EQ(f->colour.header.stamp_ns, 2);
  EXPECT_FALSE(sync.addInfo(info(1)));  // too late: frame 1's parts went with frame 2
  // The queue holds three per stream: a colour four frames back is gone.
  for (StampNs t = 10; t < 14; ++t) sync.addColour(image(t));
  sync.addDepth(image(10));
  EXPECT_FALSE(sync.addInfo(info(10)));
  sync.addDepth(image(13));
  EXPECT_TRUE(sync.addInfo(info(13)));
}

}  // namespace
}  // namespace artvs::node
