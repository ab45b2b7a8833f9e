#pragma once
// What the ROS tests and the ROS benchmark share: a private rosmaster on a free loopback port, started per test and
// stopped by PID, the nodes as child processes (child_process.h: stopped by PID too, never by name), and this process
// as a ROS node.
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

#include "child_process.h"

namespace artvs::testing {

// A rosmaster on a free loopback port, with ROS_MASTER_URI, ROS_HOSTNAME and ROS_HOME (a fresh folder) set in this
// process's environment so that this process and its children use it.
class RosMaster {
 public:
  explicit RosMaster(const std::string& work_dir);
  ~RosMaster();
  const std::string& uri() const { return uri_; }

 private:
  std::string uri_;
  std::unique_ptr<ChildProcess> process_;
};

// A test's ROS world: master, this process as a node with a spinner, and the node processes it starts.
class RosWorld {
 public:
  explicit RosWorld(const std::string& name);
  ~RosWorld();
  // Starts a node program from the build's bin folder (or an absolute path) with `_param:=value` arguments and
  // remappings; stopped by PID when the world ends.
  ChildProcess& start(const std::string& program, const std::vector<std::string>& args);
  const std::string& dir() const { return dir_; }
  ros::NodeHandle& nh() { return *nh_; }

 private:
  std::string dir_;
  std::unique_ptr<RosMaster> master_;
  std::unique_ptr<ros::NodeHandle> nh_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
};

}  // namespace artvs::testing
