#pragma once
// Judging a simulated grasp by geometry (issue 42): where the parallel-jaw gripper's open fingers are at the end of
// the descent, against the target's shape and the other objects'. A grasp succeeds when the closing jaws would
// take the object across its grasp axis (so the lift holds it), and the open fingers touch nothing on the way.
//
// Gripper frame (the tool at the end of the descent): origin midway between the fingertips, z the approach
// direction (towards the table), x the closing axis. The open fingers are boxes outside x = +-stroke / 2, reaching
// back from the tips (z in [-finger_length, 0]).
//
// Objects are judged on a primitive that bounds their mesh: a cylinder (bottles lying on the table, the neck
// included in the cylinder of the body's radius, which can only make a collision more likely) or a box. Their
// frame: x along the long axis (the grasp axis is across it), z up, origin at the centre of the object's footprint
// on the table.
#include <string>
#include <vector>

#include "artvs/core/types.h"

namespace artvs {

struct GraspObject {
  enum class Shape { Cylinder, Box };
  Shape shape = Shape::Cylinder;
  Pose wMo = Pose::Identity();
  // Cylinder: axis along x at height radius, length along x; box: size (x, y, z), its bottom face on z = 0.
  double radius = 0.035, length = 0.22;
  Eigen::Vector3d size{0.2, 0.08, 0.06};
  // The part that may be grasped, along x in the object frame (a bottle's body, not its neck or its base rim).
  double grasp_min = -0.06, grasp_max = 0.06;
  // Half the object's extent across its grasp axis and the height of its widest part.
  double halfWidth() const { return shape == Shape::Cylinder ? radius : size.y() / 2; }
  double waistHeight() const { return shape == Shape::Cylinder ? radius : size.z() / 2; }
  // Whether world point p lies inside the primitive.
  bool contains(const Eigen::Vector3d& p) const;
};

// A Robotiq 2F-85 as the paper's robot carries it.
struct ParallelGripper {
  double stroke = 0.085;  // m between the open fingers' inner faces
  double finger_width = 0.022, finger_thickness = 0.010, finger_length = 0.040;
  // Yaw of the closing axis off the grasp axis, beyond which the grasp is judged failed: within 20 degrees the chord
  // across a cylinder along the closing axis is within 6.4 % of its diameter and the pads' friction squares it up;
  // further off, contacts sit on the curved flank and slide.
  double yaw_tolerance_deg = 20;
  // The fingertips must reach at least this far below the object's widest part (its waist), or the closing jaws
  // squeeze it upwards out of the grasp; 0: level with the waist.
  double min_depth_below_waist = 0.0;
};

struct GraspJudgement {
  bool success = false;
  // ok | yaw | off_grasp_extent | jaw_on_object | too_high | table_collision | collision
  std::string reason;
  double yaw_error_deg = 0;  // closing axis against the grasp axis, in the table plane
  double axial_m = 0;        // the gripper centre along the object's long axis (object frame x)
  double lateral_m = 0;      // the gripper centre off the object's axis, along the closing axis
  double tip_height_m = 0;   // the fingertips above the table
  int collided_with = -1;    // index into `others` for reason collision
};

// Judges the grasp of `target` by a gripper at wMg (frame above) over a table at height table_z. `others` are every
// other object on the table. Checks, in this order: yaw, the extent, the open jaws clearing the object, the depth,
// the table, then every finger against the other objects (sampled at 2 mm).
GraspJudgement judgeGrasp(const Pose& wMg, const GraspObject& target, const std::vector<GraspObject>& others,
                          double table_z, const ParallelGripper& gripper = {});

}  // namespace artvs
