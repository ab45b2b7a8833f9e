// An independent ROS 2 peer on Fast DDS (tests/ros2/fastdds_peer) drives the DDS servo node as a ROS 2 Jazzy camera
// and controller on their default middleware would: its frames are served and its twists are the ones the node
// layer computes for the same frames in this process, bit for bit; its rmw_fastrtps-style service request is
// refused without harm, and the command topic starts the run instead.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/geometry.h"
#include "artvs/node/servo_core.h"
#include "child_process.h"
#include "dds_harness.h"

namespace artvs {
namespace {

using testing::ChildProcess;

TEST(Ros2FastDds, FastDdsPeerFramesGiveTheNodeLayersTwists) {
#ifndef ARTVS_HAVE_FASTDDS_PEER
  if (std::getenv("CI") && std::string(std::getenv("CI")) == "true") FAIL() << "the Fast DDS peer is not built";
  GTEST_SKIP() << "SKIPPED: libfastrtps-dev / fastddsgen not installed (scripts/install-deps.sh installs them)";
#else
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_fastdds_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  // Frames of benchmark pose 5 at a quarter of the benchmark's size, the camera moving a little between them.
  SimSettings settings = {{"method", "oracle"}};
  const SimRunConfig sim = simRunConfigFrom(settings);
  CameraIntrinsics k = simulationCamera();
  k.fx *= 0.25, k.fy *= 0.25, k.cx *= 0.25, k.cy *= 0.25, k.width /= 4, k.height /= 4;
  SimTrials trials(sim, k);
  const SimTrials::Setup setup = trials.setup(5);
  const std::string desired = (dir / "desired.png").string();
  cv::imwrite(desired, trials.desired().image);
  std::vector<std::string> frames;
  std::vector<cv::Mat> images;
  Pose wMc = setup.initial_wMc;
  Twist v;
  v << 0.01, -0.005, 0.02, 0, 0, 0.01;
  for (int i = 0; i < 4; ++i) {
    RenderedFrame f;
    setup.renderer->render(wMc, f);
    frames.push_back((dir / ("frame" + std::to_string(i) + ".png")).string());
    cv::imwrite(frames.back(), f.image);
    images.push_back(f.image);
    wMc = integrateBodyTwist(wMc, v, 0.1);
  }
  // What the node layer gives for these frames (started, then the frames in order).
  const nlohmann::json params = {{"method", "orb"}, {"desired_image", desired}, {"limits/ramp_in_s", 0.0}};
  node::ServoCore core(node::jsonParams(params));
  core.start();
  std::vector<Twist> expected;
  for (size_t i = 0; i < images.size(); ++i) {
    const node::Header h{static_cast<node::StampNs>(100 + i) * 1000000000LL, "camera_color_optical_frame"};
    const cv::Mat depth(images[i].size(), CV_32F, cv::Scalar(0.5));
    node::CameraInfoMessage info{
        h, static_cast<uint32_t>(k.height), static_cast<uint32_t>(k.width), {k.fx, 0, k.cx, 0, k.fx, k.cy, 0, 0, 1}};
    const node::FrameResult r = core.process(node::imageMessage(images[i], h), node::imageMessage(depth, h), info);
    ASSERT_TRUE(r.twist);
    expected.push_back(r.twist->twist);
  }
  ASSERT_GT(expected.back().norm(), 0);

  const std::string bin = std::string(ARTVS_BINARY_DIR) + "/bin/";
  ChildProcess servo({bin + "artvs_ros2_servo_node", "--ros-args", "-p", "method:=orb", "-p",
                      "desired_image:=" + desired, "-p", "limits/ramp_in_s:=0.0", "-p", "timeout:=5.0"},
                     (dir / "servo.log").string());
  const auto exact = [](double x) { return nlohmann::json(x).dump(); };  // round-trips the double
  std::vector<std::string> argv = {
      bin + "artvs_fastdds_peer", (dir / "twists.jsonl").string(), "400", exact(k.fx), exact(k.cx), exact(k.cy)};
  argv.insert(argv.end(), frames.begin(), frames.end());
  ChildProcess peer(argv, (dir / "peer.log").string());
  EXPECT_EQ(peer.wait(120), 0);
  EXPECT_TRUE(servo.running()) << "the node died (the rmw_fastrtps request must be refused without harm)";
  std::vector<nlohmann::json> got;
  std::ifstream in(dir / "twists.jsonl");
  for (std::string line; std::getline(in, line);) got.push_back(nlohmann::json::parse(line));
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i]["sec"], 100 + static_cast<int>(i));
    EXPECT_EQ(got[i]["frame_id"], "camera_color_optical_frame");
    for (int j = 0; j < 6; ++j) EXPECT_EQ(got[i]["twist"][j].get<double>(), expected[i][j]) << i << " " << j;
  }
  servo.stop();
  if (HasFailure()) {
    std::cerr << "servo log:\n"
              << std::ifstream(dir / "servo.log").rdbuf() << "\npeer log:\n"
              << std::ifstream(dir / "peer.log").rdbuf() << '\n';
  }
  std::filesystem::remove_all(dir);
#endif
}

}  // namespace
}  // namespace artvs
