#pragma once
// The grasp after a converged servo run on a tabletop scene (issue 42; the paper's grasping procedure): descend
// along the camera's optical axis by the target's median depth less an offset, close the parallel-jaw gripper,
// lift; judged by geometry (grasp_geometry.h) on the scene the run saw.
//
// The gripper's fingertips are `reach` beyond the camera along its optical axis, its closing axis the camera's x
// (the desired view puts that across the target's grasp axis). The offset is reach - depth_below_surface, so that
// the tips stop that far below the median of the target's visible surface: about its waist for a lying bottle.
#include <opencv2/core.hpp>

#include "artvs/simulation/grasp_geometry.h"
#include "artvs/simulation/tabletop_scene.h"

namespace artvs {

struct GraspTrialParams {
  double reach = 0.20;                // m: a 2F-85 on a UR5 flange, its tips ahead of a wrist D435
  double depth_below_surface = 0.03;  // m below the target's median visible depth
  // The test object in the run: the reference's place moved by up to this (m) and turned by up to this (degrees).
  double target_shift = 0.05, target_yaw_deg = 30;
  ParallelGripper gripper;
};

struct GraspOutcome {
  GraspJudgement judgement;    // reason no_depth when the box holds no valid depth
  double median_depth_m = -1;  // of the target box in the final frame
  double descent_m = 0;
  Pose wMtool = Pose::Identity();  // the gripper frame at the end of the descent
};

// The descent from camera pose wMc whose frame has `depth` (metres, NaN where invalid), the target's median depth
// taken inside `box`, judged against the scene's target and other objects.
GraspOutcome graspFrom(const Pose& wMc, const cv::Mat& depth, const cv::Rect& box, const TabletopScene& scene,
                       const GraspTrialParams& params = {});

// The camera pose of the desired view for grasping object `o` of a scene: `height` above the table, looking
// straight down at the middle of its graspable extent, image x across its grasp axis.
Pose graspViewPose(const TabletopObject& o, double table_z, double height);

}  // namespace artvs
