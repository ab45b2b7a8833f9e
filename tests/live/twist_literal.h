#pragma once
// A twist written out component by component, for the live tests' expected values.
#include "artvs/core/types.h"

namespace artvs::testing {

inline Twist twist(double vx, double vy, double vz, double wx, double wy, double wz) {
  Twist v;
  v << vx, vy, vz, wx, wy, wz;
  return v;
}

}  // namespace artvs::testing
