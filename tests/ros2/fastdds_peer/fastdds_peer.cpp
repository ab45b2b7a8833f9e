// An independent ROS 2 peer on eProsima Fast DDS (the middleware family of ROS 2 Jazzy's default rmw_fastrtps_cpp),
// with types that fastddsgen generated from our IDL: what a ROS 2 camera and controller on their default middleware
// do on the wire. It sends a rmw_fastrtps-style Trigger request (which our node must ignore), asks the node to
// start through its command topic, publishes colour (PNG files), depth and camera_info frames, and writes every
// twist it receives as a JSON line.
//   artvs_fastdds_peer OUT.jsonl PERIOD_MS FX CX CY FRAME.png...
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fastrtps_triggerPubSubTypes.h"
#include "ros2_messagesPubSubTypes.h"

using namespace eprosima::fastdds::dds;
namespace msg = sensor_msgs::msg::dds_;

namespace {

std::mutex g_mutex;
std::ofstream g_out;
std::atomic<int> g_twists{0}, g_results{0};

class TwistListener : public DataReaderListener {
  void on_data_available(DataReader* reader) override {
    geometry_msgs::msg::dds_::TwistStamped_ t;
    SampleInfo info;
    while (reader->take_next_sample(&t, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      const auto& l = t.twist().linear();
      const auto& a = t.twist().angular();
      std::lock_guard<std::mutex> lock(g_mutex);
      g_out << "{\"sec\":" << t.header().stamp().sec() << ",\"nanosec\":" << t.header().stamp().nanosec()
            << ",\"frame_id\":\"" << t.header().frame_id() << "\",\"twist\":[" << l.x() << "," << l.y() << "," << l.z()
            << "," << a.x() << "," << a.y() << "," << a.z() << "]}" << std::endl;
      ++g_twists;
    }
  }
};

class ResultListener : public DataReaderListener {
  void on_data_available(DataReader* reader) override {
    std_msgs::msg::dds_::String_ s;
    SampleInfo info;
    while (reader->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data) {
        std::fprintf(stderr, "peer: command result %s\n", s.data().c_str());
        ++g_results;
      }
  }
};

template <typename PubSub>
Topic* topic(DomainParticipant* p, const std::string& name) {
  TypeSupport type(new PubSub());
  type.register_type(p);
  return p->create_topic(name, type.get_type_name(), TOPIC_QOS_DEFAULT);
}

bool waitFor(double seconds, const std::function<bool()>& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return done();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 7) {
    std::fprintf(stderr, "usage: artvs_fastdds_peer OUT.jsonl PERIOD_MS FX CX CY FRAME.png...\n");
    return 2;
  }
  g_out.open(argv[1]);
  g_out.precision(17);  // doubles back exactly
  const int period_ms = std::atoi(argv[2]);
  const double fx = std::atof(argv[3]), cx = std::atof(argv[4]), cy = std::atof(argv[5]);
  const char* d = std::getenv("ROS_DOMAIN_ID");
  const uint32_t domain = d ? static_cast<uint32_t>(std::atoi(d)) : 0;

  // Loopback only (design/ROS2.md): built-in transports off, one UDPv4 transport on 127.0.0.1, the peers there.
  DomainParticipantQos pq;
  pq.name("artvs_fastdds_peer");
  pq.transport().use_builtin_transports = false;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->interfaceWhiteList.push_back("127.0.0.1");
  udp->maxInitialPeersRange = 40;  // Cyclone's participant indices on this domain (tests/ros2/dds_harness.h)
  pq.transport().user_transports.push_back(udp);
  eprosima::fastrtps::rtps::Locator_t peer;
  eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
  pq.wire_protocol().builtin.initialPeersList.push_back(peer);
  DomainParticipant* p = DomainParticipantFactory::get_instance()->create_participant(domain, pq);
  if (!p) return 1;
  Publisher* pub = p->create_publisher(PUBLISHER_QOS_DEFAULT);
  Subscriber* sub = p->create_subscriber(SUBSCRIBER_QOS_DEFAULT);

  // As ROS 2 Jazzy's defaults: reliable volatile writers (a camera driver's images), reliable readers.
  DataWriterQos wq = DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = VOLATILE_DURABILITY_QOS;
  wq.history().kind = KEEP_LAST_HISTORY_QOS;
  wq.history().depth = 1;
  DataWriter* colour = pub->create_datawriter(topic<msg::Image_PubSubType>(p, "rt/color/image_raw"), wq);
  DataWriter* depth = pub->create_datawriter(topic<msg::Image_PubSubType>(p, "rt/depth/image_raw"), wq);
  DataWriter* info = pub->create_datawriter(topic<msg::CameraInfo_PubSubType>(p, "rt/color/camera_info"), wq);
  DataWriter* command =
      pub->create_datawriter(topic<std_msgs::msg::dds_::String_PubSubType>(p, "rt/artvs_servo_node/command"), wq);
  DataWriter* fast_request = pub->create_datawriter(
      topic<std_srvs::srv::dds_::Trigger_Request_PubSubType>(p, "rq/artvs_servo_node/startRequest"), wq);
  DataReaderQos rq = DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = RELIABLE_RELIABILITY_QOS;
  rq.history().depth = 100;
  TwistListener twist_listener;
  ResultListener result_listener;
  sub->create_datareader(topic<geometry_msgs::msg::dds_::TwistStamped_PubSubType>(p, "rt/artvs_servo_node/cmd_vel"), rq,
                         &twist_listener);
  sub->create_datareader(topic<std_msgs::msg::dds_::String_PubSubType>(p, "rt/artvs_servo_node/command_result"), rq,
                         &result_listener);

  const auto matched = [](DataWriter* w) {
    PublicationMatchedStatus s;
    w->get_publication_matched_status(s);
    return s.current_count > 0;
  };
  // ARTVS_PEER_MATCH_TIMEOUT_S: how long to wait for the node (the security test expects no match at all).
  const char* wait_s = std::getenv("ARTVS_PEER_MATCH_TIMEOUT_S");
  if (!waitFor(wait_s ? std::atof(wait_s) : 30.0,
               [&] { return matched(colour) && matched(depth) && matched(info) && matched(command); })) {
    std::fprintf(stderr, "peer: the servo node's readers were not matched\n");
    return 3;
  }
  if (matched(fast_request) || waitFor(2, [&] { return matched(fast_request); })) {
    std_srvs::srv::dds_::Trigger_Request_ r;  // rmw_fastrtps_cpp's payload: refused by the node
    fast_request->write(&r);
  }
  std_msgs::msg::dds_::String_ start;
  start.data("start");
  if (!waitFor(10, [&] {
        command->write(&start);
        return waitFor(0.5, [] { return g_results > 0; });
      })) {
    std::fprintf(stderr, "peer: no answer on ~/command_result\n");
    return 4;
  }

  for (int i = 6; i < argc; ++i) {
    const cv::Mat image = cv::imread(argv[i], cv::IMREAD_COLOR);
    if (image.empty()) return 5;
    const int sec = 100 + (i - 6);
    msg::Image_ c, z;
    c.header().stamp().sec(sec);
    c.header().frame_id("camera_color_optical_frame");
    c.height(static_cast<uint32_t>(image.rows));
    c.width(static_cast<uint32_t>(image.cols));
    c.encoding("bgr8");
    c.step(static_cast<uint32_t>(image.cols * 3));
    c.data().assign(image.data, image.data + image.total() * 3);
    z.header(c.header());
    z.height(c.height());
    z.width(c.width());
    z.encoding("32FC1");
    z.step(static_cast<uint32_t>(image.cols * 4));
    std::vector<float> metres(image.total(), 0.5f);
    const auto* bytes = reinterpret_cast<const uint8_t*>(metres.data());
    z.data().assign(bytes, bytes + metres.size() * 4);
    msg::CameraInfo_ k;
    k.header(c.header());
    k.height(c.height());
    k.width(c.width());
    k.distortion_model("plumb_bob");
    k.k({fx, 0, cx, 0, fx, cy, 0, 0, 1});
    info->write(&k);
    depth->write(&z);
    colour->write(&c);
    std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
  }
  waitFor(3, [&] { return g_twists >= argc - 6; });
  std::fprintf(stderr, "peer: %d twists received\n", g_twists.load());
  p->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(p);
  return 0;
}
