#!/usr/bin/python3
"""A servo loop on simulated frames: ART-VS (built-in backbone) drives the camera from benchmark pose INDEX back to
the goal view. Usage: PYTHONPATH=build/python python/examples/servo_loop.py [INDEX [ITERATIONS]]"""
import sys

import numpy as np

import artvs

index = int(sys.argv[1]) if len(sys.argv) > 1 else 105
iterations = int(sys.argv[2]) if len(sys.argv) > 2 else 400
renderer = artvs.Renderer()  # the default poster seen by the 1440 x 1080 simulation camera
goal = artvs.desired_pose()  # 4 x 4 wMc
desired_image, desired_depth = renderer.render(goal)
method = artvs.make_method({"method": "artvs", "backbone": "builtin"})
method.set_desired(desired_image, desired_depth, seed=1)
control = artvs.IbvsController(renderer.camera, gain=0.2)

pose = artvs.initial_poses()[index]
angle = method.align_rotation(renderer.render(pose)[0])  # rotate the image by a = roll the camera by -a
pose = artvs.roll_about_optical_axis(pose, -np.radians(angle))
settled = 0  # iterations in a row with the mean feature error at most 0.5 px: the image-space goal
for it in range(iterations):
    image, depth = renderer.render(pose)
    step = method.match(image, depth)
    out = control.update(step.matches, depth)
    pose = artvs.integrate_body_twist(pose, out.command, 1 / 15)  # the fixed clock: 15 frames per second
    et, er = artvs.translation_error_cm(pose, goal), artvs.rotation_error_deg(pose, goal)
    print(f"{it:4d} {step.phase:6s} {len(step.matches):2d} matches  e {step.matches.mean_pixel_error():7.2f} px  "
          f"et {et:6.2f} cm  er {er:6.2f} deg")
    settled = settled + 1 if len(step.matches) and step.matches.mean_pixel_error() <= 0.5 else 0
    if settled == 10:
        print(f"settled after {it + 1} iterations, {et:.2f} cm and {er:.2f} deg from the goal")
        break
