#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include <opencv2/core.hpp>

#include "artvs/backbone/builtin_backbone.h"
#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/servoing/view_rectification.h"
#include "artvs/servoing/vit_methods.h"
#include "artvs/simulation/renderer.h"
#include "artvs/simulation/scene.h"
#include "artvs/simulation/trial.h"

using namespace artvs;

namespace {

CameraIntrinsics smallCamera() { return {400, 400, 160, 120, 320, 240}; }

// The z-depth map of the plane n . X = d seen by `camera`.
cv::Mat planeDepth(const CameraIntrinsics& camera, const Eigen::Vector3d& n, double d) {
  cv::Mat depth(camera.height, camera.width, CV_32F);
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const Eigen::Vector3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1);
      depth.at<float>(v, u) = static_cast<float>(d / n.dot(ray));
    }
  return depth;
}

Eigen::Vector2d apply(const cv::Matx33d& h, const Eigen::Vector2d& p) {
  const cv::Vec3d q = h * cv::Vec3d(p.x(), p.y(), 1);
  return {q[0] / q[2], q[1] / q[2]};
}

}  // namespace

TEST(FitViewPlane, RecoversAKnownTiltedPlane) {
  const CameraIntrinsics camera = smallCamera();
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const std::optional<ViewPlane> plane = fitViewPlane(planeDepth(camera, n, 0.6), camera);
  ASSERT_TRUE(plane.has_value());
  EXPECT_LT((plane->normal - n).norm(), 1e-4);
  EXPECT_NEAR(plane->distance, 0.6, 1e-4);
  EXPECT_NEAR(plane->tiltDeg(), 0.7 * 180 / M_PI, 0.01);
}

TEST(FitViewPlane, GivesNoneWithoutUsableDepthAndRefusesAWrongSize) {
  const CameraIntrinsics camera = smallCamera();
  EXPECT_FALSE(fitViewPlane(cv::Mat(), camera).has_value());
  cv::Mat nan(camera.height, camera.width, CV_32F, cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  EXPECT_FALSE(fitViewPlane(nan, camera).has_value());
  EXPECT_FALSE(fitViewPlane(cv::Mat(camera.height, camera.width, CV_32F, cv::Scalar(-1.0)), camera).has_value());
  // Seen edge-on (85 degrees), the plane gives no rectification.
  const Eigen::Vector3d edge_on =
      Eigen::AngleAxisd(85 * M_PI / 180, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitZ();
  EXPECT_FALSE(fitViewPlane(planeDepth(camera, edge_on, 0.6), camera).has_value());
  EXPECT_THROW(fitViewPlane(cv::Mat(10, 10, CV_32F, cv::Scalar(1.0)), camera), Error);
  EXPECT_THROW(fitViewPlane(cv::Mat(camera.height, camera.width, CV_8U, cv::Scalar(1)), camera), Error);
}

// Rectified, the view faces the plane: a square grid on the plane is imaged as a square grid, of side f s / d at
// zoom 1 (the virtual camera keeps the view's centre and focal length), and the view's centre lands at the image's.
TEST(RectifyingHomography, MakesAPlanarGridASquareGridOfTheRightSize) {
  const CameraIntrinsics camera = smallCamera();
  const Eigen::Vector3d n = Eigen::AngleAxisd(0.8, Eigen::Vector3d(2, -1, 0).normalized()) * Eigen::Vector3d::UnitZ();
  const double d = 0.5, side = 0.05;
  const ViewPlane plane{n, d};
  for (const double zoom : {1.0, 1.5}) {
    const cv::Matx33d h = rectifyingHomography(plane, camera, zoom);
    // Two in-plane directions and the point where the optical axis meets the plane.
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1), origin = Eigen::Vector3d::UnitZ() * (d / n.z());
    auto pixel = [&](double i, double j) { return apply(h, camera.project(origin + side * (i * e1 + j * e2))); };
    const Eigen::Vector2d p00 = pixel(0, 0), p10 = pixel(1, 0), p01 = pixel(0, 1), p11 = pixel(1, 1);
    EXPECT_NEAR(p00.x(), 0.5 * (camera.width - 1), 1e-6);
    EXPECT_NEAR(p00.y(), 0.5 * (camera.height - 1), 1e-6);
    const Eigen::Vector2d a = p10 - p00, b = p01 - p00;
    EXPECT_NEAR(a.norm(), zoom * camera.fx * side / d, 1e-6) << "zoom " << zoom;
    EXPECT_NEAR(b.norm(), a.norm(), 1e-6);
    EXPECT_NEAR(a.dot(b), 0, 1e-6);
    EXPECT_LT((p11 - p00 - a - b).norm(), 1e-6);
  }
  EXPECT_THROW(rectifyingHomography(plane, camera, 0), Error);
  EXPECT_THROW(rectifyingHomography(plane, CameraIntrinsics{}, 1), Error);
}

// The depth-rectified alignment (OURS, align_rectify) on a view of the poster tilted by 50 degrees and rolled by
// 37: it reports the tilt it undid, and the roll it finds leaves at most a few degrees about the optical axis.
// Without intrinsics in the frame it scores the view as it is and says so (rectified_tilt -1).
TEST(RotationAlignment, RectifiedAlignmentUndoesTheTiltOfAStronglyTiltedView) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(loadPosterScene(), camera);
  const Pose goal = desiredCameraPose();
  // Orbit about the point the goal camera looks at, tilting by 50 degrees about the camera's x axis, then roll.
  const Eigen::Vector3d target = goal.translation() + goal.linear().col(2) * goal.translation().z();
  Pose tilted = goal;
  tilted.linear() = goal.linear() * Eigen::AngleAxisd(50 * M_PI / 180, Eigen::Vector3d::UnitX()).matrix();
  tilted.translation() = target - tilted.linear().col(2) * goal.translation().z();
  const Pose current_pose = rollAboutOpticalAxis(tilted, 37 * M_PI / 180);

  VitMethodParams p;
  applyAlignmentPreset("fine-1024-rectified", p);
  p.align_size = 512;  // test time
  ArtVsMethod method(makeBuiltinBackbone(), p);
  RenderedFrame d = renderer.render(goal);
  Frame desired{d.image, d.depth, std::nullopt};
  desired.camera = camera;
  method.setDesired(desired, 3);
  RenderedFrame c = renderer.render(current_pose);
  Frame current{c.image, c.depth, std::nullopt};
  current.camera = camera;
  const auto a = method.alignRotation(current);
  ASSERT_TRUE(a.has_value());
  EXPECT_NEAR(a->rectified_tilt, 50, 1.0);
  const double residual = residualRollDeg(rollAboutOpticalAxis(current_pose, -a->angle * M_PI / 180), goal);
  EXPECT_LE(std::abs(residual), 3.0) << "chose " << a->angle;

  current.camera.reset();
  EXPECT_EQ(method.alignRotation(current)->rectified_tilt, -1);
}

// ROI mode compares crops: the default preset keeps working there, and the crops are scored as they are.
TEST(RotationAlignment, RectificationLeavesRoiModeCropsAsTheyAre) {
  if (!std::filesystem::exists(defaultPosterPath())) GTEST_SKIP() << "default poster not installed";
  const CameraIntrinsics camera = simulationCamera();
  const Renderer renderer(loadPosterScene(), camera);
  VitMethodParams p;
  applyAlignmentPreset("fine-1024-rectified", p);
  p.align_size = 512;
  p.roi = true;
  EXPECT_NO_THROW(validate(p));
  ArtVsMethod method(makeBuiltinBackbone(), p);
  RenderedFrame d = renderer.render(desiredCameraPose());
  Frame desired{d.image, d.depth, std::nullopt};
  desired.camera = camera;
  desired.roi = cv::Rect2d(360, 270, 720, 540);
  method.setDesired(desired, 3);
  Frame current = desired;
  const auto a = method.alignRotation(current);
  ASSERT_TRUE(a.has_value());
  EXPECT_EQ(a->rectified_tilt, -1);
  applyAlignmentPreset("fine-1024-rescored", p);
  EXPECT_FALSE(p.align_rectify) << "a preset sets every alignment key";
}
