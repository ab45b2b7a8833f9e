// artvs_servo_node: live, `rosrun artvs artvs_servo_node _method:=orb ...` (docs/ros.md); offline,
// `artvs_servo_node --bag run.bag --out twists.jsonl [_param:=value ...]` serves a recorded run again without a
// master and writes the twists it would have published, one JSON line per command.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "artvs/core/error.h"
#include "artvs/node/servo_core.h"
#include "ros_io.h"
#include "servo_node.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

std::string argument(int argc, char** argv, const char* name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

bool hasArgument(int argc, char** argv, const char* name) {
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], name) == 0) return true;
  return false;
}

int replay(int argc, char** argv) {
  using artvs::node::FrameResult;
  namespace ros_io = artvs::ros_io;
  const std::string bag_path = argument(argc, argv, "--bag", ""), out_path = argument(argc, argv, "--out", "");
  const std::string colour_topic = argument(argc, argv, "--colour", "/color/image_raw");
  const std::string depth_topic = argument(argc, argv, "--depth", "/depth/image_raw");
  const std::string info_topic = argument(argc, argv, "--info", "/color/camera_info");
  const std::string desired_topic = argument(argc, argv, "--desired", "/desired/image");
  if (out_path.empty()) throw artvs::Error("--bag needs --out FILE (the replayed twists, JSON lines)");
  ros::Time::init();
  artvs::node::ServoCore core(ros_io::argumentParams(argc, argv));
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw artvs::Error("cannot read bag '" + bag_path + "': " + e.what());
  }
  std::ofstream out(out_path);
  if (!out) throw artvs::Error("cannot write " + out_path);
  struct Pending {
    sensor_msgs::ImageConstPtr colour, depth;
    sensor_msgs::CameraInfoConstPtr info;
  };
  std::map<uint64_t, Pending> pending;  // by stamp: lock-step and RealSense triples share one stamp
  int frames = 0, twists = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const std::string& topic = m.getTopic();
    if (topic == desired_topic) {
      if (const auto d = m.instantiate<sensor_msgs::Image>()) core.setDesired(ros_io::imageView(d));
      continue;
    }
    uint64_t stamp = 0;
    if (topic == colour_topic || topic == depth_topic) {
      const auto image = m.instantiate<sensor_msgs::Image>();
      if (!image) continue;
      stamp = image->header.stamp.toNSec();
      (topic == colour_topic ? pending[stamp].colour : pending[stamp].depth) = image;
    } else if (topic == info_topic) {
      const auto info = m.instantiate<sensor_msgs::CameraInfo>();
      if (!info) continue;
      stamp = info->header.stamp.toNSec();
      pending[stamp].info = info;
    } else {
      continue;
    }
    Pending& p = pending[stamp];
    if (!p.colour || !p.depth || !p.info) continue;
    const FrameResult r =
        core.process(ros_io::imageView(p.colour), ros_io::imageView(p.depth), ros_io::cameraInfo(*p.info));
    pending.erase(pending.begin(), std::next(pending.find(stamp)));
    ++frames;
    if (!r.twist) continue;
    const artvs::Twist& t = r.twist->twist;
    nlohmann::json line = {{"stamp_ns", r.twist->header.stamp_ns}, {"twist", {t[0], t[1], t[2], t[3], t[4], t[5]}}};
    out << line.dump() << '\n';
    ++twists;
  }
  std::fprintf(stderr, "artvs_servo_node: replayed %d frames of %s, %d twists -> %s\n", frames, bag_path.c_str(),
               twists, out_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (hasArgument(argc, argv, "--bag")) return replay(argc, argv);
    // Our own SIGINT handling: the node must still publish its last zero twist after Ctrl-C.
    ros::init(argc, argv, "artvs_servo_node", ros::init_options::NoSigintHandler);
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    ros::NodeHandle nh, pnh("~");
    artvs::ros_nodes::ServoNode node(nh, pnh);
    while (ros::ok() && !g_stop) {
      ros::spinOnce();
      ros::WallDuration(0.001).sleep();
    }
    node.shutdown();
    ros::WallDuration(0.2).sleep();  // let the zero twist leave
    ros::shutdown();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_servo_node: %s\n", e.what());
    return 1;
  }
}
