// artvs_servo_node: live, `rosrun artvs artvs_servo_node _method:=orb ...` (docs/ros.md); offline,
// `artvs_servo_node --bag run.bag --out twists.jsonl [_param:=value ...]` serves a recorded run again without a
// master and writes the twists it would have published, one JSON line per command.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <string>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "artvs/core/error.h"
#include "artvs/node/bag_replay.h"
#include "artvs/node/servo_core.h"
#include "ros_io.h"
#include "servo_node.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

int replay(int argc, char** argv) {
  namespace ros_io = artvs::ros_io;
  using Kind = artvs::node::ReplayTopics::Kind;
  const artvs::node::ReplayArguments args = artvs::node::replayArguments(argc, argv);
  const std::string& bag_path = args.bag;
  const std::string& out_path = args.out;
  const artvs::node::ReplayTopics& topics = args.topics;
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
  artvs::node::BagReplay replay(core, out);
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    switch (topics.kind(m.getTopic())) {
      case Kind::Desired:
        if (const auto d = m.instantiate<sensor_msgs::Image>()) replay.onDesired(ros_io::imageView(d));
        break;
      case Kind::Colour:
        if (const auto image = m.instantiate<sensor_msgs::Image>()) replay.onColour(ros_io::imageView(image));
        break;
      case Kind::Depth:
        if (const auto image = m.instantiate<sensor_msgs::Image>()) replay.onDepth(ros_io::imageView(image));
        break;
      case Kind::Info:
        if (const auto info = m.instantiate<sensor_msgs::CameraInfo>()) replay.onInfo(ros_io::cameraInfo(*info));
        break;
      case Kind::Other: break;
    }
  }
  std::fprintf(stderr, "artvs_servo_node: replayed %d frames of %s, %d twists -> %s\n", replay.frames(),
               bag_path.c_str(), replay.twists(), out_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (artvs::node::wantsReplay(argc, argv)) return replay(argc, argv);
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
