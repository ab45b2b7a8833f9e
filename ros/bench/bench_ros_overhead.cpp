// The servo node's own cost per frame at 1440 x 1080 and the loop's latency (issue: overhead under 3 ms per frame).
// A private rosmaster, the simulated camera free-running at 15 Hz and the servo node with ORB; per frame the node
// reports its conversion time (ROS image -> cv::Mat, depth to metres, the frame checks), the method's compute and
// the time its publishing took; this program measures the end-to-end latency from the image stamp to the twist's
// arrival. Not a test: it prints figures (results/ros_overhead.txt).
//   bench_ros_overhead [frames=150] [method=orb]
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

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 150;
  const std::string method = argc > 2 ? argv[2] : "orb";
  artvs::testing::RosWorld world("bench_overhead");
  std::mutex mutex;
  std::vector<nlohmann::json> states;
  std::vector<double> latency_ms;
  ros::Subscriber state_sub =
      world.nh().subscribe<std_msgs::String>("/artvs_servo_node/state", 100, [&](const std_msgs::String::ConstPtr& m) {
        const nlohmann::json j = nlohmann::json::parse(m->data);
        std::lock_guard<std::mutex> lock(mutex);
        const auto it = j.find("iteration");
        if (it != j.end() && it->is_number_integer() && it->get<int>() > 0 && j.contains("node_ms"))
          states.push_back(j);
      });
  ros::Subscriber twist_sub = world.nh().subscribe<geometry_msgs::TwistStamped>(
      "/artvs_servo_node/cmd_vel", 100, [&](const geometry_msgs::TwistStamped::ConstPtr& m) {
        const double now = ros::WallTime::now().toSec();
        std::lock_guard<std::mutex> lock(mutex);
        if (!states.empty()) latency_ms.push_back((now - m->header.stamp.toSec()) * 1e3);
      });
  world.start("artvs_servo_node", {"_method:=" + method, "_autostart:=true", "_timeout:=2.0"});
  world.start("artvs_sim_camera_node",
              {"_index:=0", "_mode:=free", "_rate:=15", "cmd_vel:=/artvs_servo_node/cmd_vel",
               "alignment_roll:=/artvs_servo_node/alignment_roll", "servo_state:=/artvs_servo_node/state"});
  std::fprintf(stderr, "bench_ros_overhead: %d frames at 1440x1080, method %s, camera at 15 Hz\n", frames,
               method.c_str());
  if (!artvs::testing::waitFor(120 + frames, [&] {
        std::lock_guard<std::mutex> lock(mutex);
        return static_cast<int>(states.size()) >= frames;
      })) {
    std::fprintf(stderr, "bench_ros_overhead: only %zu frames served; logs in %s\n", states.size(),
                 world.dir().c_str());
    return 1;
  }
  std::lock_guard<std::mutex> lock(mutex);
  std::printf("frames %zu (1440x1080 bgr8 + 32FC1 depth), method %s\n", states.size(), method.c_str());
  artvs::testing::printNodeOverhead(states, latency_ms, 3.0);
  return 0;
}
