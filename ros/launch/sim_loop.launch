<!-- The simulated loop: the benchmark scene as a ROS camera on a twist-driven robot, and the servo node.
     ROS_PACKAGE_PATH=$PWD/build/ros roslaunch artvs sim_loop.launch method:=orb index:=5
     mode:=lockstep (deterministic, ends like artvs sim with the same pose and method) or free (frames at `rate` on the
     wall clock, the robot's limits and ramp-in). -->
<launch>
  <arg name="method" default="artvs"/>          <!-- artvs | vitvs | orb | sift | akaze -->
  <arg name="backbone" default="builtin"/>      <!-- ViT methods: builtin or a checkpoint folder -->
  <arg name="preset" default=""/>               <!-- a configs/*.yaml file; its keys, then the args here -->
  <arg name="index" default="0"/>               <!-- benchmark pose index of the 500 -->
  <arg name="perturb" default="false"/>
  <arg name="mode" default="lockstep"/>
  <arg name="rate" default="15"/>
  <arg name="scale" default="1.0"/>             <!-- image size relative to 1440 x 1080 -->
  <arg name="result" default=""/>               <!-- JSON file for the trial's record -->
  <arg name="grasp" default="false"/>

  <node pkg="artvs" type="artvs_sim_camera_node" name="artvs_sim_camera_node" output="screen" required="true">
    <param name="index" value="$(arg index)"/>
    <param name="perturb" value="$(arg perturb)"/>
    <param name="mode" value="$(arg mode)"/>
    <param name="rate" value="$(arg rate)"/>
    <param name="scale" value="$(arg scale)"/>
    <param name="result" value="$(arg result)"/>
    <!-- lock-step applies the alignment roll instantly, as artvs sim does; free-running lets the servo roll -->
    <param name="instant_alignment" value="$(eval mode == 'lockstep')"/>
    <remap from="cmd_vel" to="artvs_servo_node/cmd_vel"/>
    <remap from="alignment_roll" to="artvs_servo_node/alignment_roll"/>
    <remap from="servo_state" to="artvs_servo_node/state"/>
  </node>

  <node pkg="artvs" type="artvs_servo_node" name="artvs_servo_node" output="screen">
    <param name="preset" value="$(arg preset)"/>
    <param name="method" value="$(arg method)"/>
    <param name="backbone" value="$(arg backbone)" if="$(eval method in ['artvs', 'vitvs'])"/>
    <param name="index" value="$(arg index)"/>    <!-- the trial's sampling seed, as artvs sim -->
    <param name="autostart" value="true"/>
    <param name="external_alignment" value="$(eval mode == 'lockstep')"/>
    <!-- lock-step is artvs sim over ROS: no ramp-in, and the simulator's per-component clip (1 m/s, 1 rad/s) as the
         only limit; free-running keeps the robot's defaults (0.1 m/s, 0.5 rad/s, 1 s ramp-in) -->
    <param name="limits/ramp_in_s" value="0.0" if="$(eval mode == 'lockstep')"/>
    <param name="limits/max_linear" value="1.0" if="$(eval mode == 'lockstep')"/>
    <param name="limits/max_angular" value="1.0" if="$(eval mode == 'lockstep')"/>
    <param name="grasp/enabled" value="$(arg grasp)"/>
  </node>
</launch>
