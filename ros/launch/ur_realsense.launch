<!-- A real robot: a RealSense D435 (realsense2_camera, aligned depth) on the wrist of a UR arm driven by
     ur_robot_driver's twist_controller. Start the drivers first (docs/ros.md), e.g.
       roslaunch realsense2_camera rs_camera.launch align_depth:=true color_width:=1280 color_height:=720
       roslaunch ur_robot_driver ur5e_bringup.launch robot_ip:=... controllers:="twist_controller ..."
     then: ROS_PACKAGE_PATH=$PWD/build/ros:$ROS_PACKAGE_PATH roslaunch artvs ur_realsense.launch desired:=goal.png
     The servo waits for ~start (rosservice call /artvs_servo_node/start); ~stop halts it at any time. -->
<launch>
  <arg name="desired" default=""/>               <!-- goal image file; or call ~capture_desired at the goal -->
  <arg name="method" default="artvs"/>
  <arg name="backbone" default="builtin"/>       <!-- a DINOv3/DINOv2/C-RADIOv3 checkpoint folder for the paper -->
  <arg name="preset" default=""/>
  <arg name="camera" default="camera"/>          <!-- realsense2_camera namespace -->
  <arg name="base_frame" default="base"/>
  <arg name="tool_frame" default="tool0"/>
  <arg name="grasp" default="false"/>

  <node pkg="artvs" type="artvs_servo_node" name="artvs_servo_node" output="screen">
    <remap from="color/image_raw" to="$(arg camera)/color/image_raw"/>
    <remap from="color/camera_info" to="$(arg camera)/color/camera_info"/>
    <remap from="depth/image_raw" to="$(arg camera)/aligned_depth_to_color/image_raw"/>
    <param name="preset" value="$(arg preset)"/>
    <param name="method" value="$(arg method)"/>
    <param name="backbone" value="$(arg backbone)" if="$(eval method in ['artvs', 'vitvs'])"/>
    <param name="desired_image" value="$(arg desired)"/>
    <!-- the reference's real-robot gains (LIVE.md): lambda 2.0, EMA 0.4, 500 iterations -->
    <param name="gain" value="2.0"/>
    <param name="ema_alpha" value="0.4"/>
    <param name="max_iterations" value="500"/>
    <param name="timeout" value="0.5"/>
    <param name="max_stamp_age" value="0.3"/>   <!-- camera stamps are wall-clock: older frames are stale -->
    <param name="limits/max_linear" value="0.05"/>
    <param name="limits/max_angular" value="0.3"/>
    <param name="limits/ramp_in_s" value="1.0"/>
    <param name="grasp/enabled" value="$(arg grasp)"/>
    <param name="gripper/topic" value="gripper/command"/>
  </node>

  <node pkg="artvs" type="artvs_ur_twist_adapter" name="artvs_ur_twist_adapter" output="screen">
    <remap from="cmd_vel" to="artvs_servo_node/cmd_vel"/>
    <param name="base_frame" value="$(arg base_frame)"/>
    <param name="tool_frame" value="$(arg tool_frame)"/>
    <param name="output_topic" value="/twist_controller/command"/>
  </node>
</launch>
