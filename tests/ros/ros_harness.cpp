#include "ros_harness.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <stdexcept>

namespace artvs::testing {

int freeLoopbackPort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof(addr);
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    close(fd);
    throw std::runtime_error("cannot bind a loopback port");
  }
  const int port = ntohs(addr.sin_port);
  close(fd);
  return port;
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_path) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int rc = posix_spawn(&pid_, argv[0].c_str(), &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
}

bool ChildProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    status_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    pid_ = -1;
    return false;
  }
  return true;
}

int ChildProcess::wait(double timeout_s) {
  if (!waitFor(timeout_s, [&] { return !running(); })) return -1;
  return status_;
}

int ChildProcess::stop(double timeout_s) {
  if (!running()) return status_;
  kill(pid_, SIGINT);
  if (wait(timeout_s) != -1 || !running()) return status_;
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
  return -1;
}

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
