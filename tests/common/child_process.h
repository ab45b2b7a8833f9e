#pragma once
// Test services as child processes: started with posix_spawn, output to a log, stopped by PID (SIGINT, then
// SIGKILL), never by name; and a free loopback port for a service to listen on.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace artvs::testing {

// A port the kernel just handed out on 127.0.0.1 (bound, then released).
int freeLoopbackPort();

class ChildProcess {
 public:
  // argv[0] is the program path; output goes to log_path (appended), standard output to stdout_path instead
  // where one is given (a program whose output is data, as chromium --dump-dom).
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_path, const std::string& stdout_path = "");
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
