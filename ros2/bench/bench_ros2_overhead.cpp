// The DDS servo node's own cost per frame at 1440 x 1080 and the loop's latency, as bench_ros_overhead measures
// them for ROS 1 (scripts/bench-ros-transports.sh runs both in one go): the simulated camera free-running at 15 Hz,
// the servo node with ORB, both over loopback DDS; per frame the node reports its conversion time, the method's
// compute and its publishing; this program measures image stamp -> twist received. With --soak S it runs S seconds
// instead and reports the servo node's resident memory over time, watchdog zeros and frames served twice.
// Not a test: it prints figures (results/ros2_overhead.txt).
//   bench_ros2_overhead [frames=150] [method=orb] [--soak SECONDS]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "artvs/node/servo_core.h"
#include "child_process.h"
#include "dds.h"
#include "dds_harness.h"
#include "ros2_convert.h"
#include "stats.h"

namespace {

using artvs::testing::median;

long rssKb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(f, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace artvs;
  int frames = 150;
  std::string method = "orb";
  double soak_s = 0;
  std::vector<std::string> plain;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--soak") == 0 && i + 1 < argc) soak_s = std::atof(argv[++i]);
    else plain.push_back(argv[i]);
  }
  if (!plain.empty()) frames = std::atoi(plain[0].c_str());
  if (plain.size() > 1) method = plain[1];
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_bench_ros2_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  dds::Participant peer("artvs_bench");
  std::mutex mutex;
  std::vector<nlohmann::json> states;
  std::vector<double> latency_ms;
  int watchdog_zeros = 0;
  dds::Reader<ros2::String> state(peer, "rt/artvs_servo_node/state", std_msgs_msg_dds__String__desc,
                                  dds::Profile::Latched, 100,
                                  [&](std::shared_ptr<const ros2::String> s, const dds_sample_info_t&) {
                                    const nlohmann::json j = nlohmann::json::parse(s->data);
                                    std::lock_guard<std::mutex> lock(mutex);
                                    const std::string fault = j.value("fault", "");
                                    if (fault == "no_fresh_frame" || fault == "no_camera_info") ++watchdog_zeros;
                                    if (j.value("iteration", 0) > 0 && j.contains("node_ms")) states.push_back(j);
                                  });
  dds::Reader<ros2::TwistStamped> twist(
      peer, "rt/artvs_servo_node/cmd_vel", geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 100,
      [&](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
        const double now_ms = static_cast<double>(node::systemNow()) * 1e-6;
        std::lock_guard<std::mutex> lock(mutex);
        if (!states.empty()) latency_ms.push_back(now_ms - static_cast<double>(ros2::stampOf(t->header.stamp)) * 1e-6);
      });
  const std::string bin = std::string(ARTVS_BINARY_DIR) + "/bin/";
  testing::ChildProcess servo({bin + "artvs_ros2_servo_node", "--ros-args", "-p", "method:=" + method, "-p",
                               "autostart:=true", "-p", "timeout:=2.0", "-p", "image_reliability:=reliable"},
                              (dir / "servo.log").string());
  // Soak: a camera that never ends (judge off); otherwise the trial may end when the servo converges.
  testing::ChildProcess camera(
      {bin + "artvs_ros2_sim_camera_node", "--ros-args", "-p", "index:=0", "-p", "mode:=free", "-p", "rate:=15", "-p",
       soak_s > 0 ? "judge:=false" : "judge:=true", "-p", "max_frames:=100000", "-r",
       "cmd_vel:=/artvs_servo_node/cmd_vel", "-r", "alignment_roll:=/artvs_servo_node/alignment_roll", "-r",
       "servo_state:=/artvs_servo_node/state"},
      (dir / "camera.log").string());
  if (soak_s > 0) {
    std::fprintf(stderr, "bench_ros2_overhead: soak of %.0f s, method %s, camera at 15 Hz\n", soak_s, method.c_str());
    std::vector<std::pair<double, long>> rss;
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      rss.push_back({t, rssKb(servo.pid())});
      if (t >= soak_s || !servo.running()) break;
      std::this_thread::sleep_for(std::chrono::seconds(10));
    }
    std::lock_guard<std::mutex> lock(mutex);
    std::set<long long> stamps;
    int twice = 0;
    for (const auto& s : states) twice += !stamps.insert(s.value("stamp_ns", 0LL)).second;
    // Growth: the last minute's median against the first minute's after warm-up (a frame's 11 MB buffers come and
    // go, so single samples swing by a frame or two).
    std::vector<double> first, last;
    const double end = rss.back().first;
    for (const auto& [t, kb] : rss) {
      if (t >= 60 && t < 120) first.push_back(static_cast<double>(kb));
      if (t >= end - 60) last.push_back(static_cast<double>(kb));
    }
    long low = -1, high = -1;
    for (const auto& [t, kb] : rss)
      if (t >= 60) low = low < 0 ? kb : std::min(low, kb), high = std::max(high, kb);
    std::printf("soak %.0f s (1440x1080 bgr8 + 32FC1 depth at 15 Hz), method %s, servo node alive: %s\n", end,
                method.c_str(), servo.running() ? "yes" : "no");
    std::printf("frames served %zu, served twice %d, watchdog zeros %d\n", states.size(), twice, watchdog_zeros);
    std::printf(
        "resident memory after warm-up (60 s): %ld..%ld kB; median of 60-120 s %.0f kB, of the last minute %.0f kB:"
        " growth %.0f kB\n",
        low, high, median(first), median(last), median(last) - median(first));
    return 0;
  }
  std::fprintf(stderr, "bench_ros2_overhead: %d frames at 1440x1080, method %s, camera at 15 Hz\n", frames,
               method.c_str());
  if (!testing::waitFor(120 + frames, [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return static_cast<int>(states.size()) >= frames;
      })) {
    std::fprintf(stderr, "bench_ros2_overhead: only %zu frames served; logs in %s\n", states.size(), dir.c_str());
    return 1;
  }
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("frames %zu (1440x1080 bgr8 + 32FC1 depth), method %s, over DDS (loopback)\n", states.size(),
              method.c_str());
  artvs::testing::printNodeOverhead(states, latency_ms, 0.5);
  std::filesystem::remove_all(dir);
  return 0;
}
