// The MoveIt Servo relay: exact frame change, the re-send rate's behaviour on a fake clock, and a zero at once on
// every fault; static transform chains as /tf_static gives them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "artvs/core/error.h"
#include "artvs/node/twist_relay.h"

namespace artvs::node {
namespace {

struct Sent {
  TwistMessage twist;
  std::string why;
};

struct RelayHarness {
  double wall = 0;
  StampNs stamp = 1000;
  std::vector<Sent> sent;
  TwistRelay relay;
  explicit RelayHarness(TwistRelayConfig c)
      : relay(
            c,
            [this](const TwistMessage& t, const std::string& why) {
              sent.push_back({t, why});
            },
            [this] { return stamp; }, [this] { return wall; }) {}
};

// The camera 0.1 m ahead of tool0 along z, rotated 90 degrees about tool0's z.
Pose toolFromCamera() {
  Pose t = Pose::Identity();
  t.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(0, 0, 0.1);
  return t;
}

TwistMessage cameraTwist(const Twist& v) { return {Header{5, "camera_color_optical_frame"}, v}; }

TEST(TwistRelay, ExpressesTheCameraTwistAtTheToolOriginExactly) {
  TwistRelayConfig c;
  c.tool_from_camera = toolFromCamera();
  RelayHarness h(c);
  // A pure rotation about the camera's x axis (0.2 rad/s): in tool0 it is a rotation about tool0's y axis (x_c ->
  // y_t), and tool0's origin, 0.1 m behind the camera on that axis' normal, moves: v = -w x p = -(0,0.2,0) x (0,0,0.1).
  Twist v;
  v << 0, 0, 0, 0.2, 0, 0;
  h.relay.onCommand(cameraTwist(v));
  ASSERT_EQ(h.sent.size(), 1u);
  const Twist& out = h.sent[0].twist.twist;
  EXPECT_NEAR(out[0], -0.02, 1e-15);
  EXPECT_NEAR(out[1], 0, 1e-15);
  EXPECT_NEAR(out[2], 0, 1e-15);
  EXPECT_NEAR(out[3], 0, 1e-15);
  EXPECT_NEAR(out[4], 0.2, 1e-15);
  EXPECT_NEAR(out[5], 0, 1e-15);
  EXPECT_EQ(h.sent[0].twist.header.frame_id, "tool0");
  EXPECT_EQ(h.sent[0].twist.header.stamp_ns, 1000);
}

TEST(TwistRelay, ResendsWithFreshStampsUntilTheCommandIsStaleThenOneZero) {
  TwistRelayConfig c;
  c.tool_from_camera = Pose::Identity();
  c.timeout_s = 0.05;
  RelayHarness h(c);
  Twist v = Twist::Zero();
  v[2] = 0.01;
  h.relay.onCommand(cameraTwist(v));
  for (int i = 1; i <= 10; ++i) {  // 100 Hz for 0.1 s
    h.wall = i * 0.01;
    h.stamp = 1000 + i;
    h.relay.tick();
  }
  // 1 + 5 re-sends within the timeout (t = 0.01 .. 0.05), then one zero at t = 0.06, then nothing.
  ASSERT_EQ(h.sent.size(), 7u);
  for (int i = 1; i <= 5; ++i) {
    EXPECT_EQ(h.sent[i].why, "resend");
    EXPECT_EQ(h.sent[i].twist.twist[2], 0.01);
    EXPECT_EQ(h.sent[i].twist.header.stamp_ns, 1000 + i);  // a fresh stamp each time
  }
  EXPECT_EQ(h.sent[6].why, "stale_command");
  EXPECT_TRUE(h.sent[6].twist.twist.isZero(0));
  EXPECT_FALSE(h.relay.active());
}

TEST(TwistRelay, EveryFaultIsAZeroAtOnceAndIsNotResent) {
  TwistRelayConfig c;
  c.tool_from_camera = Pose::Identity();
  RelayHarness h(c);
  Twist v = Twist::Constant(0.01);
  Twist nan = v;
  nan[4] = std::nan("");
  for (const auto& [input, why] :
       std::vector<std::pair<Twist, std::string>>{{Twist::Zero(), "zero_command"}, {nan, "non_finite_command"}}) {
    h.relay.onCommand(cameraTwist(v));
    h.relay.onCommand(cameraTwist(input));
    EXPECT_EQ(h.sent.back().why, why);
    EXPECT_TRUE(h.sent.back().twist.twist.isZero(0));
    const size_t n = h.sent.size();
    h.relay.tick();
    EXPECT_EQ(h.sent.size(), n) << why;  // nothing re-sent after the zero
  }
  h.relay.onCommand(cameraTwist(v));
  h.relay.stop("node_shutdown");
  EXPECT_EQ(h.sent.back().why, "node_shutdown");
  EXPECT_TRUE(h.sent.back().twist.twist.isZero(0));
}

TEST(TwistRelay, SaturatesInTheToolFrameKeepingTheDirection) {
  TwistRelayConfig c;
  c.tool_from_camera = Pose::Identity();
  c.max_linear = 0.1;
  RelayHarness h(c);
  Twist v;
  v << 0.4, -0.2, 0, 0.1, 0, 0;
  h.relay.onCommand(cameraTwist(v));
  const Twist expected = v * 0.25;  // one factor for all six
  EXPECT_TRUE(h.sent[0].twist.twist.isApprox(expected, 1e-15));
}

TEST(TwistRelay, TransformsFromTheStaticChainOrAZeroWithoutOne) {
  TwistRelayConfig c;  // no parameter: /tf_static
  RelayHarness h(c);
  Twist v = Twist::Zero();
  v[3] = 0.2;
  h.relay.onCommand(cameraTwist(v));
  EXPECT_EQ(h.sent.back().why.rfind("no_transform", 0), 0u);
  EXPECT_TRUE(h.sent.back().twist.twist.isZero(0));
  // RealSense's chain: tool0 -> camera_link -> camera_color_optical_frame, split into two static transforms.
  Pose a = Pose::Identity(), b = toolFromCamera();
  a.translation() = Eigen::Vector3d(0, 0, 0.1);
  b.translation().setZero();
  h.relay.transforms().set("tool0", "camera_link", a);
  h.relay.transforms().set("camera_link", "camera_color_optical_frame", b);
  const auto tMc = h.relay.transforms().lookup("tool0", "camera_color_optical_frame");
  ASSERT_TRUE(tMc);
  EXPECT_TRUE(tMc->matrix().isApprox(toolFromCamera().matrix(), 1e-15));
  EXPECT_TRUE(h.relay.transforms()
                  .lookup("camera_color_optical_frame", "tool0")
                  ->matrix()
                  .isApprox(toolFromCamera().inverse().matrix(), 1e-15));
  EXPECT_FALSE(h.relay.transforms().lookup("tool0", "elsewhere"));
  h.relay.onCommand(cameraTwist(v));
  EXPECT_EQ(h.sent.back().why, "command");
  EXPECT_NEAR(h.sent.back().twist.twist[0], -0.02, 1e-15);
}

TEST(TwistRelay, RefusesABadConfiguration) {
  TwistRelayConfig c;
  c.rate_hz = 0;
  EXPECT_THROW(RelayHarness{c}, Error);
  c = TwistRelayConfig{};
  c.tool_frame = "";
  EXPECT_THROW(RelayHarness{c}, Error);
}

}  // namespace
}  // namespace artvs::node
