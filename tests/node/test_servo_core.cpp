// The node's per-frame logic (ServoCore) in the multi-rate loop (~loop multirate, docs/camera-rate.md): the
// parameter reaches the live layer's loop, every frame gets a twist (zero with a reason until the worker's first
// result), the state carries the feature age, and the combinations the loop does not run are refused.
#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/node/servo_core.h"
#include "common/random_texture.h"

using namespace artvs;
using namespace artvs::node;

namespace {

constexpr int kWidth = 640, kHeight = 480;

cv::Mat bgrTexture(uint64_t seed) {
  cv::Mat grey = artvs::testing::randomTexture({kWidth, kHeight}, seed), bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
}

cv::Mat shifted(const cv::Mat& image, double dx, double dy) {
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, dy);
  cv::Mat out;
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

CameraInfoMessage info(StampNs stamp) {
  CameraInfoMessage i;
  i.header = {stamp, "camera"};
  i.width = kWidth;
  i.height = kHeight;
  const double k[9] = {500, 0, kWidth / 2.0, 0, 500, kHeight / 2.0, 0, 0, 1};
  std::copy(k, k + 9, i.k);
  return i;
}

}  // namespace

TEST(ServoCoreMultiRate, ZeroTwistsUntilTheFirstResultThenATwistOnEveryFrame) {
  ServoCore core(jsonParams({{"method", "orb"},
                             {"loop", "multirate"},
                             {"autostart", true},
                             {"rotation_alignment", false},
                             {"limits/ramp_in_s", 0.0}}));
  const cv::Mat desired = bgrTexture(21);
  const cv::Mat depth(kHeight, kWidth, CV_32F, cv::Scalar(0.5));
  core.setDesired(desired, depth);
  const cv::Mat current = shifted(desired, 12, -7);
  int waiting = 0, moving = 0, frames = 0;
  double feature_age = -1;
  std::string first_fault;
  bool refreshed = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (moving < 5 && std::chrono::steady_clock::now() < deadline) {
    const StampNs stamp = systemNow();  // the frame's own time, as a camera stamps it
    const ImageMessage colour = imageMessage(current, {stamp, "camera"});
    const ImageMessage d = imageMessage(depth, {stamp, "camera"});
    const FrameResult r = core.process(colour, d, info(stamp));
    ++frames;
    ASSERT_TRUE(r.twist) << "frame " << frames << ": the multi-rate loop answers every frame";
    ASSERT_TRUE(r.twist->twist.allFinite());
    const std::string fault = r.state.value("fault", "");
    if (frames == 1) {  // the run's first frame sets the method up (desired view, alignment): a plain zero
      first_fault = fault;
      EXPECT_EQ(r.twist->twist.norm(), 0.0);
      EXPECT_EQ(r.state["iteration"], 0);
      continue;
    }
    if (!refreshed) refreshed = r.state["refreshes"].get<int>() > 0;
    if (!refreshed) {
      EXPECT_EQ(fault, "waiting_for_features") << "frame " << frames;
    }
    if (fault == "waiting_for_features") {
      ++waiting;
      EXPECT_EQ(r.twist->twist.norm(), 0.0);
      EXPECT_EQ(r.state["feature_age_s"], -1.0);
    } else if (r.twist->twist.norm() > 0) {
      ++moving;
      ASSERT_TRUE(r.state.contains("refreshes")) << r.state.dump();
      EXPECT_GE(r.state["refreshes"].get<int>(), 1);
      feature_age = r.state["feature_age_s"].get<double>();
      EXPECT_GE(feature_age, 0.0);
      EXPECT_LT(feature_age, 5.0);  // below max_feature_age: not stale
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(first_fault, "");
  EXPECT_GE(waiting, 1);  // a result is taken on a later frame than the one it was computed on
  EXPECT_EQ(moving, 5) << "no command after " << frames << " frames";
}

TEST(ServoCoreMultiRate, RefusesTheRoiModeAndAFeatureAgeThatIsNotPositive) {
  try {
    ServoCore core(jsonParams({{"method", "artvs"}, {"loop", "multirate"}, {"roi_box", "10,10,100,100"}}));
    FAIL() << "the ROI mode was accepted in the multi-rate loop";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("multirate"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ServoCore(jsonParams({{"method", "orb"}, {"loop", "multirate"}, {"max_feature_age", 0.0}})), Error);
  EXPECT_THROW(ServoCore(jsonParams({{"method", "orb"}, {"loop", "sometimes"}})), Error);
  EXPECT_NO_THROW(ServoCore(jsonParams({{"method", "orb"}, {"loop", "multirate"}})));
}
