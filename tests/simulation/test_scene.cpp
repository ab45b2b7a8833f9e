// The scene of SIMULATION.md: camera, desired pose, poster loading and texture placement.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "artvs/core/error.h"
#include "artvs/simulation/scene.h"
#include "common/test_support.h"

using namespace artvs;

TEST(Scene, SimulationCameraIsTheHfov65Pinhole) {
  const CameraIntrinsics camera = simulationCamera();
  EXPECT_EQ(camera.width, 1440);
  EXPECT_EQ(camera.height, 1080);
  // 720 / tan(32.5 deg) = 1130.17362 (SIMULATION.md prints 1130.1787, 0.005 px more: the formula is kept).
  EXPECT_NEAR(camera.fx, 1130.17362, 1e-5);
  EXPECT_EQ(camera.fx, camera.fy);
  EXPECT_EQ(camera.cx, 720.0);
  EXPECT_EQ(camera.cy, 540.0);
  EXPECT_NEAR(2.0 * std::atan(camera.cx / camera.fx) * 180.0 / M_PI, 65.0, 1e-9);
}

TEST(Scene, DesiredPoseLooksDownWithImageXAlongMinusWorldY) {
  const Pose wMc = desiredCameraPose();
  const CameraIntrinsics camera = simulationCamera();
  EXPECT_EQ(wMc.translation(), Eigen::Vector3d(0, 0, 0.61));
  EXPECT_NEAR(wMc.linear().determinant(), 1.0, 1e-15);
  const Pose cMw = wMc.inverse();
  auto pixel = [&](const Eigen::Vector3d& world) { return camera.project(cMw * world); };
  EXPECT_LT((pixel({0, 0, 0.01}) - Eigen::Vector2d(camera.cx, camera.cy)).norm(), 1e-9);
  const Eigen::Vector2d minus_y = pixel({0, -0.1, 0.01}) - pixel({0, 0, 0.01});
  const Eigen::Vector2d minus_x = pixel({-0.1, 0, 0.01}) - pixel({0, 0, 0.01});
  EXPECT_GT(minus_y.x(), 100);  // world -y runs to the right
  EXPECT_NEAR(minus_y.y(), 0, 1e-9);
  EXPECT_GT(minus_x.y(), 100);  // world -x runs down
  EXPECT_NEAR(minus_x.x(), 0, 1e-9);
  // SIMULATION.md: the poster overfills the desired image slightly, about 1507 x 1130 px.
  const double poster_px_width = (pixel({0, -0.4, 0.01}) - pixel({0, 0.4, 0.01})).norm();
  const double poster_px_height = (pixel({-0.3, 0, 0.01}) - pixel({0.3, 0, 0.01})).norm();
  EXPECT_NEAR(poster_px_width, 1507, 1);
  EXPECT_NEAR(poster_px_height, 1130, 1);
}

TEST(Scene, DefaultPosterIsCentreCroppedToExactly4By3) {
  const PosterScene scene = loadPosterScene();
  ASSERT_EQ(scene.texture.type(), CV_8UC3);
  EXPECT_EQ(scene.texture.cols * 3, scene.texture.rows * 4);
  EXPECT_EQ(scene.texture.size(), cv::Size(1948, 1461));  // from 2126 x 1463
  const cv::Mat original = cv::imread(defaultPosterPath(), cv::IMREAD_COLOR);
  const cv::Mat centre = original(cv::Rect((2126 - 1948) / 2, (1463 - 1461) / 2, 1948, 1461));
  EXPECT_EQ(cv::norm(centre, scene.texture, cv::NORM_INF), 0.0);
  EXPECT_EQ(loadPosterScene(defaultPosterPath()).texture.size(), scene.texture.size());
}

TEST(Scene, HollywoodPosterIsAlready4By3) {
  ARTVS_REQUIRE_SHARED(path, "benchmark/hollywood/poster.png");
  const PosterScene scene = loadPosterScene(path.string());  // RGBA on disk: loaded as BGR
  EXPECT_EQ(scene.texture.type(), CV_8UC3);
  EXPECT_EQ(scene.texture.size(), cv::Size(1500, 1125));
}

TEST(Scene, UnreadablePosterIsAnErrorNamingThePath) {
  const std::string missing = "/nonexistent/poster-that-is-not-there.png";
  try {
    loadPosterScene(missing);
    FAIL() << "expected an artvs::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const auto dir = std::filesystem::temp_directory_path();
  const std::string empty = (dir / "artvs_test_empty_poster.png").string();
  std::ofstream(empty).close();  // a zero-byte file
  EXPECT_THROW(loadPosterScene(empty), Error);
  const std::string text = (dir / "artvs_test_text_poster.png").string();
  std::ofstream(text) << "not an image";
  EXPECT_THROW(loadPosterScene(text), Error);
  const std::string tiny = (dir / "artvs_test_tiny_poster.png").string();
  cv::imwrite(tiny, cv::Mat(2, 3, CV_8UC3, cv::Scalar::all(7)));  // too small for a 4:3 crop
  EXPECT_THROW(loadPosterScene(tiny), Error);
  std::filesystem::remove(empty);
  std::filesystem::remove(text);
  std::filesystem::remove(tiny);
}

TEST(Scene, TexelZeroIsAtPlusXPlusYAndColumnsRunAlongMinusY) {
  PosterScene scene;
  scene.texture = cv::Mat(1125, 1500, CV_8UC3);
  EXPECT_LT((posterPointFromTexel(scene, 0, 0) - Eigen::Vector3d(0.30, 0.40, 0.01)).norm(), 1e-15);
  EXPECT_LT((posterPointFromTexel(scene, 1500, 1125) - Eigen::Vector3d(-0.30, -0.40, 0.01)).norm(), 1e-15);
  EXPECT_LT((posterPointFromTexel(scene, 750, 562.5) - Eigen::Vector3d(0, 0, 0.01)).norm(), 1e-15);
  const Eigen::Vector3d along_col = posterPointFromTexel(scene, 100, 0) - posterPointFromTexel(scene, 0, 0);
  EXPECT_LT((along_col - Eigen::Vector3d(0, -100 * 0.8 / 1500, 0)).norm(), 1e-15);
}
