// artvs_ros2_servo_node: the servo node (src/artvs/node/servo_node.h) over ROS 2's DDS, with no ROS 2 install
// (docs/ros2.md): `artvs_ros2_servo_node --ros-args --params-file servo.yaml -r color/image_raw:=/camera/...`.
// Topics, parameters and faults are the ROS 1 node's; services answer rmw_cyclonedds_cpp clients, and the same
// control is a topic (~/command, std_msgs/String) for clients on other middlewares. Offline,
// `artvs_ros2_servo_node --bag run.mcap --out twists.jsonl [--ros-args -p ...]` replays a rosbag2 recording (.db3,
// .mcap or its folder) as the ROS 1 node's `--bag` does, and writes the twists it would have published.
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <deque>
#include <fstream>
#include <thread>

#include <spdlog/spdlog.h>

#include "artvs/core/error.h"
#include "artvs/node/bag_replay.h"
#include "artvs/node/servo_node.h"
#include "cdr.h"
#include "dds.h"
#include "job_queue.h"
#include "ros2_args.h"
#include "ros2_convert.h"
#include "ros2_services.h"
#include "rosbag2_reader.h"

namespace {

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop = true; }

using namespace artvs;
using ros2::CameraInfo;
using ros2::Image;

class Ros2ServoNode : public node::ServoNodeOutputs {
 public:
  explicit Ros2ServoNode(const ros2::RosArgs& args) : p_(args.node_name, args.ns) {
    for (const auto& [from, to] : args.remaps) p_.remap(from, to);
    const std::string gripper_topic = node::param(args.params, "gripper/topic", "gripper/command");
    cmd_ = std::make_unique<dds::Writer<ros2::TwistStamped>>(
        p_, rt("~/cmd_vel"), geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 10);
    state_ = std::make_unique<dds::Writer<ros2::String>>(p_, rt("~/state"), std_msgs_msg_dds__String__desc,
                                                         dds::Profile::Latched, 10);
    roll_ = std::make_unique<dds::Writer<ros2::Float64>>(p_, rt("~/alignment_roll"), std_msgs_msg_dds__Float64__desc,
                                                         dds::Profile::Default, 10);
    gripper_ = std::make_unique<dds::Writer<ros2::Float64>>(p_, rt(gripper_topic), std_msgs_msg_dds__Float64__desc,
                                                            dds::Profile::Latched, 1);
    debug_ = std::make_unique<dds::Writer<Image>>(p_, rt("~/debug_image"), sensor_msgs_msg_dds__Image__desc,
                                                  dds::Profile::SensorData, 1);
    result_ = std::make_unique<dds::Writer<ros2::String>>(p_, rt("~/command_result"), std_msgs_msg_dds__String__desc,
                                                          dds::Profile::Default, 10);
    node_ = std::make_unique<node::ServoNode>(args.params, *this);
    const int depth = node::param(args.params, "image_queue", 5);
    // best_effort (the default) matches any camera; reliable recovers the fragments of large frames that a full
    // socket buffer drops, from a reliable writer (realsense2_camera's, our simulated camera's), at the cost of
    // matching reliable writers only (docs/ros2.md).
    const std::string reliability = node::param(args.params, "image_reliability", "best_effort");
    if (reliability != "best_effort" && reliability != "reliable")
      throw Error("~image_reliability must be best_effort or reliable, got '" + reliability + "'");
    const dds::Profile images = reliability == "reliable" ? dds::Profile::Default : dds::Profile::SensorData;
    colour_ = std::make_unique<dds::Reader<Image>>(
        p_, rt("color/image_raw"), sensor_msgs_msg_dds__Image__desc, images, depth,
        [this](std::shared_ptr<const Image> m, const dds_sample_info_t&) { node_->onColour(ros2::imageView(m)); });
    depth_ = std::make_unique<dds::Reader<Image>>(
        p_, rt("depth/image_raw"), sensor_msgs_msg_dds__Image__desc, images, depth,
        [this](std::shared_ptr<const Image> m, const dds_sample_info_t&) { node_->onDepth(ros2::imageView(m)); });
    info_ = std::make_unique<dds::Reader<CameraInfo>>(
        p_, rt("color/camera_info"), sensor_msgs_msg_dds__CameraInfo__desc, images, depth,
        [this](std::shared_ptr<const CameraInfo> m, const dds_sample_info_t&) { node_->onInfo(ros2::cameraInfo(*m)); });
    desired_ = std::make_unique<dds::Reader<Image>>(p_, rt("desired/image"), sensor_msgs_msg_dds__Image__desc,
                                                    dds::Profile::Latched, 1,
                                                    [this](std::shared_ptr<const Image> m, const dds_sample_info_t&) {
                                                      enqueue([this, m] { node_->onDesired(ros2::imageView(m)); });
                                                    });
    command_ = std::make_unique<dds::Reader<ros2::String>>(
        p_, rt("~/command"), std_msgs_msg_dds__String__desc, dds::Profile::Default, 10,
        [this](std::shared_ptr<const ros2::String> m, const dds_sample_info_t&) {
          const std::string name = m->data ? m->data : "";
          enqueue([this, name] {
            const node::TriggerResult r = node_->call(name);
            const std::string json =
                nlohmann::json{{"service", name}, {"success", r.success}, {"message", r.message}}.dump();
            ros2::String s{const_cast<char*>(json.c_str())};
            result_->write(s);
          });
        });
    for (const std::string& name : node::ServoNode::serviceNames()) {
      const std::string fq = p_.resolve("~/" + name);
      auto reply = std::make_shared<dds::Writer<std_srvs_srv_dds__Trigger_Response_>>(
          p_, "rr" + fq + "Reply", std_srvs_srv_dds__Trigger_Response__desc, dds::Profile::Default, 10);
      replies_.push_back(reply);
      services_.push_back(std::make_unique<dds::Reader<std_srvs_srv_dds__Trigger_Request_>>(
          p_, "rq" + fq + "Request", std_srvs_srv_dds__Trigger_Request__desc, dds::Profile::Default, 10,
          [this, name, reply](std::shared_ptr<const std_srvs_srv_dds__Trigger_Request_> req, const dds_sample_info_t&) {
            const uint64_t guid = req->guid_;
            const int64_t seq = req->seq_;
            enqueue([this, name, reply, guid, seq] {
              const node::TriggerResult r = node_->call(name);
              // rmw_cyclonedds_cpp: the reply echoes the request's client guid and sequence number.
              std_srvs_srv_dds__Trigger_Response_ res{guid, seq, r.success, const_cast<char*>(r.message.c_str())};
              reply->write(res);
            });
          }));
    }
    worker_ = std::thread([this] { serviceLoop(); });
    spdlog::info("{}: on DDS domain {}, namespace {}", args.node_name,
                 std::getenv("ROS_DOMAIN_ID") ? std::getenv("ROS_DOMAIN_ID") : "0", args.ns);
  }

  ~Ros2ServoNode() override {
    jobs_.close();
    if (worker_.joinable()) worker_.join();
  }

  void shutdown() {
    // Inputs off first, then the node's last zero twist, then give it time to leave.
    colour_.reset();
    depth_.reset();
    info_.reset();
    node_->shutdown();
  }

  void publishTwist(const node::TwistMessage& t) override { cmd_->write(ros2::twistStruct(t)); }
  void publishState(const std::string& json) override {
    ros2::String s{const_cast<char*>(json.c_str())};
    state_->write(s);
  }
  void publishRoll(double roll) override { roll_->write(ros2::Float64{roll}); }
  void publishGripper(double value) override { gripper_->write(ros2::Float64{value}); }
  bool wantsDebugImage() override { return debug_->matched() > 0; }
  void publishDebugImage(const node::ImageMessage& m) override { debug_->write(ros2::imageStruct(m)); }

 private:
  std::string rt(const std::string& ros_name) const { return "rt" + p_.resolve(ros_name); }

  // Service calls and desired images wait for the method (seconds): never on Cyclone's receive thread.
  void enqueue(ros2::JobQueue::Job job) { jobs_.push(std::move(job)); }
  void serviceLoop() {
    while (!jobs_.closed())
      for (auto& job : jobs_.take(std::chrono::seconds(1))) job();
  }

  dds::Participant p_;
  std::unique_ptr<dds::Writer<ros2::TwistStamped>> cmd_;
  std::unique_ptr<dds::Writer<ros2::String>> state_, result_;
  std::unique_ptr<dds::Writer<ros2::Float64>> roll_, gripper_;
  std::unique_ptr<dds::Writer<Image>> debug_;
  std::vector<std::shared_ptr<dds::Writer<std_srvs_srv_dds__Trigger_Response_>>> replies_;
  std::unique_ptr<node::ServoNode> node_;
  std::unique_ptr<dds::Reader<Image>> colour_, depth_, desired_;
  std::unique_ptr<dds::Reader<CameraInfo>> info_;
  std::unique_ptr<dds::Reader<ros2::String>> command_;
  std::vector<std::unique_ptr<dds::Reader<std_srvs_srv_dds__Trigger_Request_>>> services_;
  ros2::JobQueue jobs_;
  std::thread worker_;
};

// A recorded message as the ROS 2 type it must be: an Error naming the message when it is not.
template <typename T>
std::shared_ptr<const T> decode(const ros2::BagMessage& m, const dds_topic_descriptor_t& desc, const char* type) {
  const std::string which = "message on " + m.topic + " at " + std::to_string(m.log_time_ns) + " ns";
  if (!m.encoding.empty() && m.encoding != "cdr")
    throw Error(which + " is serialised as '" + m.encoding + "', not cdr");
  if (!m.type.empty() && m.type != type) throw Error(which + " is a " + m.type + ", not a " + type);
  auto sample = dds::deserializeAs<T>(m.data, desc);
  if (!sample) throw Error(which + " is not a valid " + std::string(type) + " (corrupt CDR)");
  return sample;
}

int replay(int argc, char** argv) {
  using Kind = node::ReplayTopics::Kind;
  const node::ReplayArguments replay_args = node::replayArguments(argc, argv);
  const std::string& bag_path = replay_args.bag;
  const std::string& out_path = replay_args.out;
  const node::ReplayTopics& topics = replay_args.topics;
  const ros2::RosArgs args = ros2::parseRosArgs(argc, argv, "artvs_servo_node");
  node::ServoCore core(args.params);
  const std::vector<ros2::BagMessage> messages = ros2::readBag(bag_path);
  std::ofstream out(out_path);
  if (!out) throw Error("cannot write " + out_path);
  node::BagReplay replay(core, out);
  constexpr const char* kImage = "sensor_msgs/msg/Image";
  for (const ros2::BagMessage& m : messages) {
    switch (topics.kind(m.topic)) {
      case Kind::Desired:
        replay.onDesired(ros2::imageView(decode<Image>(m, sensor_msgs_msg_dds__Image__desc, kImage)));
        break;
      case Kind::Colour:
        replay.onColour(ros2::imageView(decode<Image>(m, sensor_msgs_msg_dds__Image__desc, kImage)));
        break;
      case Kind::Depth:
        replay.onDepth(ros2::imageView(decode<Image>(m, sensor_msgs_msg_dds__Image__desc, kImage)));
        break;
      case Kind::Info:
        replay.onInfo(ros2::cameraInfo(
            *decode<CameraInfo>(m, sensor_msgs_msg_dds__CameraInfo__desc, "sensor_msgs/msg/CameraInfo")));
        break;
      case Kind::Other: break;
    }
  }
  out.close();
  if (!out) throw Error("cannot write " + out_path);
  std::fprintf(stderr, "artvs_ros2_servo_node: replayed %d frames of %s, %d twists -> %s\n", replay.frames(),
               bag_path.c_str(), replay.twists(), out_path.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (node::wantsReplay(argc, argv)) return replay(argc, argv);
    const ros2::RosArgs args = ros2::parseRosArgs(argc, argv, "artvs_servo_node");
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    Ros2ServoNode node(args);
    while (!g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    node.shutdown();
    std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the zero twist leave
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_ros2_servo_node: %s\n", e.what());
    return 1;
  }
}
