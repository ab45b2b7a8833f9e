#include "artvs/simulation/grasp_trial.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace artvs {

GraspOutcome graspFrom(const Pose& wMc, const cv::Mat& depth, const cv::Rect& box, const TabletopScene& scene,
                       const GraspTrialParams& params) {
  GraspOutcome out;
  std::vector<float> values;
  const cv::Rect inside = box & cv::Rect(0, 0, depth.cols, depth.rows);
  for (int r = inside.y; r < inside.y + inside.height; ++r)
    for (int c = inside.x; c < inside.x + inside.width; ++c) {
      const float z = depth.at<float>(r, c);
      if (std::isfinite(z) && z > 0) values.push_back(z);
    }
  if (values.empty()) {
    out.judgement.reason = "no_depth";
    return out;
  }
  std::nth_element(values.begin(), values.begin() + static_cast<long>(values.size() / 2), values.end());
  out.median_depth_m = values[values.size() / 2];
  out.descent_m = std::max(0.0, out.median_depth_m - (params.reach - params.depth_below_surface));
  Pose down = Pose::Identity();
  down.translation() = Eigen::Vector3d(0, 0, out.descent_m + params.reach);
  out.wMtool = wMc * down;
  std::vector<GraspObject> others;
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (static_cast<int>(i) != scene.target) others.push_back(scene.objects[i].grasp);
  out.judgement = judgeGrasp(out.wMtool, scene.objects[static_cast<size_t>(scene.target)].grasp, others, scene.table_z,
                             params.gripper);
  return out;
}

Pose graspViewPose(const TabletopObject& o, double table_z, double height) {
  const Eigen::Vector3d centre = o.grasp.wMo * Eigen::Vector3d((o.grasp.grasp_min + o.grasp.grasp_max) / 2, 0, 0);
  Pose wMc = Pose::Identity();
  const Eigen::Vector3d x = o.grasp.wMo.linear() * Eigen::Vector3d::UnitY(), z(0, 0, -1);
  wMc.linear().col(0) = x;
  wMc.linear().col(1) = z.cross(x);
  wMc.linear().col(2) = z;
  wMc.translation() = Eigen::Vector3d(centre.x(), centre.y(), table_z + height);
  return wMc;
}

}  // namespace artvs
