// The grasp after convergence on rendered tabletop scenes: from the desired grasp view the descent by the median
// depth lands the jaws around the target; a camera off across the grasp axis, or turned, fails as the geometry says.
#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "artvs/simulation/grasp_trial.h"
#include "artvs/simulation/mesh_renderer.h"
#include "artvs/simulation/scene.h"

using namespace artvs;

namespace {

struct View {
  RenderedFrame frame;
  cv::Rect box;  // the target's, in this view
};

View render(const TabletopScene& s, const Pose& wMc) {
  const MeshRenderer renderer(sceneMeshes(s), simulationCamera(), {128, 128, 128}, s.lighting);
  View v;
  renderer.render(wMc, v.frame);
  v.box = cv::boundingRect(v.frame.mask == s.objects[static_cast<size_t>(s.target)].mesh.object_id);
  return v;
}

Pose moved(const Pose& wMc, const Eigen::Vector3d& in_camera, double roll = 0) {
  Pose d = Pose::Identity();
  d.translation() = in_camera;
  d.linear() = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return wMc * d;
}

}  // namespace

TEST(GraspTrial, FromTheGraspViewTheDescentTakesTheTarget) {
  for (const ObjectCategory category : {ObjectCategory::Bottle, ObjectCategory::Box}) {
    TabletopParams params;
    params.category = category;
    const TabletopScene s = makeTabletopScene(7, params);
    const Pose view = graspViewPose(s.objects[0], s.table_z, 0.61);
    const View v = render(s, view);
    ASSERT_GT(v.box.area(), 1000);
    const GraspOutcome g = graspFrom(view, v.frame.depth, v.box, s);
    EXPECT_TRUE(g.judgement.success) << categoryName(category) << ": " << g.judgement.reason;
    // The tips stop depth_below_surface under the median visible depth, below the object's waist.
    EXPECT_NEAR(0.61 - g.median_depth_m - 0.03, g.judgement.tip_height_m, 1e-6);
    EXPECT_LT(g.judgement.tip_height_m, s.objects[0].grasp.waistHeight());
    EXPECT_GT(g.judgement.tip_height_m, 0.0);
    EXPECT_NEAR(g.judgement.yaw_error_deg, 0.0, 1e-6);
    EXPECT_NEAR(g.descent_m, g.median_depth_m - 0.17, 1e-9);
  }
}

TEST(GraspTrial, ACameraOffAcrossTheAxisOrTurnedFails) {
  const TabletopScene s = makeTabletopScene(7);
  const Pose view = graspViewPose(s.objects[0], s.table_z, 0.61);
  const View ref = render(s, view);
  // The target's box of the goal view, as the trial takes it; the camera 3 cm off along its x (the closing axis).
  const Pose off = moved(view, {0.03, 0, 0});
  const GraspOutcome across = graspFrom(off, render(s, off).frame.depth, ref.box, s);
  EXPECT_EQ(across.judgement.reason, "jaw_on_object");
  const Pose turned = moved(view, {0, 0, 0}, 35 * M_PI / 180);
  EXPECT_EQ(graspFrom(turned, render(s, turned).frame.depth, ref.box, s).judgement.reason, "yaw");
  // No valid depth in the box: no grasp.
  const cv::Mat nan_depth(ref.frame.depth.size(), CV_32F, cv::Scalar(NAN));
  EXPECT_EQ(graspFrom(view, nan_depth, ref.box, s).judgement.reason, "no_depth");
  EXPECT_EQ(graspFrom(view, ref.frame.depth, cv::Rect(-50, -50, 10, 10), s).judgement.reason, "no_depth");
}
