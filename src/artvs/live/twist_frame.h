#pragma once
// Expressing a rigid body's twist in another frame (LIVE.md "Changing a twist's frame"): what a robot driver that
// takes base-frame velocities needs from a camera-frame command.
#include "artvs/core/types.h"

namespace artvs {

// The twist (v_c, w_c) of a body, given at the origin of frame c in c's axes, re-expressed as the twist at the
// origin of frame b in b's axes, where bMc is the pose of c in b (x_b = R x_c + p): w_b = R w_c and
// v_b = R v_c - w_b x p (the velocity of the body point that currently sits at b's origin).
Twist twistInFrame(const Twist& twist_c, const Pose& bMc);

// The same twist, but as the velocity of the body point at `point_b` (in b): v = R v_c + w_b x (point_b - p).
// With point_b at the tool centre this is what a tool-point velocity controller (UR twist_controller) expects.
Twist twistAtPoint(const Twist& twist_c, const Pose& bMc, const Eigen::Vector3d& point_b);

}  // namespace artvs
