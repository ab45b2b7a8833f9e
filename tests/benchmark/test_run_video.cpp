// The video of a run (run_video.h, `artvs sim --index I --video run.mp4`): decoded back with OpenCV, one frame per
// iteration of the record, at the promised size, the current view and the curves changing while the desired view
// stays; one trial only; every iteration reaches the observer in both loops.
#include <stdlib.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "artvs/benchmark/run_video.h"
#include "artvs/benchmark/sim_runner.h"
#include "common/run_artvs.h"
#include "common/temp_dir.h"

using namespace artvs;
namespace fs = std::filesystem;

namespace {

using artvs::test::CliRun;
using artvs::test::runArtvs;

using artvs::test::TempDir;

double meanAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  const cv::Scalar m = cv::mean(d);
  return (m[0] + m[1] + m[2]) / 3;
}

}  // namespace

TEST(RunVideo, FrameSizeIsThreePanelsOfTheCameraAspect) {
  EXPECT_EQ(runVideoFrameSize({1440, 1080}), cv::Size(1440, 360));
  EXPECT_EQ(runVideoFrameSize({640, 480}), cv::Size(1440, 360));
  EXPECT_EQ(runVideoFrameSize({1920, 1080}), cv::Size(3 * 640, 360));
  const cv::Size odd = runVideoFrameSize({1001, 1000});
  EXPECT_EQ(odd.width % 2, 0);
}

TEST(RunVideo, SimVideoDecodesBackToOneFramePerIteration) {
  const TempDir temp("run_video");
  const fs::path& d = temp.path;
  const fs::path video = d / "run.mp4", out = d / "run.jsonl";
  const CliRun run = runArtvs("sim --method oracle --trials 4 --index 1 --max-iterations 40 --quiet --out " +
                              out.string() + " --trace " + (d / "traces").string() + " --video " + video.string());
  ASSERT_EQ(run.code, 0) << run.output;
  std::ifstream in(out);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  const int iterations = nlohmann::json::parse(line)["iterations"].get<int>();
  ASSERT_GT(iterations, 10);

  cv::VideoCapture capture(video.string(), cv::CAP_FFMPEG);
  ASSERT_TRUE(capture.isOpened()) << video;
  std::vector<cv::Mat> frames;
  for (cv::Mat f; capture.read(f);) frames.push_back(f.clone());
  ASSERT_EQ(static_cast<int>(frames.size()), iterations);
  for (const auto& f : frames) ASSERT_EQ(f.size(), cv::Size(1440, 360));
  // Panels: desired | current with the matches | curves. Over the run the camera moved and the curves grew; the
  // desired view (matches' ends aside) stayed.
  const cv::Rect desired(0, 30, 480, 300), current(480, 30, 480, 300), curves(960, 40, 480, 280);
  const cv::Mat &first = frames.front(), &last = frames.back();
  EXPECT_GT(meanAbsDiff(first(current), last(current)), 4.0);
  EXPECT_GT(meanAbsDiff(first(curves), last(curves)), 0.5);
  EXPECT_GT(meanAbsDiff(first(current), last(current)), 2 * meanAbsDiff(first(desired), last(desired)));
  // The translation curve (#1f77b4, BGR 180 119 31) spans more of the curve panel at the end than at the start.
  auto curvePixels = [&](const cv::Mat& f) {
    cv::Mat mask;
    cv::inRange(f(curves), cv::Scalar(150, 90, 0), cv::Scalar(210, 150, 70), mask);
    return cv::countNonZero(mask);
  };
  EXPECT_GT(curvePixels(last), 4 * std::max(1, curvePixels(first)));

  // The same run's trace draws into the HTML report.
  const CliRun report = runArtvs("report " + out.string() + " --html " + (d / "report.html").string() + " --traces " +
                                 (d / "traces").string());
  ASSERT_EQ(report.code, 0) << report.output;
  std::stringstream html;
  html << std::ifstream(d / "report.html").rdbuf();
  EXPECT_NE(html.str().find("trial 1: " + std::to_string(iterations) + " iterations"), std::string::npos);
}

TEST(RunVideo, SimRefusesVideoOfSeveralTrialsAndBadPaths) {
  const TempDir temp("run_video_bad");
  const fs::path& d = temp.path;
  auto expectError = [](const CliRun& r, const std::string& needle) {
    EXPECT_NE(r.code, 0) << r.output;
    EXPECT_LT(r.code, 128) << "crashed: " << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
  };
  const std::string sim = "sim --method oracle --trials 4 --max-iterations 3 --quiet ";
  expectError(runArtvs(sim + "--first 2 --video " + (d / "a.mp4").string()), "select exactly one (--index I)");
  expectError(runArtvs(sim + "--index 0 --index 1 --video " + (d / "a.mp4").string()), "this run selects 2");
  expectError(runArtvs(sim + "--index 0 --video " + (d / "a.mkv").string()), "must end in .mp4");
  expectError(runArtvs(sim + "--index 0 --video /proc/artvs-no-such/a.mp4"), "--video: cannot make the folder");
  fs::create_directories(d / "folder.mp4");  // a path FFmpeg cannot open: the writer's isOpened() check
  expectError(runArtvs(sim + "--index 0 --video " + (d / "folder.mp4").string()), "OpenCV cannot write");
  EXPECT_FALSE(fs::exists(d / "a.mp4"));
}

TEST(RunVideo, ObserverSeesEveryIterationInBothLoops) {
  for (const bool multirate : {false, true}) {
    SimRunConfig config;
    config.trials = 4;
    config.trial.max_iterations = 25;
    if (multirate) {
      config.trial.clock = SimClock::parse("camera:15");
      config.trial.loop = TrialConfig::Loop::MultiRate;
    }
    const SimTrials trials(config);
    int calls = 0, last = -1;
    const TrialResult r = trials.run(2, [&](const IterationView& v) {
      EXPECT_EQ(v.trace.iteration, last + 1);
      EXPECT_EQ(v.current.size(), v.desired.size());
      last = v.trace.iteration;
      ++calls;
    });
    EXPECT_EQ(calls, r.iterations) << (multirate ? "multirate" : "synchronous");
    EXPECT_TRUE(r.trace.empty());  // the observer alone records no trace
  }
}
