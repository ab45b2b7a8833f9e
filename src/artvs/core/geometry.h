#pragma once
// SE(3) helpers on Eigen types: the exact exponential map, the body-frame pose update and the pose errors of the
// benchmark (SIMULATION.md "Ending a trial and judging it").
#include "artvs/core/types.h"

namespace artvs {

// Skew-symmetric matrix [w]x with [w]x v = w x v.
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

// exp of the twist (v, w) in se(3): the exact closed form (Rodrigues plus the left Jacobian for translation).
Pose expSE3(const Twist& twist);

// log map, inverse of expSE3 for rotations below pi.
Twist logSE3(const Pose& pose);

// Body-frame update of a camera pose under a constant twist for dt seconds: wMc <- wMc exp(v dt).
Pose integrateBodyTwist(const Pose& wMc, const Twist& v, double dt);

// Distance between the two camera centres, in centimetres.
double translationErrorCm(const Pose& a, const Pose& b);

// Geodesic angle of Ra^T Rb, in degrees (0 .. 180).
double rotationErrorDeg(const Pose& a, const Pose& b);

// Rotation about the camera's optical (z) axis by angle rad, applied in the camera frame: wMc <- wMc Rz(angle).
Pose rollAboutOpticalAxis(const Pose& wMc, double angle_rad);

}  // namespace artvs
