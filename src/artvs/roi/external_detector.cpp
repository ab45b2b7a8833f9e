#include "artvs/roi/external_detector.h"

#include <fcntl.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <wordexp.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <system_error>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/roi/roi_box.h"

namespace artvs {
namespace {

using nlohmann::json;

constexpr size_t kMaxLine = size_t{1} << 20;  // an answer longer than 1 MiB is no answer: a child spewing bytes
constexpr size_t kExcerptChars = 200;

std::string excerpt(const std::string& line) {
  if (line.size() <= kExcerptChars) return "'" + line + "'";
  return "'" + line.substr(0, kExcerptChars) + "...' (" + std::to_string(line.size()) + " bytes)";
}

std::string errnoText(int error) { return std::error_code(error, std::generic_category()).message(); }

std::string seconds(double s) {
  std::ostringstream out;
  out << s << " s";
  return out.str();
}

bool isRunnableFile(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

// The program's path: as given when it has a '/', else the first runnable match on PATH (looked up here, not by
// execvp in the child, so that a missing program is a clear Error and the child calls only async-signal-safe code).
std::string resolveProgram(const std::string& program) {
  if (program.empty()) throw Error("external detector: the program name is empty");
  if (program.find('/') != std::string::npos) {
    struct stat st {};
    if (stat(program.c_str(), &st) != 0) throw Error("external detector: program '" + program + "' does not exist");
    if (!isRunnableFile(program)) throw Error("external detector: program '" + program + "' is not an executable file");
    return program;
  }
  const char* path_env = std::getenv("PATH");
  const std::string path = path_env ? path_env : "/usr/local/bin:/usr/bin:/bin";
  for (size_t begin = 0; begin <= path.size();) {
    size_t end = path.find(':', begin);
    if (end == std::string::npos) end = path.size();
    const std::string dir = end > begin ? path.substr(begin, end - begin) : ".";
    if (isRunnableFile(dir + "/" + program)) return dir + "/" + program;
    begin = end + 1;
  }
  throw Error("external detector: program '" + program + "' not found on PATH");
}

// Moves a new descriptor above 2, so that the child's dup2 onto stdin/stdout/stderr never meets one of its sources
// (possible when this process runs with a standard stream closed).
int aboveStdio(int fd) {
  if (fd > 2) return fd;
  const int moved = fcntl(fd, F_DUPFD_CLOEXEC, 3);
  close(fd);
  return moved;
}

void setNonBlocking(int fd) { fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK); }

int remainingMs(const Stopwatch& clock, double timeout_s) {
  const double left = timeout_s - clock.seconds();
  return left <= 0 ? 0 : static_cast<int>(std::ceil(left * 1000));
}

// SIGPIPE blocked in this thread around writes to the child, so that a dead child is an EPIPE, not the end of this
// process; a SIGPIPE our write raised is consumed before the caller's mask returns.
class ScopedSigpipeBlock {
 public:
  ScopedSigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_, &old_);
    sigset_t pending;
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
  }
  ~ScopedSigpipeBlock() {
    sigset_t pending;
    sigpending(&pending);
    if (!was_pending_ && sigismember(&pending, SIGPIPE) == 1) {
      const timespec zero{0, 0};
      sigtimedwait(&pipe_, nullptr, &zero);
    }
    pthread_sigmask(SIG_SETMASK, &old_, nullptr);
  }
  ScopedSigpipeBlock(const ScopedSigpipeBlock&) = delete;
  ScopedSigpipeBlock& operator=(const ScopedSigpipeBlock&) = delete;

 private:
  sigset_t pipe_{}, old_{};
  bool was_pending_ = false;
};

}  // namespace

std::vector<std::string> splitCommand(const std::string& command) {
  wordexp_t words{};
  const int rc = wordexp(command.c_str(), &words, WRDE_NOCMD);
  if (rc != 0) {
    if (rc == WRDE_NOSPACE) wordfree(&words);
    const char* why = rc == WRDE_CMDSUB    ? "command substitution is not allowed"
                      : rc == WRDE_BADCHAR ? "an unquoted | & ; < > ( ) { } or newline"
                                           : "bad syntax (an unmatched quote?)";
    throw Error("detector command '" + command + "': " + why);
  }
  std::vector<std::string> argv(words.we_wordv, words.we_wordv + words.we_wordc);
  wordfree(&words);
  if (argv.empty()) throw Error("detector command is empty");
  return argv;
}

ExternalDetector::ExternalDetector(const ExternalDetectorParams& params) : params_(params) {
  if (params_.argv.empty()) throw Error("external detector: no program given (argv is empty)");
  if (!(params_.startup_timeout_s > 0) || !(params_.request_timeout_s > 0) || !(params_.stop_grace_s >= 0))
    throw Error("external detector: the startup and request timeouts must be positive, the stop grace not negative");
  if (params_.max_restarts < 0) throw Error("external detector: max_restarts must not be negative");
  program_ = resolveProgram(params_.argv[0]);
  name_ = std::filesystem::path(params_.argv[0]).filename().string();
  std::string dir = (std::filesystem::temp_directory_path() / "artvs-detector-XXXXXX").string();
  if (!mkdtemp(dir.data())) throw Error("external detector: cannot create a temporary folder: " + errnoText(errno));
  work_dir_ = dir;
  try {
    start();
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove_all(work_dir_, ignored);
    throw;
  }
}

ExternalDetector::~ExternalDetector() {
  // End of input first: a well-behaved child exits by itself within the grace; stopChild() signals the others.
  if (to_child_ >= 0) {
    close(to_child_);
    to_child_ = -1;
  }
  if (pid_ > 0 && !reaped_) waitExit(params_.stop_grace_s);
  stopChild();
  std::error_code ignored;
  std::filesystem::remove_all(work_dir_, ignored);
}

std::string ExternalDetector::name() const { return name_; }

void ExternalDetector::start() {
  int in[2], out[2], report[2];
  if (pipe2(in, O_CLOEXEC) != 0) throw Error("external detector: pipe() failed: " + errnoText(errno));
  if (pipe2(out, O_CLOEXEC) != 0) {
    close(in[0]);
    close(in[1]);
    throw Error("external detector: pipe() failed: " + errnoText(errno));
  }
  if (pipe2(report, O_CLOEXEC) != 0) {
    for (int fd : {in[0], in[1], out[0], out[1]}) close(fd);
    throw Error("external detector: pipe() failed: " + errnoText(errno));
  }
  for (int* fd : {&in[0], &in[1], &out[0], &out[1], &report[0], &report[1]}) *fd = aboveStdio(*fd);
  int log = -1;
  if (!params_.stderr_log.empty()) {
    log = open(params_.stderr_log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log < 0) {
      const int error = errno;
      for (int fd : {in[0], in[1], out[0], out[1], report[0], report[1]}) close(fd);
      throw Error("external detector: cannot open the stderr log '" + params_.stderr_log + "': " + errnoText(error));
    }
    log = aboveStdio(log);
  }
  // Everything the child needs is prepared here: between fork and exec it may only make async-signal-safe calls.
  std::vector<char*> args;
  for (const std::string& a : params_.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const long open_max = sysconf(_SC_OPEN_MAX);
  const int max_fd = open_max > 0 ? static_cast<int>(std::min(open_max, 65536L)) : 1024;
  const pid_t parent = getpid();
  const pid_t child = fork();
  if (child == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    // A blocked mask and an ignored SIGPIPE survive exec: give the program the defaults.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    struct sigaction default_action {};
    default_action.sa_handler = SIG_DFL;
    sigaction(SIGPIPE, &default_action, nullptr);
    if (dup2(in[0], STDIN_FILENO) < 0 || dup2(out[1], STDOUT_FILENO) < 0) _exit(127);
    if (log >= 0 && dup2(log, STDERR_FILENO) < 0) _exit(127);
    int report_fd = report[1];
    if (report_fd != 3) report_fd = dup3(report_fd, 3, O_CLOEXEC);
    if (report_fd != 3) _exit(127);
    if (close_range(4, ~0U, 0) != 0)
      for (int fd = 4; fd < max_fd; ++fd) close(fd);
    execv(program_.c_str(), args.data());
    const int error = errno;
    [[maybe_unused]] const ssize_t written = write(report_fd, &error, sizeof error);
    _exit(127);
  }
  const int fork_error = errno;
  for (int fd : {in[0], out[1], report[1], log})
    if (fd >= 0) close(fd);
  if (child < 0) {
    for (int fd : {in[1], out[0], report[0]}) close(fd);
    throw Error("external detector: cannot start '" + program_ + "': fork() failed: " + errnoText(fork_error));
  }
  // The report pipe closes on a successful exec; before that, the child writes exec's errno into it.
  int exec_error = 0;
  ssize_t got;
  do got = read(report[0], &exec_error, sizeof exec_error);
  while (got < 0 && errno == EINTR);
  close(report[0]);
  pid_ = child;
  reaped_ = false;
  status_known_ = false;
  to_child_ = in[1];
  from_child_ = out[0];
  buffer_.clear();
  if (got == static_cast<ssize_t>(sizeof exec_error)) {
    stopChild();
    throw Error("external detector: cannot start '" + program_ + "': " + errnoText(exec_error));
  }
  setNonBlocking(to_child_);
  setNonBlocking(from_child_);

  const std::string who = "external detector '" + program_ + "' (pid " + std::to_string(child) + ")";
  std::string line;
  switch (readLine(params_.startup_timeout_s, line)) {
    case Read::Line: break;
    case Read::Timeout:
      stopChild();
      throw Error(who + " printed no ready line within " + seconds(params_.startup_timeout_s) +
                  " (startup_timeout_s); stopped it");
    case Read::TooLong:
      stopChild();
      throw Error(who + " printed a first line longer than 1 MiB instead of its ready line: " + excerpt(line));
    case Read::Eof: {
      waitExit(params_.stop_grace_s);
      const std::string how = exitDescription();
      stopChild();
      throw Error(who + " " + how + " before its ready line");
    }
  }
  json ready;
  try {
    ready = json::parse(line);
  } catch (const json::exception&) {
  }
  const bool is_ready = ready.is_object() && ready.contains("ready") && ready["ready"] == true;
  if (!is_ready) {
    stopChild();
    throw Error(who + " printed " + excerpt(line) +
                " instead of its ready line {\"ready\": true, ...} (its stdout is for the protocol only: log to "
                "stderr)");
  }
  if (ready.contains("name") && ready["name"].is_string() && !ready["name"].get<std::string>().empty())
    name_ = ready["name"].get<std::string>();
}

ExternalDetector::Read ExternalDetector::readLine(double timeout_s, std::string& line) {
  const Stopwatch clock;
  for (;;) {
    const size_t newline = buffer_.find('\n');
    if (newline != std::string::npos) {
      line = buffer_.substr(0, newline);
      buffer_.erase(0, newline + 1);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;  // blank lines are no answers
      return Read::Line;
    }
    if (buffer_.size() > kMaxLine) {
      line = buffer_;
      return Read::TooLong;
    }
    pollfd readable{from_child_, POLLIN, 0};
    const int ready = poll(&readable, 1, remainingMs(clock, timeout_s));
    if (ready < 0 && errno == EINTR) continue;
    if (ready == 0) return Read::Timeout;
    char chunk[65536];
    const ssize_t n = ready < 0 ? -1 : read(from_child_, chunk, sizeof chunk);
    if (n > 0) {
      buffer_.append(chunk, static_cast<size_t>(n));
    } else if (n == 0 || (errno != EAGAIN && errno != EINTR)) {
      line = buffer_;  // an unterminated last line: the child ended mid-answer
      return Read::Eof;
    }
  }
}

bool ExternalDetector::writeAll(const std::string& data, double timeout_s, bool& timed_out) {
  const ScopedSigpipeBlock no_sigpipe;
  const Stopwatch clock;
  timed_out = false;
  for (size_t done = 0; done < data.size();) {
    const ssize_t n = write(to_child_, data.data() + done, data.size() - done);
    if (n > 0) {
      done += static_cast<size_t>(n);
    } else if (n < 0 && errno == EAGAIN) {
      // The pipe is full: the child does not read its stdin.
      pollfd writable{to_child_, POLLOUT, 0};
      const int ready = poll(&writable, 1, remainingMs(clock, timeout_s));
      if (ready == 0) {
        timed_out = true;
        return false;
      }
      if (ready < 0 && errno != EINTR) return false;
    } else if (!(n < 0 && errno == EINTR)) {
      return false;  // EPIPE: the child closed its stdin or is gone
    }
  }
  return true;
}

bool ExternalDetector::waitExit(double timeout_s) {
  if (reaped_) return true;
  const Stopwatch clock;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      reaped_ = status_known_ = true;
      wait_status_ = status;
      return true;
    }
    if (r < 0 && errno == ECHILD) {  // reaped elsewhere (this process ignores SIGCHLD)
      reaped_ = true;
      status_known_ = false;
      return true;
    }
    if (clock.seconds() >= timeout_s) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string ExternalDetector::exitDescription() const {
  if (!reaped_) return "closed its stdout";
  if (!status_known_) return "exited (status unknown)";
  if (WIFEXITED(wait_status_)) return "exited with status " + std::to_string(WEXITSTATUS(wait_status_));
  if (WIFSIGNALED(wait_status_)) {
    const int sig = WTERMSIG(wait_status_);
    const char* what = sigdescr_np(sig);
    return "was killed by signal " + std::to_string(sig) + (what ? " (" + std::string(what) + ")" : std::string());
  }
  return "ended (wait status " + std::to_string(wait_status_) + ")";
}

void ExternalDetector::closePipes() {
  for (int* fd : {&to_child_, &from_child_}) {
    if (*fd >= 0) close(*fd);
    *fd = -1;
  }
  buffer_.clear();
}

void ExternalDetector::stopChild() {
  closePipes();
  // Only a child not yet reaped is signalled: a reaped PID may already belong to another process.
  if (pid_ > 0 && !reaped_) {
    ::kill(pid_, SIGTERM);
    if (!waitExit(params_.stop_grace_s)) {
      ::kill(pid_, SIGKILL);
      waitExit(5);  // SIGKILL cannot be caught; bounded all the same (a process stuck in the kernel)
    }
  }
  pid_ = -1;
}

void ExternalDetector::fail(const std::string& message) {
  stopChild();
  ++failures_in_row_;
  last_failure_ = message;
  if (failures_in_row_ > params_.max_restarts)
    throw Error(message + "; stopped it (" + std::to_string(failures_in_row_) +
                " failures in a row: it is not restarted again)");
  throw Error(message + "; stopped it (the next detect() restarts it)");
}

std::vector<Detection> ExternalDetector::detect(const cv::Mat& frame, const std::string& prompt) {
  if (frame.empty()) throw Error("external detector: the frame is empty");
  if (frame.depth() != CV_8U || (frame.channels() != 1 && frame.channels() != 3))
    throw Error("external detector: the frame must be 8-bit BGR or grey (got type " + std::to_string(frame.type()) +
                ")");
  if (pid_ < 0) {
    if (failures_in_row_ > params_.max_restarts)
      throw Error("external detector '" + name_ + "' failed " + std::to_string(failures_in_row_) +
                  " times in a row (max_restarts = " + std::to_string(params_.max_restarts) +
                  ") and is not restarted again; last failure: " + last_failure_);
    try {
      start();
    } catch (const Error& e) {
      ++failures_in_row_;
      last_failure_ = e.what();
      throw;
    }
    ++restarts_;
  }
  const long long id = next_id_++;
  const std::filesystem::path image = work_dir_ / ("frame-" + std::to_string(id) + ".png");
  // Fast PNG compression: the file lives for one request.
  if (!cv::imwrite(image.string(), frame, {cv::IMWRITE_PNG_COMPRESSION, 1}))
    throw Error("external detector: cannot write the frame to " + image.string());
  struct RemoveAfter {
    std::filesystem::path path;
    ~RemoveAfter() {
      std::error_code ignored;
      std::filesystem::remove(path, ignored);
    }
  } remove_frame{image};

  const json request = {{"id", id}, {"image", image.string()}, {"prompt", prompt}};
  const std::string text = request.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  const std::string who = "external detector '" + name_ + "' (pid " + std::to_string(pid_) + ")";
  const std::string request_name = "request " + std::to_string(id);
  const Stopwatch clock;
  bool timed_out = false;
  if (!writeAll(text, params_.request_timeout_s, timed_out)) {
    if (timed_out)
      fail(who + " did not read " + request_name + " within " + seconds(params_.request_timeout_s) +
           " (request_timeout_s)");
    waitExit(params_.stop_grace_s);
    fail(who + " " + exitDescription() + " before " + request_name + " (its stdin is closed)");
  }
  std::string line;
  switch (readLine(std::max(0.0, params_.request_timeout_s - clock.seconds()), line)) {
    case Read::Line: break;
    case Read::Timeout:
      fail(who + " did not answer " + request_name + " within " + seconds(params_.request_timeout_s) +
           " (request_timeout_s)");
    case Read::TooLong: fail(who + " answered " + request_name + " with a line over 1 MiB: " + excerpt(line));
    case Read::Eof:
      waitExit(params_.stop_grace_s);
      fail(who + " " + exitDescription() + " on " + request_name +
           (line.empty() ? std::string() : " after printing " + excerpt(line)));
  }
  return parseAnswer(line, id, frame.size());
}

std::vector<Detection> ExternalDetector::parseAnswer(const std::string& line, long long id, const cv::Size& frame) {
  const std::string who = "external detector '" + name_ + "' (pid " + std::to_string(pid_) + ")";
  const std::string answer_to = " in its answer to request " + std::to_string(id) + ": " + excerpt(line);
  // A line that is not JSON or answers another request: the stream is out of step, the child is restarted.
  json answer;
  try {
    answer = json::parse(line);
  } catch (const json::exception& e) {
    fail(who + ": not JSON (" + e.what() + ")" + answer_to);
  }
  if (!answer.is_object()) fail(who + ": not a JSON object" + answer_to);
  const auto answer_id = answer.find("id");
  if (answer_id == answer.end()) fail(who + ": no \"id\"" + answer_to);
  if (!answer_id->is_number_integer() || answer_id->get<long long>() != id)
    fail(who + ": id " + answer_id->dump() + ", expected " + std::to_string(id) + answer_to);
  failures_in_row_ = 0;  // an answer in step: the child works

  // An error answer or a bad detection: an Error, the child keeps running.
  if (const auto error = answer.find("error"); error != answer.end())
    throw Error(who + " failed on request " + std::to_string(id) + ": " +
                (error->is_string() ? error->get<std::string>() : error->dump()));
  const auto list = answer.find("detections");
  if (list == answer.end() || !list->is_array()) throw Error(who + ": no \"detections\" list" + answer_to);
  std::vector<Detection> detections;
  for (const json& d : *list) {
    const std::string which = who + ": detection " + std::to_string(detections.size());
    if (!d.is_object()) throw Error(which + " is not an object" + answer_to);
    const auto box = d.find("box");
    const auto finite = [](const json& v) { return v.is_number() && std::isfinite(v.get<double>()); };
    if (box == d.end() || !box->is_array() || box->size() != 4 || !std::all_of(box->begin(), box->end(), finite))
      throw Error(which + ": \"box\" is not 4 finite numbers [x, y, w, h]" + answer_to);
    std::array<double, 4> xywh{};
    std::transform(box->begin(), box->end(), xywh.begin(), [](const json& v) { return v.get<double>(); });
    Detection detection;
    try {
      detection.box = clipBox({xywh[0], xywh[1], xywh[2], xywh[3]}, frame);
    } catch (const Error& e) {
      throw Error(which + ": " + e.what() + answer_to);
    }
    const auto score = d.find("score");
    if (score == d.end() || !finite(*score) || score->get<double>() < 0 || score->get<double>() > 1)
      throw Error(which + ": \"score\" is missing or not a number in [0, 1]" + answer_to);
    detection.score = score->get<double>();
    if (const auto mask = d.find("mask"); mask != d.end() && !mask->is_null()) {
      if (!mask->is_string()) throw Error(which + ": \"mask\" is not a file name" + answer_to);
      const std::filesystem::path path = mask->get<std::string>();
      detection.mask = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
      // Masks written into the private folder are ours to remove (a long run would fill it).
      if (path.parent_path().lexically_normal() == work_dir_.lexically_normal()) {
        std::error_code ignored;
        std::filesystem::remove(path, ignored);
      }
      if (detection.mask.empty())
        throw Error(which + ": mask file '" + path.string() + "' is missing or unreadable" + answer_to);
      try {
        checkMask(detection.mask, frame);
      } catch (const Error& e) {
        throw Error(which + ": mask file '" + path.string() + "': " + e.what() + answer_to);
      }
    }
    detections.push_back(std::move(detection));
  }
  std::stable_sort(detections.begin(), detections.end(),
                   [](const Detection& a, const Detection& b) { return a.score > b.score; });
  return detections;
}

}  // namespace artvs
