// The desired image's target from a box, a mask or a detector (roi_target.h), and the tracking built from it.
#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/roi/roi_box.h"
#include "artvs/roi/roi_target.h"
#include "common/test_support.h"
#include "roi_test_images.h"

using namespace artvs;
using artvs::test::expectErrorMentioning;
using artvs::test::randomTexture;

namespace {

// A detector with fixed answers, counting its calls (the process boundary has its own tests).
class FixedDetector : public TargetDetector {
 public:
  explicit FixedDetector(std::vector<Detection> answer) : answer_(std::move(answer)) {}
  std::string name() const override { return "fixed"; }
  std::vector<Detection> detect(const cv::Mat&, const std::string& prompt) override {
    ++calls;
    last_prompt = prompt;
    return answer_;
  }
  int calls = 0;
  std::string last_prompt;

 private:
  std::vector<Detection> answer_;
};

// The reference shifted by (dx, dy): the target's box moves with it.
cv::Mat shifted(const cv::Mat& image, double dx, double dy) {
  cv::Mat out;
  const cv::Matx23d m(1, 0, dx, 0, 1, dy);
  cv::warpAffine(image, out, m, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

TEST(RoiTarget, ParseBoxReadsFourNumbersAndNamesTheOptionOtherwise) {
  const cv::Rect2d b = parseBox("10,20.5,30,40", "--roi");
  EXPECT_EQ(b, cv::Rect2d(10, 20.5, 30, 40));
  for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "a,b,c,d", "1,2,3,4x"})
    expectErrorMentioning([&] { parseBox(bad, "~roi_box"); }, "~roi_box must be x,y,w,h");
}

TEST(RoiTarget, UserBoxIsFollowedByTheBuiltInDetectorOfThatRegion) {
  const cv::Mat desired = randomTexture({640, 480}, 3);
  TargetSource source;
  source.box = cv::Rect2d(200, 150, 240, 180);
  const DesiredTarget t = findDesiredTarget(desired, source);
  EXPECT_EQ(t.box, *source.box);
  EXPECT_TRUE(t.mask.empty());
  ASSERT_NE(t.detector, nullptr);
  // The built-in detector of the desired region finds it moved by (-35, 22) in a current frame.
  const auto found = t.detector->detect(shifted(desired, -35, 22), {});
  ASSERT_FALSE(found.empty());
  EXPECT_GT(boxIou(found.front().box, {165, 172, 240, 180}), 0.9) << found.front().box;
  // A box partly outside the image is clipped to it.
  source.box = cv::Rect2d(500, 400, 300, 200);
  EXPECT_EQ(findDesiredTarget(desired, source).box, cv::Rect2d(500, 400, 140, 80));
}

TEST(RoiTarget, MaskGivesItsBoxAndIsKept) {
  const cv::Mat desired = randomTexture({640, 480}, 4);
  TargetSource source;
  source.mask = cv::Mat::zeros(desired.size(), CV_8UC1);
  cv::circle(source.mask, {320, 240}, 90, cv::Scalar(255), cv::FILLED);
  const DesiredTarget t = findDesiredTarget(desired, source);
  EXPECT_EQ(t.box, cv::Rect2d(230, 150, 181, 181));
  EXPECT_EQ(cv::countNonZero(t.mask != source.mask), 0);
  ASSERT_NE(t.detector, nullptr);
  EXPECT_FALSE(t.detector->detect(shifted(desired, 20, -15), {}).empty());
}

TEST(RoiTarget, DetectorFindsTheDesiredTargetAndFollowsTheCurrentFrames) {
  const cv::Mat desired = randomTexture({640, 480}, 5);
  Detection best{{100, 80, 120, 90}, 0.9, cv::Mat::zeros(desired.size(), CV_8UC1)};
  best.mask(cv::Rect(100, 80, 120, 90)).setTo(255);
  auto detector = std::make_shared<FixedDetector>(std::vector<Detection>{best, {{400, 300, 50, 50}, 0.4, {}}});
  TargetSource source;
  source.detector = detector;
  source.prompt = "the red mug";
  const DesiredTarget t = findDesiredTarget(desired, source);
  EXPECT_EQ(t.box, best.box);  // the best (first) detection
  EXPECT_EQ(cv::countNonZero(t.mask), 120 * 90);
  EXPECT_EQ(t.detector, detector);
  EXPECT_EQ(detector->calls, 1);
  EXPECT_EQ(detector->last_prompt, "the red mug");
  // With a box as well, the box is the target and the detector still follows the current frames.
  source.box = cv::Rect2d(10, 10, 50, 50);
  const DesiredTarget boxed = findDesiredTarget(desired, source);
  EXPECT_EQ(boxed.box, *source.box);
  EXPECT_EQ(boxed.detector, detector);
  EXPECT_EQ(detector->calls, 1);
  // The tracking starts with a detection in the first frame, near the last box.
  RoiTrackingParams params;
  params.prompt = source.prompt;
  auto tracking = makeRoiTracking(t, TrackerKind::OpticalFlow, params);
  const RoiUpdate u = tracking->update(desired);
  ASSERT_TRUE(u.box);
  EXPECT_EQ(u.source, RoiSource::Detector);
  EXPECT_EQ(*u.box, best.box);
}

TEST(RoiTarget, BadSourcesAreErrorsThatSayWhy) {
  const cv::Mat desired = randomTexture({640, 480}, 6);
  expectErrorMentioning([&] { findDesiredTarget(desired, {}); }, "give a box, a mask or a detector");
  expectErrorMentioning(
      [&] {
        findDesiredTarget(cv::Mat(), TargetSource{cv::Rect2d(0, 0, 5, 5), {}, {}, {}});
      },
      "desired image is empty");
  TargetSource outside;
  outside.box = cv::Rect2d(5000, 5000, 10, 10);
  expectErrorMentioning([&] { findDesiredTarget(desired, outside); }, "has no pixel inside");
  TargetSource nan_box;
  nan_box.box = cv::Rect2d(NAN, 0, 10, 10);
  expectErrorMentioning([&] { findDesiredTarget(desired, nan_box); }, "not finite");
  TargetSource wrong_mask;
  wrong_mask.mask = cv::Mat(100, 100, CV_8UC1, cv::Scalar(255));
  expectErrorMentioning([&] { findDesiredTarget(desired, wrong_mask); }, "ROI mask is 100 x 100");
  TargetSource empty_mask;
  empty_mask.mask = cv::Mat::zeros(desired.size(), CV_8UC1);
  expectErrorMentioning([&] { findDesiredTarget(desired, empty_mask); }, "no target pixel");
  TargetSource none_found;
  none_found.detector = std::make_shared<FixedDetector>(std::vector<Detection>{});
  expectErrorMentioning([&] { findDesiredTarget(desired, none_found); }, "fixed found no target in the desired image");
  // A flat region has no features for the built-in detector.
  TargetSource flat;
  flat.box = cv::Rect2d(0, 0, 100, 100);
  const cv::Mat grey(480, 640, CV_8UC3, cv::Scalar(128, 128, 128));
  EXPECT_THROW(findDesiredTarget(grey, flat), Error);
}

}  // namespace
