# The reference robot over ROS 2 (docs/ros2.md): a UR arm under MoveIt Servo, a wrist RealSense with aligned depth.
# One file for both programs, a section per node name, as ROS 2 parameters files are:
#   build/bin/artvs_ros2_servo_node --ros-args --params-file configs/ros2/ur_realsense.yaml \
#     -r color/image_raw:=/camera/camera/color/image_raw \
#     -r depth/image_raw:=/camera/camera/aligned_depth_to_color/image_raw \
#     -r color/camera_info:=/camera/camera/color/camera_info
#   build/bin/artvs_ros2_moveit_servo_output --ros-args --params-file configs/ros2/ur_realsense.yaml \
#     -r cmd_vel:=/artvs_servo_node/cmd_vel
artvs_servo_node:
  ros__parameters:
    method: artvs
    backbone: builtin          # a DINOv3 / DINOv2 / C-RADIOv3 checkpoint folder for the paper's backbones
    desired_image: ""          # a goal image file; or call ~/capture_desired at the goal (keeps its depth)
    # the reference's real-robot gains (LIVE.md): lambda 2.0, EMA 0.4, 500 iterations
    gain: 2.0
    ema_alpha: 0.4
    max_iterations: 500
    timeout: 0.5
    max_stamp_age: 0.3         # camera stamps are wall-clock: older frames are stale
    limits:
      max_linear: 0.05
      max_angular: 0.3
      ramp_in_s: 1.0
    grasp:
      enabled: false
artvs_moveit_servo_output:
  ros__parameters:
    tool_frame: tool0          # the camera -> tool0 chain comes from /tf_static (robot description, realsense)
    output_topic: /servo_node/delta_twist_cmds
    rate: 100.0
    timeout: 0.5
    max_linear: 0.05
    max_angular: 0.3
