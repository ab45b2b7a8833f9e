#pragma once
// A simulated camera node's trial record (src/artvs/node/sim_camera.cpp) against `artvs sim`'s trial on the same
// pose and clock: what README promises for lock-step runs over ROS 1 and ROS 2 (iterations within 3, final errors
// within 10 %, the same alignment angle).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "artvs/simulation/trial.h"

namespace artvs::testing {

inline void expectEndsLike(const nlohmann::json& got, const TrialResult& expected) {
  EXPECT_EQ(got["converged"].get<bool>(), expected.converged);
  EXPECT_NEAR(got["iterations"].get<int>(), expected.iterations, 3);
  EXPECT_NEAR(got["et_cm"].get<double>(), expected.et_cm, 0.1 * expected.et_cm + 1e-6);
  EXPECT_NEAR(got["er_deg"].get<double>(), expected.er_deg, 0.1 * expected.er_deg + 1e-6);
  if (expected.ideal_rotation_deg >= 0) {
    EXPECT_NEAR(got["rotation_deg"].get<double>(), expected.rotation_deg, 1e-6);
  }
}

}  // namespace artvs::testing
