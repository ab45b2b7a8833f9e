#pragma once
// The benchmark's initial camera poses, bit-exact with the reference generator (NumPy RandomState(41)),
// SIMULATION.md "Initial poses".
#include <vector>

#include "artvs/core/types.h"

namespace artvs {

struct PoseSamplerParams {
  int count = 500;  // N, divisible by 4; the set depends on N
  unsigned seed = 41;
  Eigen::Vector3d centre{0.0, 0.0, 0.61};  // d
  Eigen::Vector3d box{1.2, 1.2, 0.3};      // sampling box side lengths
  double circle_step = 0.08;               // look-at circles of radius step * (c + 1), c = 0..3
  double max_roll_deg = 120.0;             // roll linspace(-max, +max, N / 4)
};

struct InitialPose {
  Pose wMc;                 // world from OPTICAL camera frame
  Eigen::Vector3d look_at;  // the focus point it looks at
};

// N initial poses; an Error if N is not a positive multiple of 4.
std::vector<InitialPose> sampleInitialPoses(const PoseSamplerParams& params = {});

// The reference "link" frame rotation (x forward) of a pose's optical rotation, and back.
Eigen::Matrix3d linkFromOptical(const Eigen::Matrix3d& wRoptical);
Eigen::Matrix3d opticalFromLink(const Eigen::Matrix3d& wRlink);

}  // namespace artvs
