<?xml version="1.0"?>
<!-- Lets roslaunch find the nodes by package name (<node pkg="artvs" .../>) without a catkin workspace: the build
     makes build/ros/artvs/ (this file, links to the node programs and to launch/); put build/ros on
     ROS_PACKAGE_PATH. -->
<package format="2">
  <name>artvs</name>
  <version>0.1.0</version>
  <description>ART-VS visual servoing: servo node, simulated camera node, UR twist adapter</description>
  <maintainer email="artvs@example.org">ART-VS developers</maintainer>
  <license>Unspecified</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>std_srvs</depend>
  <depend>tf2_ros</depend>
  <depend>cv_bridge</depend>
</package>
