#pragma once
// What the ROS tests and the ROS benchmark share: a private rosmaster on a free loopback port, started per test and
// stopped by PID, the nodes as child processes (stopped by PID too, never by name), and this process as a ROS node.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>

extern char** environ;

namespace artvs::testing {

// A port the kernel just handed out on 127.0.0.1 (bound, then released).
int freeLoopbackPort();

class ChildProcess {
 public:
  // argv[0] is the program path; output goes to log_path (appended).
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path);
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  pid_t pid() const { return pid_; }
  bool running();
  // Waits for the exit; its status, or -1 when still running after timeout_s.
  int wait(double timeout_s);
  // SIGINT, then SIGKILL after timeout_s; the exit status (-1 if it had to be killed).
  int stop(double timeout_s = 5);

 private:
  pid_t pid_ = -1;
  int status_ = -1;
};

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

// Polls `done` every 10 ms for up to timeout_s; true once it holds.
template <class F>
bool waitFor(double timeout_s, F done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace artvs::testing
