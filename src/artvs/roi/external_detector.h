#pragma once
// A target detector in another process (METHOD.md section 7, issue 26): a user's program (a LangSAM, SAM3 or
// Grounding DINO wrapper, or `artvs detect --serve`) that speaks the JSON lines protocol of
// docs/detector-protocol.md on its stdin and stdout. The program is started, supervised and stopped here:
//  - the constructor starts it and waits for its ready line (startup_timeout_s: models load slowly);
//  - each detect() writes the frame as a PNG into a private temporary folder (removed by the destructor), sends one
//    request line and waits at most request_timeout_s for the answer (poll(), never blocking forever);
//  - a timeout, a crash (end of its stdout; the exit status or signal is in the message) or an answer line out of
//    step (not JSON, no or another id) is an artvs::Error; the child is then stopped by its PID (SIGTERM, SIGKILL
//    after stop_grace_s, reaped: no zombie) and the next detect() starts it again, up to max_restarts failures in a
//    row (an answer in step resets the count);
//  - an {"error": ...} answer, or one whose detections are bad (box, score, mask file), is an artvs::Error with the
//    reason and the line; the child, still in step, keeps running;
//  - the destructor closes the child's stdin (a well-behaved child exits at end of input), then stops it by PID.
// The child gets PR_SET_PDEATHSIG = SIGKILL, so it does not outlive this process. Linux sends it when the *thread*
// that started the child ends: start detectors from a thread that lives as long as they do (the restart in
// detect() starts it from the calling thread). Only the child itself is signalled, by its PID: a wrapper script
// should `exec` its program. Writing to a dead child is handled (SIGPIPE is blocked around the write and EPIPE
// reported as a crash). One detect() at a time: the class is not thread-safe.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "artvs/roi/target_detector.h"

namespace artvs {

struct ExternalDetectorParams {
  std::vector<std::string> argv;  // the program (looked up on PATH when it has no '/') and its arguments
  double startup_timeout_s = 30;  // until the ready line
  double request_timeout_s = 10;  // from sending a request to its answer line
  double stop_grace_s = 1;        // SIGTERM (or end of input, in the destructor) to SIGKILL
  std::string stderr_log;         // the child's stderr: empty = this process's stderr, else appended to this file
  int max_restarts = 3;           // failures in a row after which detect() no longer restarts the child
};

// The words of a detector command line as a shell splits them (wordexp(3): quotes and backslashes group words, so
// a path with spaces stays one argument; variables expand), with command substitution refused. An Error for an
// empty command or bad syntax.
std::vector<std::string> splitCommand(const std::string& command);

class ExternalDetector : public TargetDetector {
 public:
  // Starts the program and waits for its ready line: an Error when it cannot be started, exits or times out first.
  explicit ExternalDetector(const ExternalDetectorParams& params);
  ~ExternalDetector() override;
  ExternalDetector(const ExternalDetector&) = delete;
  ExternalDetector& operator=(const ExternalDetector&) = delete;

  // The name of the ready line, else the program's file name.
  std::string name() const override;
  // The child's detections, best (highest score) first; boxes are clipped to the frame, masks checked for size.
  std::vector<Detection> detect(const cv::Mat& frame, const std::string& prompt) override;

  // The running child's PID, -1 while there is none (after a failure, until the next detect()).
  pid_t pid() const { return pid_; }
  // How many times detect() started the child again after a failure.
  int restarts() const { return restarts_; }
  // The private folder of the frames (and the place for the child's mask files; see the protocol).
  const std::filesystem::path& workDir() const { return work_dir_; }

 private:
  enum class Read { Line, Eof, Timeout, TooLong };
  void start();
  Read readLine(double timeout_s, std::string& line);
  bool writeAll(const std::string& data, double timeout_s, bool& timed_out);
  bool waitExit(double timeout_s);
  std::string exitDescription() const;
  // Stops the child by its PID (SIGTERM, then SIGKILL) and reaps it; closes the pipes.
  void stopChild();
  void closePipes();
  std::vector<Detection> parseAnswer(const std::string& line, long long id, const cv::Size& frame);
  // Stops the child, counts the failure and throws `message` (the next detect() restarts the child).
  [[noreturn]] void fail(const std::string& message);

  ExternalDetectorParams params_;
  std::string program_;  // argv[0] resolved on PATH
  std::string name_;
  std::filesystem::path work_dir_;
  pid_t pid_ = -1;
  bool reaped_ = true;
  int wait_status_ = 0;
  bool status_known_ = false;
  int to_child_ = -1, from_child_ = -1;
  std::string buffer_;  // bytes of the child's stdout after the last complete line
  long long next_id_ = 1;
  int failures_in_row_ = 0;
  int restarts_ = 0;
  std::string last_failure_;
};

}  // namespace artvs
