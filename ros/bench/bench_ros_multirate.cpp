// The free-running ROS loop at camera rate (issue 45, docs/camera-rate.md): a private rosmaster, the simulated camera
// free-running at 15 Hz and the servo node with ART-VS on a given backbone (the DINOv3-S fixture: its real compute
// cost on this machine; its random weights make its matches meaningless, so this measures timing, not servoing),
// with the synchronous loop or the multi-rate loop (~loop multirate), one per process. Per loop: twists received per
// second, the share of frames that got one, the age of the features behind each twist (multi-rate: the state's
// feature_age_s; synchronous: the frame's age when its twist left, i.e. the image stamp to the twist), and the
// method's refreshes per second. Not a test: it prints figures (results/camera_rate/ros_multirate.txt).
//   for l in sync multirate; do bench_ros_multirate BACKBONE $l [seconds=40] [_param:=value ...]; done
// With _tau:=0.999 the method switches to the tiled phase within a few iterations, so the loop pays the tiled cost
// the multi-rate loop is for (the coarse single pass alone takes tens of milliseconds).
#include <algorithm>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <geometry_msgs/TwistStamped.h>
#include <std_msgs/String.h>
#include <nlohmann/json.hpp>

#include "ros_harness.h"
#include "stats.h"

namespace {

using artvs::testing::median;
double percentile90(std::vector<double> v) { return v.empty() ? -1 : artvs::testing::percentile(std::move(v), 0.9); }

int measure(const std::string& backbone, const std::string& loop, double seconds, std::vector<std::string> extra) {
  artvs::testing::RosWorld world("bench_multirate_" + loop);
  std::mutex mutex;
  std::vector<double> ages, twist_times, latencies;
  int frames = 0, refreshes_first = -1, refreshes_last = 0, zeros = 0;
  double t_first = -1, t_last = -1;
  std::vector<double> method_ms;
  ros::Subscriber state_sub =
      world.nh().subscribe<std_msgs::String>("/artvs_servo_node/state", 1000, [&](const std_msgs::String::ConstPtr& m) {
        const nlohmann::json j = nlohmann::json::parse(m->data);
        const auto number = [&](const char* key, double otherwise) {
          const auto it = j.find(key);
          return it != j.end() && it->is_number() ? it->get<double>() : otherwise;
        };
        const auto state = j.find("state");
        if (state == j.end() || !state->is_string() || state->get<std::string>() != "servoing") return;
        if (number("iteration", 0) < 1) return;
        std::lock_guard<std::mutex> lock(mutex);
        ++frames;
        const double age = number("feature_age_s", -1);
        if (age >= 0) ages.push_back(age);
        const double refreshes = number("refreshes", -1);
        if (refreshes >= 0) {
          if (refreshes_first < 0) refreshes_first = static_cast<int>(refreshes), t_first = number("stamp", 0);
          refreshes_last = static_cast<int>(refreshes), t_last = number("stamp", 0);
        }
        if (number("method_ms", 0) > 100) method_ms.push_back(number("method_ms", 0));
      });
  ros::Subscriber twist_sub = world.nh().subscribe<geometry_msgs::TwistStamped>(
      "/artvs_servo_node/cmd_vel", 1000, [&](const geometry_msgs::TwistStamped::ConstPtr& m) {
        const double now = ros::WallTime::now().toSec();
        std::lock_guard<std::mutex> lock(mutex);
        twist_times.push_back(now);
        latencies.push_back(now - m->header.stamp.toSec());
        const auto& l = m->twist.linear;
        const auto& a = m->twist.angular;
        if (l.x == 0 && l.y == 0 && l.z == 0 && a.x == 0 && a.y == 0 && a.z == 0) ++zeros;
      });
  std::vector<std::string> args = {"_method:=artvs",
                                   "_backbone:=" + backbone,
                                   "_loop:=" + loop,
                                   "_autostart:=true",
                                   "_timeout:=5.0",
                                   "_rotation_alignment:=false",
                                   "_stop/max_consecutive_failures:=100000",
                                   "_max_iterations:=100000"};
  args.insert(args.end(), extra.begin(), extra.end());
  world.start("artvs_servo_node", args);
  world.start("artvs_sim_camera_node",
              {"_index:=0", "_mode:=free", "_rate:=15", "cmd_vel:=/artvs_servo_node/cmd_vel",
               "alignment_roll:=/artvs_servo_node/alignment_roll", "servo_state:=/artvs_servo_node/state"});
  // Warm-up: the first twist (the backbone loaded, the camera running), then the measured window.
  if (!artvs::testing::waitFor(180, [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return !twist_times.empty();
      })) {
    std::fprintf(stderr, "bench_ros_multirate: no twist within 180 s; logs in %s\n", world.dir().c_str());
    return 1;
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    ages.clear(), twist_times.clear(), latencies.clear(), method_ms.clear();
    frames = zeros = 0;
    refreshes_first = -1;
  }
  const double start = ros::WallTime::now().toSec();
  artvs::testing::waitFor(seconds + 1, [&] { return ros::WallTime::now().toSec() - start >= seconds; });
  std::lock_guard<std::mutex> lock(mutex);
  const double window = twist_times.empty() ? 0 : twist_times.back() - twist_times.front();
  std::printf("== loop %s, camera 15 Hz, %.0f s measured\n", loop.c_str(), window);
  std::printf("twists received                %zu (%.1f per s; %d zero)\n", twist_times.size(),
              window > 0 ? static_cast<double>(twist_times.size() - 1) / window : 0.0, zeros);
  std::printf("servoing frames (state msgs)   %d\n", frames);
  std::printf("image stamp -> twist           median %.0f ms, p90 %.0f ms\n", median(latencies) * 1e3,
              percentile90(latencies) * 1e3);
  if (!ages.empty())
    std::printf("feature age behind a twist     median %.0f ms, p90 %.0f ms (%zu twists)\n", median(ages) * 1e3,
                percentile90(ages) * 1e3, ages.size());
  else std::printf("feature age behind a twist     = image stamp -> twist (one computation per twist)\n");
  if (refreshes_first >= 0 && t_last > t_first)
    std::printf("refreshes                      %.2f per s\n", (refreshes_last - refreshes_first) / (t_last - t_first));
  if (!method_ms.empty()) std::printf("method per computation         median %.0f ms\n", median(method_ms));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || (std::string(argv[2]) != "sync" && std::string(argv[2]) != "multirate")) {
    std::fprintf(stderr, "usage: bench_ros_multirate BACKBONE sync|multirate [seconds=40]\n");
    return 2;
  }
  // One ROS world per process; further arguments go to the servo node (e.g. _tau:=0.999: the tiled phase at once).
  return measure(argv[1], argv[2], argc > 3 ? std::atof(argv[3]) : 40,
                 std::vector<std::string>(argv + std::min(argc, 4), argv + argc));
}
