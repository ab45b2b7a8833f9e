// ExternalDetector against real second processes: `artvs detect --serve`, the example script, and /bin/sh scripts
// that crash, hang or answer badly. Every process a test starts is stopped by its PID (the detector's destructor,
// or kill() of the one the test forks itself).
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "artvs/core/error.h"
#include "artvs/core/timer.h"
#include "artvs/roi/external_detector.h"
#include "artvs/roi/feature_detector.h"
#include "roi_test_images.h"

namespace fs = std::filesystem;
using namespace artvs;

namespace {

const std::string kReady = "echo '{\"ready\": true, \"name\": \"test\"}'\n";
const std::string kReadForever = "while read -r line; do :; done\n";  // consumes requests, answers none
// Answers every request with its first argument.
const std::string kAnswerArgument = "while read -r line; do printf '%s\\n' \"$1\"; done\n";

bool processGone(pid_t pid) { return kill(pid, 0) == -1 && errno == ESRCH; }

// Exited but not reaped yet (its parent has not called waitpid): state Z in /proc.
bool isZombie(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  const size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] == 'Z';
}

std::string errorOf(const std::function<void()>& call) {
  try {
    call();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

#define EXPECT_MENTIONS(text, part) EXPECT_NE((text).find(part), std::string::npos) << (text)

class ExternalDetectorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string dir = (fs::temp_directory_path() / "artvs-test-external-XXXXXX").string();
    ASSERT_NE(mkdtemp(dir.data()), nullptr);
    dir_ = dir;
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A /bin/sh script of shell built-ins only: no grandchild that would outlive the signalled shell.
  std::string script(const std::string& name, const std::string& body) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << "#!/bin/sh\n" << body;
    fs::permissions(path, fs::perms::owner_all);
    return path.string();
  }
  ExternalDetectorParams params(std::vector<std::string> argv) const {
    ExternalDetectorParams p;
    p.argv = std::move(argv);
    p.startup_timeout_s = 10;
    p.request_timeout_s = 10;
    p.stop_grace_s = 0.5;
    p.stderr_log = (dir_ / "child-stderr.log").string();
    return p;
  }

  fs::path dir_;
  const cv::Mat frame_ = cv::Mat(240, 320, CV_8UC3, cv::Scalar(40, 80, 120));
};

}  // namespace

TEST_F(ExternalDetectorTest, ServedBuiltinDetectorMatchesTheInProcessOne) {
  const cv::Mat reference = artvs::test::randomTexture({640, 480}, 11);
  const std::string reference_png = (dir_ / "reference.png").string();
  ASSERT_TRUE(cv::imwrite(reference_png, reference));
  BuiltinTargetDetector local(reference, cv::Rect2d(200, 150, 240, 180));
  cv::Mat frame;
  cv::warpAffine(reference, frame, cv::getRotationMatrix2D({320, 240}, 12, 0.9), reference.size());
  const std::vector<Detection> expected = local.detect(frame, {});
  ASSERT_EQ(expected.size(), 1u);

  pid_t child = -1;
  fs::path work_dir;
  {
    ExternalDetector served(params({ARTVS_BINARY_DIR "/bin/artvs", "detect", "--serve", "--reference", reference_png,
                                    "--box", "200,150,240,180"}));
    EXPECT_EQ(served.name(), "artvs-features-akaze+orb");
    child = served.pid();
    work_dir = served.workDir();
    ASSERT_GT(child, 0);
    const std::vector<Detection> found = served.detect(frame, "poster");
    ASSERT_EQ(found.size(), 1u);
    EXPECT_NEAR(found[0].box.x, expected[0].box.x, 1e-6);
    EXPECT_NEAR(found[0].box.y, expected[0].box.y, 1e-6);
    EXPECT_NEAR(found[0].box.width, expected[0].box.width, 1e-6);
    EXPECT_NEAR(found[0].box.height, expected[0].box.height, 1e-6);
    EXPECT_NEAR(found[0].score, expected[0].score, 1e-12);
    ASSERT_EQ(found[0].mask.size(), frame.size());
    EXPECT_EQ(cv::countNonZero(found[0].mask != expected[0].mask), 0);
    EXPECT_TRUE(served.detect(artvs::test::randomTexture({640, 480}, 12), {}).empty());  // no target
    EXPECT_TRUE(fs::is_empty(work_dir));  // frames and masks are removed after each answer
    EXPECT_EQ(served.pid(), child);       // one process served both
  }
  EXPECT_TRUE(processGone(child));  // the destructor stopped and reaped it
  EXPECT_FALSE(fs::exists(work_dir));
  std::ifstream log(dir_ / "child-stderr.log");
  std::string logged;
  std::getline(log, logged);
  EXPECT_MENTIONS(logged, "artvs detect --serve");  // its log went to stderr (here the log file), not the protocol
}

TEST_F(ExternalDetectorTest, CrashIsAnErrorWithTheExitStatusAndTheNextDetectRestarts) {
  ExternalDetectorParams p = params({script("crash.sh", kReady + "read -r line\nexit 3\n")});
  p.max_restarts = 2;
  ExternalDetector detector(p);
  const pid_t first = detector.pid();
  std::string error = errorOf([&] { detector.detect(frame_, "mug"); });
  EXPECT_MENTIONS(error, "exited with status 3 on request 1");
  EXPECT_MENTIONS(error, "the next detect() restarts it");
  EXPECT_EQ(detector.pid(), -1);
  EXPECT_TRUE(processGone(first));
  error = errorOf([&] { detector.detect(frame_, "mug"); });  // started again, crashes again
  EXPECT_MENTIONS(error, "exited with status 3 on request 2");
  EXPECT_EQ(detector.restarts(), 1);
  error = errorOf([&] { detector.detect(frame_, "mug"); });
  EXPECT_MENTIONS(error, "3 failures in a row: it is not restarted again");
  EXPECT_EQ(detector.restarts(), 2);
  error = errorOf([&] { detector.detect(frame_, "mug"); });  // max_restarts = 2 spent: no new process
  EXPECT_MENTIONS(error, "is not restarted again; last failure:");
  EXPECT_EQ(detector.restarts(), 2);
  EXPECT_EQ(detector.pid(), -1);
}

TEST_F(ExternalDetectorTest, DeathBySignalIsNamed) {
  ExternalDetector detector(params({script("killed.sh", kReady + "read -r line\nkill -KILL $$\n")}));
  EXPECT_MENTIONS(errorOf([&] { detector.detect(frame_, {}); }), "was killed by signal 9 (Killed) on request 1");
}

TEST_F(ExternalDetectorTest, WritingToADeadChildIsACrashNotSigpipe) {
  ExternalDetector detector(params({script("quits.sh", kReady + "exit 0\n")}));
  const pid_t child = detector.pid();
  const Stopwatch clock;
  while (!isZombie(child) && clock.seconds() < 5) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(isZombie(child));  // gone, its stdin closed: the request write meets EPIPE
  EXPECT_MENTIONS(errorOf([&] { detector.detect(frame_, {}); }), "exited with status 0 before request 1");
  EXPECT_TRUE(processGone(child));
}

TEST_F(ExternalDetectorTest, HangIsATimeoutAndTheChildIsGone) {
  for (const bool ignores_sigterm : {false, true}) {
    ExternalDetectorParams p =
        params({script("hang.sh", (ignores_sigterm ? "trap '' TERM\n" : "") + kReady + kReadForever)});
    p.request_timeout_s = 0.5;
    p.stop_grace_s = 0.3;  // then SIGKILL, for the script that ignores SIGTERM
    ExternalDetector detector(p);
    const pid_t child = detector.pid();
    const Stopwatch clock;
    const std::string error = errorOf([&] { detector.detect(frame_, {}); });
    const double elapsed = clock.seconds();
    EXPECT_MENTIONS(error, "did not answer request 1 within 0.5 s (request_timeout_s)");
    EXPECT_GE(elapsed, 0.45);
    EXPECT_LT(elapsed, 2.5) << "ignores SIGTERM: " << ignores_sigterm;
    EXPECT_TRUE(processGone(child));
    EXPECT_EQ(waitpid(child, nullptr, WNOHANG), -1);  // already reaped: no zombie left
    EXPECT_EQ(detector.pid(), -1);
  }
}

TEST_F(ExternalDetectorTest, NoReadyLineIsAStartupTimeout) {
  ExternalDetectorParams p = params({script("silent.sh", kReadForever)});
  p.startup_timeout_s = 0.5;
  const Stopwatch clock;
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector detector(p); }),
                  "printed no ready line within 0.5 s (startup_timeout_s)");
  EXPECT_LT(clock.seconds(), 2.5);
}

TEST_F(ExternalDetectorTest, GoodAnswerIsParsedSortedAndClipped) {
  const std::string mask_png = (dir_ / "mask.png").string();
  cv::Mat mask = cv::Mat::zeros(frame_.size(), CV_8UC1);
  mask(cv::Rect(10, 20, 30, 40)).setTo(255);
  ASSERT_TRUE(cv::imwrite(mask_png, mask));
  const std::string answer =
      "{\"id\": 1, \"detections\": [{\"box\": [300, 200, 50, 50], \"score\": 0.3}, "
      "{\"box\": [10, 20, 30, 40], \"score\": 0.8, \"mask\": \"" +
      mask_png + "\"}]}";
  ExternalDetector detector(params({script("answer.sh", kReady + kAnswerArgument), answer}));
  EXPECT_EQ(detector.name(), "test");
  const std::vector<Detection> found = detector.detect(frame_, "mug");
  ASSERT_EQ(found.size(), 2u);
  EXPECT_EQ(found[0].box, cv::Rect2d(10, 20, 30, 40));  // best first
  EXPECT_DOUBLE_EQ(found[0].score, 0.8);
  EXPECT_EQ(cv::countNonZero(found[0].mask != mask), 0);
  EXPECT_EQ(found[1].box, cv::Rect2d(300, 200, 20, 40));  // clipped to the 320 x 240 frame
  EXPECT_TRUE(found[1].mask.empty());
  EXPECT_TRUE(fs::exists(mask_png));  // not in the detector's folder: the child's file, left alone
}

TEST_F(ExternalDetectorTest, MalformedAnswersAreErrorsWithTheReasonAndTheLine) {
  const std::string small_mask = (dir_ / "small.png").string();
  ASSERT_TRUE(cv::imwrite(small_mask, cv::Mat(10, 10, CV_8UC1, cv::Scalar(255))));
  struct Case {
    std::string answer, reason;
    bool child_kept;  // the stream is still in step
  };
  const std::string detection = "{\"id\": 1, \"detections\": [{\"box\": [10, 10, 50, 50], ";
  for (const Case& c :
       {Case{"not json at all", "not JSON", false}, Case{"[1, 2]", "not a JSON object", false},
        Case{"{\"detections\": []}", "no \"id\"", false},
        Case{"{\"id\": 7, \"detections\": []}", "id 7, expected 1", false},
        Case{"{\"id\": \"1\", \"detections\": []}", "id \"1\", expected 1", false},
        Case{"{\"id\": 1}", "no \"detections\" list", true},
        Case{"{\"id\": 1, \"detections\": [{\"box\": [1, 2, 3], \"score\": 0.5}]}", "\"box\" is not 4 finite", true},
        Case{"{\"id\": 1, \"detections\": [{\"box\": [1, 2, \"a\", 4], \"score\": 0.5}]}", "\"box\" is not 4", true},
        Case{"{\"id\": 1, \"detections\": [{\"box\": [500, 10, 50, 50], \"score\": 0.5}]}", "no pixel inside", true},
        Case{"{\"id\": 1, \"detections\": [{\"box\": [10, 10, -5, 50], \"score\": 0.5}]}", "is empty", true},
        Case{detection + "\"score\": 1.5}]}", "\"score\" is missing or not a number in [0, 1]", true},
        Case{detection + "\"score\": null}]}", "\"score\" is missing", true},
        Case{detection + "\"score\": 0.5, \"mask\": \"/nonexistent/m.png\"}]}", "missing or unreadable", true},
        Case{detection + "\"score\": 0.5, \"mask\": \"" + small_mask + "\"}]}", "ROI mask is 10 x 10", true},
        Case{detection + "\"score\": 0.5, \"mask\": 3}]}", "\"mask\" is not a file name", true}}) {
    ExternalDetector detector(params({script("answer.sh", kReady + kAnswerArgument), c.answer}));
    const pid_t child = detector.pid();
    const std::string error = errorOf([&] { detector.detect(frame_, {}); });
    EXPECT_MENTIONS(error, c.reason);
    EXPECT_MENTIONS(error, "answer to request 1: '" + c.answer + "'");  // the offending line
    if (c.child_kept) {
      EXPECT_EQ(detector.pid(), child) << c.answer;
      EXPECT_EQ(kill(child, 0), 0) << c.answer;
    } else {
      EXPECT_EQ(detector.pid(), -1) << c.answer;
      EXPECT_TRUE(processGone(child)) << c.answer;
    }
  }
  // A long line is cut in the message.
  ExternalDetector detector(params({script("answer.sh", kReady + kAnswerArgument), std::string(500, 'x')}));
  const std::string error = errorOf([&] { detector.detect(frame_, {}); });
  EXPECT_MENTIONS(error, "...' (500 bytes)");
  EXPECT_LT(error.size(), 500u);
}

TEST_F(ExternalDetectorTest, ErrorAnswerCarriesItsTextAndKeepsTheChild) {
  ExternalDetector detector(
      params({script("answer.sh", kReady + kAnswerArgument), "{\"id\": 1, \"error\": \"CUDA out of memory\"}"}));
  const pid_t child = detector.pid();
  EXPECT_MENTIONS(errorOf([&] { detector.detect(frame_, {}); }), "failed on request 1: CUDA out of memory");
  EXPECT_EQ(detector.pid(), child);
  EXPECT_EQ(kill(child, 0), 0);
}

TEST_F(ExternalDetectorTest, ProgramThatCannotStartIsAClearError) {
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({})); }), "argv is empty");
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({"/nonexistent/detector"})); }),
                  "program '/nonexistent/detector' does not exist");
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({"artvs-no-such-detector-program"})); }),
                  "program 'artvs-no-such-detector-program' not found on PATH");
  const fs::path plain = dir_ / "plain.txt";
  std::ofstream(plain) << "not a program\n";
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({plain.string()})); }), "is not an executable file");
  // exec itself fails: the interpreter does not exist.
  const fs::path bad_interpreter = dir_ / "bad-interpreter";
  std::ofstream(bad_interpreter) << "#!/nonexistent/interpreter\n";
  fs::permissions(bad_interpreter, fs::perms::owner_all);
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({bad_interpreter.string()})); }),
                  "cannot start '" + bad_interpreter.string() + "': No such file or directory");
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(params({script("fails.sh", "echo 'no GPU' >&2\nexit 1\n")})); }),
                  "exited with status 1 before its ready line");
  const std::string not_ready = errorOf([&] { ExternalDetector d(params({script("chatty.sh", "echo hello\n")})); });
  EXPECT_MENTIONS(not_ready, "printed 'hello' instead of its ready line");
  ExternalDetectorParams bad_log = params({script("ok.sh", kReady + kReadForever)});
  bad_log.stderr_log = "/nonexistent/folder/detector.log";
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(bad_log); }), "cannot open the stderr log");
  ExternalDetectorParams bad_timeout = params({script("ok.sh", kReady + kReadForever)});
  bad_timeout.request_timeout_s = 0;
  EXPECT_MENTIONS(errorOf([&] { ExternalDetector d(bad_timeout); }), "timeouts must be positive");
  ExternalDetector detector(params({script("ok.sh", kReady + kReadForever)}));
  EXPECT_MENTIONS(errorOf([&] { detector.detect(cv::Mat(), {}); }), "the frame is empty");
}

TEST_F(ExternalDetectorTest, ExampleScriptSpeaksTheProtocol) {
  if (!fs::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  ExternalDetector detector(params({"/usr/bin/python3", ARTVS_SOURCE_DIR "/scripts/detector-example.py", "--box",
                                    "10,20,100,50", "--score", "0.7", "--name", "example"}));
  EXPECT_EQ(detector.name(), "example");
  for (int i = 0; i < 2; ++i) {
    const std::vector<Detection> found = detector.detect(frame_, "red mug");
    ASSERT_EQ(found.size(), 1u);
    EXPECT_EQ(found[0].box, cv::Rect2d(10, 20, 100, 50));
    EXPECT_DOUBLE_EQ(found[0].score, 0.7);
  }
}

TEST_F(ExternalDetectorTest, ChildDiesWithItsParent) {
  // This process adopts orphans (a subreaper) for the test, so that it can reap the detector of the parent it kills.
  ASSERT_EQ(prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  // The detector blocks on a FIFO nobody opens, not on its stdin: the end of input when its parent dies would end
  // it as well, only PR_SET_PDEATHSIG ends this one (with SIGKILL).
  const fs::path fifo = dir_ / "never-written";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  const ExternalDetectorParams p = params({script("blocked.sh", kReady + "read -r line < '" + fifo.string() + "'\n")});
  const pid_t parent = fork();
  ASSERT_GE(parent, 0);
  if (parent == 0) {  // the detector's parent: reports the detector's PID, then waits to be killed
    close(fds[0]);
    try {
      ExternalDetector detector(p);
      const pid_t child = detector.pid();
      const std::string work_dir = detector.workDir().string();  // its destructor will not run: the test removes it
      if (write(fds[1], &child, sizeof child) == static_cast<ssize_t>(sizeof child) &&
          write(fds[1], work_dir.data(), work_dir.size()) == static_cast<ssize_t>(work_dir.size()))
        for (;;) pause();
    } catch (...) {
    }
    _exit(1);
  }
  close(fds[1]);
  pid_t child = -1;
  const ssize_t got = read(fds[0], &child, sizeof child);
  char work_dir[4096];
  const ssize_t work_dir_size = got > 0 ? read(fds[0], work_dir, sizeof work_dir) : 0;
  close(fds[0]);
  kill(parent, SIGKILL);
  waitpid(parent, nullptr, 0);
  if (work_dir_size > 0) fs::remove_all(std::string(work_dir, static_cast<size_t>(work_dir_size)));
  ASSERT_EQ(got, static_cast<ssize_t>(sizeof child)) << "the detector did not start";
  int status = 0;
  pid_t reaped = 0;
  const Stopwatch clock;
  while ((reaped = waitpid(child, &status, WNOHANG)) == 0 && clock.seconds() < 3)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  if (reaped == 0) {  // it outlived its parent: stop it here
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
  }
  prctl(PR_SET_CHILD_SUBREAPER, 0);
  ASSERT_EQ(reaped, child) << "the detector outlived its parent";
  EXPECT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGKILL);
}

TEST(SplitCommand, WordsAsAShellSplitsThemWithoutCommandSubstitution) {
  EXPECT_EQ(splitCommand("python3 my_wrapper.py --model sam3"),
            (std::vector<std::string>{"python3", "my_wrapper.py", "--model", "sam3"}));
  EXPECT_EQ(splitCommand("'/opt/my models/run.sh' \"a b\" c\\ d"),
            (std::vector<std::string>{"/opt/my models/run.sh", "a b", "c d"}));
  for (const char* bad : {"", "   ", "run $(rm -rf x)", "run `id`", "a | b", "run 'unterminated"})
    EXPECT_THROW(splitCommand(bad), Error) << bad;
}
