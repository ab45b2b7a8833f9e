#include "ros_harness.h"

#include <stdexcept>

namespace artvs::testing {

RosMaster::RosMaster(const std::string& work_dir) {
  const int port = freeLoopbackPort();
  uri_ = "http://127.0.0.1:" + std::to_string(port);
  setenv("ROS_MASTER_URI", uri_.c_str(), 1);
  setenv("ROS_HOSTNAME", "127.0.0.1", 1);
  setenv("ROS_HOME", work_dir.c_str(), 1);
  setenv("ROS_LOG_DIR", (work_dir + "/log").c_str(), 1);
  process_ = std::make_unique<ChildProcess>(
      std::vector<std::string>{"/usr/bin/rosmaster", "--core", "-p", std::to_string(port), "-w", "1"},
      work_dir + "/rosmaster.log");
}

RosMaster::~RosMaster() { process_->stop(); }

RosWorld::RosWorld(const std::string& name) {
  // roscpp reads the master's address once per process: one world per process (ctest runs each test alone).
  if (ros::isInitialized()) throw std::runtime_error("one RosWorld per process: run a single test per process");
  dir_ = std::filesystem::temp_directory_path() / ("artvs_ros_" + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
  master_ = std::make_unique<RosMaster>(dir_);
  int argc = 1;
  char arg0[] = "artvs_test";
  char* argv[] = {arg0, nullptr};
  ros::init(argc, argv, "artvs_test_" + name, ros::init_options::NoSigintHandler);
  if (!waitFor(20, [] { return ros::master::check(); })) throw std::runtime_error("rosmaster did not come up");
  nh_ = std::make_unique<ros::NodeHandle>();
  spinner_ = std::make_unique<ros::AsyncSpinner>(2);
  spinner_->start();
}

RosWorld::~RosWorld() {
  for (auto& c : children_) c->stop();
  children_.clear();
  spinner_->stop();
  nh_.reset();
  ros::shutdown();
  ros::waitForShutdown();
  master_.reset();
}

ChildProcess& RosWorld::start(const std::string& program, const std::vector<std::string>& args) {
  std::vector<std::string> argv{program[0] == '/' ? program : std::string(ARTVS_BINARY_DIR) + "/bin/" + program};
  argv.insert(argv.end(), args.begin(), args.end());
  const std::string log = dir_ + "/" + std::filesystem::path(program).filename().string() + ".log";
  children_.push_back(std::make_unique<ChildProcess>(argv, log));
  return *children_.back();
}

}  // namespace artvs::testing
