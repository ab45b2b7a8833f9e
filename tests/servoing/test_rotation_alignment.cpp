#include <gtest/gtest.h>

#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "artvs/backbone/builtin_backbone.h"
#include "artvs/servoing/rotation_alignment.h"
#include "artvs/servoing/vit_methods.h"

using namespace artvs;

namespace {

cv::Mat squarePhotoOrEmpty() {
  const char* path = "/usr/share/visp-images-data/ViSP-images/Klimt/Klimt.png";
  if (!std::filesystem::exists(path)) return {};
  const cv::Mat img = cv::imread(path, cv::IMREAD_COLOR);
  const int s = std::min(img.cols, img.rows);
  return img(cv::Rect((img.cols - s) / 2, (img.rows - s) / 2, s, s)).clone();
}

}  // namespace

TEST(RotateImage, NinetyDegreesIsClockwiseOnScreen) {
  cv::Mat img(5, 5, CV_8UC3, cv::Scalar::all(0));
  img.at<cv::Vec3b>(0, 4) = cv::Vec3b(10, 20, 30);  // top right
  const cv::Mat r = rotateImage(img, 90);
  EXPECT_EQ(r.at<cv::Vec3b>(4, 4), cv::Vec3b(10, 20, 30));  // x towards y: top right -> bottom right
  EXPECT_EQ(rotateImage(img, 180).at<cv::Vec3b>(4, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(rotateImage(img, 270).at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(rotateImage(img, -90).at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
  cv::Mat wide(4, 8, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat rw = rotateImage(wide, 90);
  EXPECT_EQ(rw.size(), wide.size());
  EXPECT_EQ(rw.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 255, 255));  // uncovered corners are white
  EXPECT_ANY_THROW(rotateImage(img, 45));
}

TEST(RotationAlignment, UndoesRollsOfEachQuarterTurnWithBuiltinBackbone) {
  const cv::Mat photo = squarePhotoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  for (const AlignmentScore mode : {AlignmentScore::SelectedPairs, AlignmentScore::AllBestBuddies}) {
    VitMethodParams p;
    p.align_score = mode;
    ArtVsMethod method(backbone, p);
    method.setDesired(Frame{photo, cv::Mat(), std::nullopt}, 11);
    for (const int roll : {0, 90, 180, 270}) {
      // The current view is the desired one rotated by `roll`; rotating it by a = -roll restores it.
      const std::optional<int> a = method.alignRotation(Frame{rotateImage(photo, roll), cv::Mat(), std::nullopt});
      ASSERT_TRUE(a.has_value());
      EXPECT_EQ(*a, (360 - roll) % 360) << "roll " << roll << " mode " << static_cast<int>(mode);
    }
  }
}

TEST(RotationAlignment, ScoresAllFourAnglesInOneBatch) {
  const cv::Mat photo = squarePhotoOrEmpty();
  if (photo.empty()) GTEST_SKIP() << "visp-images-data not installed";
  auto backbone = makeBuiltinBackbone();
  const FeatureGrid desired = backbone->extract(photo);
  Rng rng(1);
  const RotationAlignment r = alignRotation(*backbone, desired, rotateImage(photo, 90), {{256, 256}}, rng);
  ASSERT_EQ(r.candidates.size(), 4u);
  EXPECT_EQ(r.angle, 270);
  for (const auto& c : r.candidates) {
    EXPECT_GT(c.buddies, 0);
    if (c.angle != 270) {
      EXPECT_LT(c.score, r.candidates[3].score);
    }
  }
}

#include <Eigen/Geometry>

#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"

TEST(RotationAlignment, UndoesCameraRollsOnRenderedPosterViews) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const Renderer renderer(loadPosterScene(), simulationCamera());
  const Pose goal = desiredCameraPose();
  std::shared_ptr<Backbone> backbone = makeBuiltinBackbone();
  ArtVsMethod method(backbone);
  method.setDesired(Frame{renderer.render(goal).image, cv::Mat(), std::nullopt}, 5);
  for (const int roll : {0, 90, 180, 270}) {
    // Rolling the camera by r about its optical axis turns the image by -r, so the answer is a = r (the caller then
    // rolls back by -a).
    Pose rolled = goal;
    rolled.linear() = goal.linear() * Eigen::AngleAxisd(roll * EIGEN_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
    const std::optional<int> a = method.alignRotation(Frame{renderer.render(rolled).image, cv::Mat(), std::nullopt});
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(*a, roll) << "camera roll " << roll;
  }
}
