#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/core/random.h"
#include "artvs/roi/feature_detector.h"
#include "artvs/roi/roi_box.h"
#include "artvs/simulation/cluttered_scene.h"
#include "artvs/simulation/poses.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

SceneObject solidObject(cv::Scalar bgr, Eigen::Vector2d centre, double z, double yaw = 0) {
  SceneObject o;
  o.texture = cv::Mat(60, 80, CV_8UC3, bgr);
  o.centre = centre;
  o.z = z;
  o.yaw = yaw;
  return o;
}

ClutteredScene twoOverlapping() {
  ClutteredScene s;
  s.ground_texture = cv::Mat(300, 400, CV_8UC3, cv::Scalar(0, 255, 0));
  s.objects.push_back(solidObject({0, 0, 255}, {0.0, 0.0}, 0.02));   // red, low
  s.objects.push_back(solidObject({255, 0, 0}, {0.0, 0.08}, 0.06));  // blue, higher, half over the red one
  return s;
}

Eigen::Vector2d project(const Pose& wMc, const Eigen::Vector3d& w) {
  return simulationCamera().project(wMc.inverse() * w);
}

}  // namespace

TEST(ClutteredScene, HigherObjectsOccludeInColourDepthAndLabels) {
  const ClutteredRenderer renderer(twoOverlapping(), simulationCamera());
  const Pose wMc = desiredCameraPose();
  const ClutteredFrame f = renderer.render(wMc);
  // World y runs to image -x: the blue object's centre (y = 0.08) lies left of the red one's.
  const Eigen::Vector2d red = project(wMc, {0, -0.06, 0.02}), overlap = project(wMc, {0, 0.04, 0.06}),
                        blue = project(wMc, {0, 0.12, 0.06}), ground = project(wMc, {0.25, 0.35, 0.0});
  auto at = [&](const Eigen::Vector2d& p) { return cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y())); };
  EXPECT_EQ(f.labels.at<uchar>(at(red)), 1);
  EXPECT_EQ(f.labels.at<uchar>(at(overlap)), 2);  // both project here: the higher one shows
  EXPECT_EQ(f.labels.at<uchar>(at(blue)), 2);
  EXPECT_EQ(f.labels.at<uchar>(at(ground)), 0);
  EXPECT_EQ(f.image.at<cv::Vec3b>(at(overlap)), cv::Vec3b(255, 0, 0));
  EXPECT_EQ(f.image.at<cv::Vec3b>(at(red)), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(f.image.at<cv::Vec3b>(at(ground)), cv::Vec3b(0, 255, 0));
  // The camera looks straight down from 0.61 m: depth = 0.61 - plane height.
  EXPECT_NEAR(f.depth.at<float>(at(overlap)), 0.55, 1e-5);
  EXPECT_NEAR(f.depth.at<float>(at(red)), 0.59, 1e-5);
  EXPECT_NEAR(f.depth.at<float>(at(ground)), 0.61, 1e-5);
  // The blue object is whole; the red one is partly hidden (the blue one covers a quarter of its width... and more
  // since it is nearer the camera).
  EXPECT_NEAR(f.visible[1], 1.0, 1e-9);
  EXPECT_GT(f.visible[0], 0.3);
  EXPECT_LT(f.visible[0], 0.8);
}

TEST(ClutteredScene, BoxesAreTheProjectedOutlinesOfVisiblePixels) {
  ClutteredScene s = twoOverlapping();
  s.objects[1].centre = {0.0, 0.25};  // apart now
  s.objects[1].yaw = 0.4;
  const ClutteredRenderer renderer(s, simulationCamera());
  // A tilted view: the corners' projections bound each box to within a pixel.
  Pose wMc = desiredCameraPose();
  wMc.linear() = wMc.linear() * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const ClutteredFrame f = renderer.render(wMc);
  for (size_t i = 0; i < 2; ++i) {
    const SceneObject& o = s.objects[i];
    const Eigen::Vector3d ax(std::cos(o.yaw), std::sin(o.yaw), 0), ay(-std::sin(o.yaw), std::cos(o.yaw), 0);
    double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
    for (const double sx : {-0.5, 0.5})
      for (const double sy : {-0.5, 0.5}) {
        const Eigen::Vector2d p =
            project(wMc, Eigen::Vector3d(o.centre.x(), o.centre.y(), o.z) + sx * o.width_m * ax + sy * o.height_m * ay);
        x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y()), x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
      }
    const cv::Rect2d& b = f.boxes[i];
    EXPECT_NEAR(b.x, x0, 1.5) << i;
    EXPECT_NEAR(b.y, y0, 1.5) << i;
    EXPECT_NEAR(b.x + b.width, x1, 1.5) << i;
    EXPECT_NEAR(b.y + b.height, y1, 1.5) << i;
    EXPECT_EQ(cv::countNonZero(f.mask(static_cast<int>(i))), cv::countNonZero(f.labels == static_cast<int>(i + 1)));
  }
}

TEST(ClutteredScene, SeededScenesFromDebianImages) {
  if (!std::filesystem::exists(ClutterParams{}.object_image)) GTEST_SKIP() << "visp-images-data not installed";
  const ClutteredScene a = makeClutteredScene(3), b = makeClutteredScene(3), c = makeClutteredScene(4);
  ASSERT_EQ(a.objects.size(), 5u);
  for (size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].centre, b.objects[i].centre);
    EXPECT_EQ(cv::norm(a.objects[i].texture, b.objects[i].texture), 0.0);
  }
  EXPECT_NE(a.objects[1].centre, c.objects[1].centre);
  // No distractor shares a pixel of the target's texture, in any seeded scene.
  for (uint64_t seed = 0; seed < 40; ++seed) {
    const ClutteredScene s = makeClutteredScene(seed);
    for (size_t i = 1; i < s.objects.size(); ++i)
      ASSERT_EQ((s.objects[i].crop & s.objects[0].crop).area(), 0) << "seed " << seed << ", object " << i;
  }
  // At the desired pose the target (near the centre) is visible in every seeded scene.
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const ClutteredRenderer r(makeClutteredScene(seed), simulationCamera());
    const ClutteredFrame f = r.render(desiredCameraPose());
    EXPECT_GT(f.visible[0], 0.0) << seed;
    EXPECT_GT(f.boxes[0].area(), 100.0) << seed;
    EXPECT_EQ(f.image.size(), cv::Size(1440, 1080));
  }
  ClutterParams bad;
  bad.object_image = "/nonexistent.png";
  EXPECT_THROW(makeClutteredScene(1, bad), Error);
  bad = {};
  bad.objects = 0;
  EXPECT_THROW(makeClutteredScene(1, bad), Error);
}

// The clutter moved between the desired view and the run: every distractor elsewhere, the target and the ground as
// they were, so the target's pixels at the desired pose are the same in both scenes.
TEST(ClutteredScene, RearrangedDistractorsMoveAndTheTargetStays) {
  if (!std::filesystem::exists(ClutterParams{}.object_image)) GTEST_SKIP() << "visp-images-data not installed";
  const ClutterParams p;
  const ClutteredScene a = makeClutteredScene(8), moved = rearrangeDistractors(a, 8);
  ASSERT_EQ(moved.objects.size(), a.objects.size());
  EXPECT_EQ(moved.target, a.target);
  for (size_t i = 0; i < a.objects.size(); ++i) {
    const SceneObject &before = a.objects[i], &after = moved.objects[i];
    EXPECT_EQ(cv::norm(before.texture, after.texture), 0.0);
    if (static_cast<int>(i) == a.target) {
      EXPECT_EQ(before.centre, after.centre);
      EXPECT_EQ(before.yaw, after.yaw);
      EXPECT_EQ(before.z, after.z);
      continue;
    }
    EXPECT_GT((before.centre - after.centre).norm(), 1e-3) << i;
    EXPECT_LE(std::abs(after.centre.x()), p.spread_x);
    EXPECT_LE(std::abs(after.centre.y()), p.spread_y);
    EXPECT_GE(after.z, p.min_z);
    EXPECT_LT(after.z, a.objects[static_cast<size_t>(a.target)].z);  // the target stays on top
  }
  const ClutteredFrame f0 = ClutteredRenderer(a, simulationCamera()).render(desiredCameraPose());
  const ClutteredFrame f1 = ClutteredRenderer(moved, simulationCamera()).render(desiredCameraPose());
  const cv::Mat target0 = f0.mask(a.target), target1 = f1.mask(a.target);
  EXPECT_EQ(cv::countNonZero(target0 != target1), 0);
  cv::Mat diff;
  cv::absdiff(f0.image, f1.image, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_EQ(cv::countNonZero(diff & target0), 0) << "the target looks the same";
  EXPECT_GT(cv::countNonZero(diff), 10000) << "the distractors moved";
  // Seeded: the same arrangement again.
  EXPECT_EQ(rearrangeDistractors(a, 8).objects[1].centre, moved.objects[1].centre);
  EXPECT_NE(rearrangeDistractors(a, 9).objects[1].centre, moved.objects[1].centre);
}

// The built-in detector of the ROI mode falls back to ORB where AKAZE finds nothing: the start view of the cluttered
// servo trial 100 (its scene seed as SimTrials::clutterSeed draws it), where the target is small and tilted.
TEST(ClutteredScene, BuiltinDetectorFallsBackToOrbWhereAkazeFindsNothing) {
  if (!std::filesystem::exists(ClutterParams{}.object_image)) GTEST_SKIP() << "visp-images-data not installed";
  const ClutteredRenderer r(makeClutteredScene(Rng::forStream(0, 1000000 + 100).next()), simulationCamera());
  const ClutteredFrame desired = r.render(desiredCameraPose());
  const ClutteredFrame start = r.render(sampleInitialPoses()[100].wMc);
  const cv::Mat mask = desired.mask(r.scene().target);
  BuiltinTargetDetector builtin(desired.image, mask);
  ASSERT_EQ(builtin.name(), "features-akaze+orb");
  EXPECT_TRUE(FeatureTargetDetector(desired.image, mask).detect(start.image).empty()) << "AKAZE alone finds it now";
  const auto found = builtin.detect(start.image);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_GT(boxIou(found[0].box, start.boxes[static_cast<size_t>(r.scene().target)]), 0.9);
  // Where AKAZE finds the target, its answer is the detector's.
  const ClutteredFrame near = r.render(desiredCameraPose() * Eigen::Translation3d(0.02, -0.01, 0.05));
  const auto akaze = FeatureTargetDetector(desired.image, mask).detect(near.image);
  ASSERT_EQ(akaze.size(), 1u);
  EXPECT_EQ(builtin.detect(near.image).front().box, akaze.front().box);
}
