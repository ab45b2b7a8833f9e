// The geometric grasp judgement on hand-placed cases: a bottle lying on the table along world x (grasp axis across
// it, along world y), a top-down gripper, and each way a grasp fails.
#include <cmath>

#include <gtest/gtest.h>

#include "artvs/simulation/grasp_geometry.h"

using namespace artvs;

namespace {

GraspObject bottle(double x = 0, double y = 0, double yaw = 0) {
  GraspObject b;  // radius 35 mm, 220 mm long, graspable over +-60 mm
  b.wMo = Pose::Identity();
  b.wMo.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  b.wMo.translation() = Eigen::Vector3d(x, y, 0);
  return b;
}

// Top-down: approach along world -z, closing along world y turned by `yaw` about the vertical, tips at `tip`.
Pose gripperAt(const Eigen::Vector3d& tip, double yaw = 0, double tilt = 0) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, 1, 0);
  R.col(1) = Eigen::Vector3d(1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  Pose wMg = Pose::Identity();
  wMg.linear() =
      Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * R * Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY());
  wMg.translation() = tip;
  return wMg;
}

constexpr double kTip = 0.02;  // below the bottle's waist (35 mm), above the table

}  // namespace

TEST(GraspGeometry, CentredTopDownGraspSucceeds) {
  const GraspJudgement j = judgeGrasp(gripperAt({0, 0, kTip}), bottle(), {}, 0.0);
  EXPECT_TRUE(j.success) << j.reason;
  EXPECT_EQ(j.reason, "ok");
  EXPECT_NEAR(j.yaw_error_deg, 0, 1e-9);
  EXPECT_NEAR(j.tip_height_m, kTip, 1e-12);
  // Small errors inside every tolerance still hold.
  EXPECT_TRUE(judgeGrasp(gripperAt({0.04, 0.002, kTip}, 15 * M_PI / 180), bottle(), {}, 0.0).success);
  // Turned, a finger edge reaches further across: 5 mm off then puts a pad corner on the bottle.
  EXPECT_EQ(judgeGrasp(gripperAt({0.04, 0.005, kTip}, 15 * M_PI / 180), bottle(), {}, 0.0).reason, "jaw_on_object");
  // The object's own yaw is what counts: a bottle turned 90 degrees wants the gripper turned with it.
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, kTip}), bottle(0, 0, M_PI / 2), {}, 0.0).reason, "yaw");
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0, kTip}, M_PI / 2), bottle(0, 0, M_PI / 2), {}, 0.0).success);
}

TEST(GraspGeometry, OffsetBeyondToleranceFails) {
  // Along the bottle: the finger pads (22 mm) must stay on the body's +-60 mm.
  EXPECT_TRUE(judgeGrasp(gripperAt({0.048, 0, kTip}), bottle(), {}, 0.0).success);
  const GraspJudgement along = judgeGrasp(gripperAt({0.052, 0, kTip}), bottle(), {}, 0.0);
  EXPECT_EQ(along.reason, "off_grasp_extent");
  EXPECT_NEAR(along.axial_m, 0.052, 1e-12);
  // Across it: a 35 mm radius plus the offset must fit within half the 85 mm stroke.
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0.007, kTip}), bottle(), {}, 0.0).success);
  const GraspJudgement across = judgeGrasp(gripperAt({0, 0.008, kTip}), bottle(), {}, 0.0);
  EXPECT_EQ(across.reason, "jaw_on_object");
  EXPECT_NEAR(across.lateral_m, 0.008, 1e-12);
}

TEST(GraspGeometry, RotatedBeyondToleranceFails) {
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0, kTip}, 19 * M_PI / 180), bottle(), {}, 0.0).success);
  const GraspJudgement j = judgeGrasp(gripperAt({0, 0, kTip}, 21 * M_PI / 180), bottle(), {}, 0.0);
  EXPECT_EQ(j.reason, "yaw");
  EXPECT_NEAR(j.yaw_error_deg, 21, 1e-6);
}

TEST(GraspGeometry, TooHighAndThroughTheTableFail) {
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, 0.036}), bottle(), {}, 0.0).reason, "too_high");  // above the waist
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, -0.001}), bottle(), {}, 0.0).reason, "table_collision");
  // Tilted 30 degrees about the bottle's axis, the lower finger's outer edge goes below the table.
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, kTip}, 0, 30 * M_PI / 180), bottle(), {}, 0.0).reason, "table_collision");
  // The table height is the table's: the same grasp over a table at z = 0.1 with the bottle on it.
  GraspObject raised = bottle();
  raised.wMo.translation().z() = 0.1;
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0, 0.1 + kTip}), raised, {}, 0.1).success);
}

TEST(GraspGeometry, AFingerInsideAnotherObjectIsACollision) {
  // A second bottle lying parallel 60 mm away: the open finger (42.5-52.5 mm off centre) lands on it.
  const GraspJudgement j = judgeGrasp(gripperAt({0, 0, kTip}), bottle(), {bottle(0.3, 0.3), bottle(0, 0.06)}, 0.0);
  EXPECT_EQ(j.reason, "collision");
  EXPECT_EQ(j.collided_with, 1);
  // 120 mm away it is clear; so is a box standing beyond the finger's reach.
  GraspObject box;
  box.shape = GraspObject::Shape::Box;
  box.size = {0.1, 0.1, 0.1};
  box.wMo.translation() = Eigen::Vector3d(0, -0.12, 0);
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0, kTip}), bottle(), {bottle(0, 0.12), box}, 0.0).success);
  box.wMo.translation() = Eigen::Vector3d(0, -0.09, 0);  // its face at y = -40 mm: under the -y finger
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, kTip}), bottle(), {box}, 0.0).reason, "collision");
}

TEST(GraspGeometry, BoxesAreGraspedAcrossTheirWidth) {
  GraspObject box;
  box.shape = GraspObject::Shape::Box;
  box.size = {0.20, 0.06, 0.05};
  box.grasp_min = -0.08;
  box.grasp_max = 0.08;
  EXPECT_TRUE(judgeGrasp(gripperAt({0, 0, 0.02}), box, {}, 0.0).success);
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, 0.03}), box, {}, 0.0).reason, "too_high");  // above half its height
  box.size.y() = 0.09;                                                              // wider than the stroke
  EXPECT_EQ(judgeGrasp(gripperAt({0, 0, 0.02}), box, {}, 0.0).reason, "jaw_on_object");
}

TEST(GraspGeometry, ContainsFollowsThePrimitives) {
  const GraspObject b = bottle(1, 2, M_PI / 2);  // axis along world y now
  EXPECT_TRUE(b.contains({1, 2.1, 0.035}));
  EXPECT_FALSE(b.contains({1, 2.12, 0.035}));  // past its 110 mm half-length
  EXPECT_FALSE(b.contains({1.04, 2, 0.035}));  // past its radius
  EXPECT_FALSE(b.contains({1, 2, 0.071}));
}
