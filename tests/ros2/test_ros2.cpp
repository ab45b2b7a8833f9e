// ROS 2 over plain DDS: our bytes against the real ROS 2 stack's (../shared/fixtures/ros2) and an independent
// encoder (@foxglove/rosmsg2-serialization under node), and the DDS servo node as a process on loopback: the graph,
// the rmw_cyclonedds service convention, and the fault table's zero twists.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/benchmark/sim_settings.h"
#include "artvs/core/error.h"
#include "artvs/node/node_messages.h"
#include "artvs/node/servo_core.h"
#include "artvs/simulation/scene.h"
#include "cdr.h"
#include "child_process.h"
#include "dds.h"
#include "dds_harness.h"
#include "ros2_args.h"
#include "ros2_convert.h"
#include "ros2_services.h"
#include "test_support.h"
#include "trial_record.h"

namespace artvs {
namespace {

using testing::ChildProcess;
using testing::waitFor;

std::vector<uint8_t> readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

cv::Mat texture(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
  return m;
}

// Bodies equal after the 2-byte encapsulation kind, trailing padding aside (design/ROS2.md).
void expectSameBody(const std::vector<uint8_t>& ours, const std::vector<uint8_t>& theirs, size_t our_skip = 0) {
  ASSERT_GE(ours.size(), 4u + our_skip);
  ASSERT_GE(theirs.size(), 4u);
  EXPECT_EQ(ours[0], theirs[0]);
  EXPECT_EQ(ours[1], theirs[1]);
  std::vector<uint8_t> a(ours.begin() + 4 + static_cast<long>(our_skip), ours.end()),
      b(theirs.begin() + 4, theirs.end());
  while (a.size() > b.size() && a.back() == 0) a.pop_back();
  while (b.size() > a.size() && b.back() == 0) b.pop_back();
  EXPECT_EQ(a, b);
}

TEST(Ros2Cdr, Ros2FixturesDecodeToTheirValuesAndReencodeToTheirBytes) {
  ARTVS_REQUIRE_SHARED(dir, "fixtures/ros2/cases.json");
  const auto root = dir.parent_path();
  const nlohmann::json cases = nlohmann::json::parse(std::ifstream(dir));

  const auto twist_bytes = readBytes(root / "twist_stamped.cdr");
  const auto twist = dds::deserializeAs<ros2::TwistStamped>(twist_bytes, geometry_msgs_msg_dds__TwistStamped__desc);
  ASSERT_TRUE(twist);
  const auto& tc = cases["twist_stamped.cdr"];
  EXPECT_EQ(twist->header.stamp.sec, tc["header"]["stamp"]["sec"].get<int>());
  EXPECT_EQ(twist->header.stamp.nanosec, tc["header"]["stamp"]["nanosec"].get<unsigned>());
  EXPECT_STREQ(twist->header.frame_id, "tool0");
  EXPECT_EQ(twist->twist.linear.y, tc["twist"]["linear"][1].get<double>());
  EXPECT_EQ(twist->twist.angular.z, tc["twist"]["angular"][2].get<double>());
  expectSameBody(dds::serialize(twist.get(), geometry_msgs_msg_dds__TwistStamped__desc), twist_bytes);

  const auto bgr_bytes = readBytes(root / "image_bgr8.cdr");
  const auto bgr = dds::deserializeAs<ros2::Image>(bgr_bytes, sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(bgr);
  const cv::Mat image = node::colourImage(ros2::imageView(bgr));
  ASSERT_EQ(image.size(), cv::Size(5, 3));
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c)  // B 10r+c, G 100+c, R 200-r
      EXPECT_EQ(image.at<cv::Vec3b>(r, c),
                cv::Vec3b(static_cast<uchar>(10 * r + c), static_cast<uchar>(100 + c), static_cast<uchar>(200 - r)));
  expectSameBody(dds::serialize(bgr.get(), sensor_msgs_msg_dds__Image__desc), bgr_bytes);

  const auto f32_bytes = readBytes(root / "image_32fc1.cdr");
  const auto f32 = dds::deserializeAs<ros2::Image>(f32_bytes, sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(f32);
  const cv::Mat depth = node::depthImage(ros2::imageView(f32));
  EXPECT_FLOAT_EQ(depth.at<float>(1, 3), 0.5f + 0.1f + 0.03f);
  EXPECT_TRUE(std::isnan(depth.at<float>(1, 2)));
  expectSameBody(dds::serialize(f32.get(), sensor_msgs_msg_dds__Image__desc), f32_bytes);

  const auto u16_bytes = readBytes(root / "image_16uc1.cdr");
  const auto u16 = dds::deserializeAs<ros2::Image>(u16_bytes, sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(u16);
  EXPECT_EQ(node::depthImage(ros2::imageView(u16)).size(), cv::Size(3, 2));
  expectSameBody(dds::serialize(u16.get(), sensor_msgs_msg_dds__Image__desc), u16_bytes);

  const auto info_bytes = readBytes(root / "camera_info.cdr");
  const auto info = dds::deserializeAs<ros2::CameraInfo>(info_bytes, sensor_msgs_msg_dds__CameraInfo__desc);
  ASSERT_TRUE(info);
  const CameraIntrinsics k = node::intrinsics(ros2::cameraInfo(*info));
  EXPECT_EQ(k.fx, 1200.5);
  EXPECT_EQ(k.cy, 540.75);
  EXPECT_EQ(k.width, 1440);
  EXPECT_EQ(info->d._length, 5u);
  EXPECT_TRUE(info->roi.do_rectify);
  EXPECT_EQ(info->roi.width, 4u);
  expectSameBody(dds::serialize(info.get(), sensor_msgs_msg_dds__CameraInfo__desc), info_bytes);

  const auto string_bytes = readBytes(root / "string_state.cdr");
  const auto state = dds::deserializeAs<ros2::String>(string_bytes, std_msgs_msg_dds__String__desc);
  ASSERT_TRUE(state);
  EXPECT_EQ(std::string(state->data), cases["string_state.cdr"]["data"].get<std::string>());
  expectSameBody(dds::serialize(state.get(), std_msgs_msg_dds__String__desc), string_bytes);

  // Services: our payload is rmw_cyclonedds_cpp's (16-byte request header, then the body the fixture holds).
  std_srvs_srv_dds__Trigger_Request_ req{0x0102030405060708ULL, 42, 0};
  expectSameBody(dds::serialize(&req, std_srvs_srv_dds__Trigger_Request__desc), readBytes(root / "trigger_request.cdr"),
                 16);
  std_srvs_srv_dds__Trigger_Response_ res{1, 2, true, const_cast<char*>("started")};
  expectSameBody(dds::serialize(&res, std_srvs_srv_dds__Trigger_Response__desc),
                 readBytes(root / "trigger_response.cdr"), 16);
}

TEST(Ros2Cdr, MalformedSamplesAreRefused) {
  node::ImageMessage m = node::imageMessage(cv::Mat(4, 6, CV_8UC3, cv::Scalar(1, 2, 3)), {5, "cam"});
  const ros2::Image s = ros2::imageStruct(m);
  std::vector<uint8_t> bytes = dds::serialize(&s, sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(dds::deserializeAs<ros2::Image>(bytes, sensor_msgs_msg_dds__Image__desc));
  for (size_t cut : {size_t{3}, size_t{10}, bytes.size() - 1})  // truncated anywhere
    EXPECT_FALSE(dds::deserialize(bytes.data(), cut, sensor_msgs_msg_dds__Image__desc)) << cut;
  std::vector<uint8_t> absurd = bytes;
  const size_t data_len_at = bytes.size() - 72 - 4;  // the pixel sequence's count precedes its 72 bytes
  absurd[data_len_at + 3] = 0x7f;                    // 2 GB of pixels announced
  EXPECT_FALSE(dds::deserialize(absurd.data(), absurd.size(), sensor_msgs_msg_dds__Image__desc));
  // A TwistStamped's bytes are not a CameraInfo.
  const node::TwistMessage tm{{1, "tool0"}, Twist::Ones()};
  const ros2::TwistStamped t = ros2::twistStruct(tm);
  const auto tb = dds::serialize(&t, geometry_msgs_msg_dds__TwistStamped__desc);
  EXPECT_FALSE(dds::deserialize(tb.data(), tb.size(), sensor_msgs_msg_dds__CameraInfo__desc));
}

TEST(Ros2Args, ParamsFileRemapsAndOverridesAsRos2Does) {
  const auto dir = std::filesystem::temp_directory_path() / ("artvs_args_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.yaml") << "/**:\n  ros__parameters:\n    timeout: 0.25\n    method: orb\n"
                                   "artvs_servo_node:\n  ros__parameters:\n    method: artvs\n"
                                   "    grasp:\n      enabled: true\n    limits.max_linear: 0.05\n"
                                   "    offset: [0.0, 1, 2.5]\n    label: \"12\"\n";
  std::vector<std::string> words = {"prog",
                                    "--ros-args",
                                    "--params-file",
                                    (dir / "a.yaml").string(),
                                    "-p",
                                    "timeout:=0.5",
                                    "-r",
                                    "color/image_raw:=/camera/color",
                                    "-r",
                                    "__ns:=arm"};
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  const ros2::RosArgs a = ros2::parseRosArgs(static_cast<int>(argv.size()), argv.data(), "artvs_servo_node");
  EXPECT_EQ(a.ns, "/arm");
  EXPECT_EQ(a.remaps.at("color/image_raw"), "/camera/color");
  EXPECT_EQ(node::param(a.params, "method", ""), "artvs");           // the node's section over /**
  EXPECT_EQ(node::param(a.params, "timeout", 0.0), 0.5);             // -p over the file
  EXPECT_TRUE(node::param(a.params, "grasp/enabled", false));        // nested map
  EXPECT_EQ(node::param(a.params, "limits/max_linear", 0.0), 0.05);  // dotted name
  EXPECT_EQ(node::numbers(a.params, "offset"), (std::vector<double>{0, 1, 2.5}));
  EXPECT_EQ(node::param(a.params, "label", ""), "12");  // quoted: text
  EXPECT_THROW(node::param(a.params, "method", 1.0), Error);
  testing::useLoopbackDds();  // the participant below stays on loopback
  dds::Participant p("artvs_servo_node", a.ns);
  p.remap("color/image_raw", "/camera/color");
  EXPECT_EQ(p.resolve("color/image_raw"), "/camera/color");
  EXPECT_EQ(p.resolve("depth/image_raw"), "/arm/depth/image_raw");
  EXPECT_EQ(p.resolve("~/cmd_vel"), "/arm/artvs_servo_node/cmd_vel");
  words = {"prog", "--ros-args", "--params-file", (dir / "missing.yaml").string()};
  argv.clear();
  for (auto& w : words) argv.push_back(w.data());
  EXPECT_THROW(ros2::parseRosArgs(static_cast<int>(argv.size()), argv.data(), "n"), Error);
  std::filesystem::remove_all(dir);
}

// The independent encoder, as CI installs it (scripts/install-deps.sh): skipped visibly elsewhere, failed under CI.
std::filesystem::path npmReference() { return std::filesystem::path(ARTVS_SOURCE_DIR) / "tests/ros2/cdr_reference"; }

bool haveNpmReference() {
  return std::filesystem::exists(npmReference() / "node_modules/@foxglove/rosmsg2-serialization") &&
         std::system("command -v node >/dev/null 2>&1") == 0;
}

nlohmann::json npmDecode(const std::string& type, const std::vector<uint8_t>& bytes, const std::string& tmp) {
  {
    std::ofstream f(tmp + ".cdr", std::ios::binary);
    f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
  }
  const std::string cmd = "node " + (npmReference() / "cdr_reference.mjs").string() + " decode " + type + " " + tmp +
                          ".cdr " + tmp + ".json";
  if (std::system(cmd.c_str()) != 0) return nullptr;
  return nlohmann::json::parse(std::ifstream(tmp + ".json"));
}

std::vector<uint8_t> npmEncode(const std::string& type, const nlohmann::json& value, const std::string& tmp) {
  std::ofstream(tmp + ".in.json") << value.dump();
  const std::string cmd = "node " + (npmReference() / "cdr_reference.mjs").string() + " encode " + type + " " + tmp +
                          ".in.json " + tmp + ".out.cdr";
  if (std::system(cmd.c_str()) != 0) return {};
  return readBytes(tmp + ".out.cdr");
}

TEST(Ros2Cdr, IndependentEncoderReadsOurBytesAndWeReadItsBytes) {
  if (!haveNpmReference()) {
    if (test::runningInCi()) FAIL() << "the npm reference encoder is missing under CI=true";
    GTEST_SKIP() << "SKIPPED: tests/ros2/cdr_reference/node_modules missing (scripts/install-deps.sh installs it)";
  }
  const std::string tmp = (std::filesystem::temp_directory_path() / ("artvs_cdr_" + std::to_string(getpid()))).string();
  // Ours -> theirs.
  const node::TwistMessage tm{{1798000000123456789LL, "tool0"},
                              (Twist() << 0.01, -0.02, 0.03, -0.004, 0.005, -0.006).finished()};
  const ros2::TwistStamped t = ros2::twistStruct(tm);
  const nlohmann::json tj =
      npmDecode("geometry_msgs/msg/TwistStamped", dds::serialize(&t, geometry_msgs_msg_dds__TwistStamped__desc), tmp);
  ASSERT_FALSE(tj.is_null());
  EXPECT_EQ(tj["header"]["stamp"]["sec"], 1798000000);
  EXPECT_EQ(tj["header"]["stamp"]["nanosec"], 123456789);
  EXPECT_EQ(tj["header"]["frame_id"], "tool0");
  EXPECT_EQ(tj["twist"]["angular"]["z"].get<double>(), -0.006);
  ros2::CameraInfoStorage info;
  node::CameraInfoMessage cm{{5, "cam"}, 1080, 1440, {1200.5, 0, 720.25, 0, 1201.5, 540.75, 0, 0, 1}};
  ros2::fillCameraInfo(cm, info);
  const nlohmann::json ij =
      npmDecode("sensor_msgs/msg/CameraInfo", dds::serialize(&info.msg, sensor_msgs_msg_dds__CameraInfo__desc), tmp);
  ASSERT_FALSE(ij.is_null());
  EXPECT_EQ(ij["k"][2].get<double>(), 720.25);
  EXPECT_EQ(ij["p"][6].get<double>(), 540.75);
  EXPECT_EQ(ij["distortion_model"], "plumb_bob");
  EXPECT_EQ(ij["d"].size(), 5u);
  // Theirs -> ours.
  const auto bytes = npmEncode("sensor_msgs/msg/Image",
                               {{"header", {{"stamp", {{"sec", 3}, {"nanosec", 4}}}, {"frame_id", "cam"}}},
                                {"height", 1},
                                {"width", 2},
                                {"encoding", "mono8"},
                                {"is_bigendian", 0},
                                {"step", 2},
                                {"data", {7, 9}}},
                               tmp);
  const auto img = dds::deserializeAs<ros2::Image>(bytes, sensor_msgs_msg_dds__Image__desc);
  ASSERT_TRUE(img);
  EXPECT_EQ(ros2::stampOf(img->header.stamp), 3000000004LL);
  EXPECT_EQ(node::colourImage(ros2::imageView(img)).at<cv::Vec3b>(0, 1), cv::Vec3b(9, 9, 9));
}

// Every type we read or write, both ways through the independent codec: our bytes decoded by it and encoded again
// are our bytes (modulo trailing padding), and we read its bytes back to the same sample. Services: the body after
// rmw_cyclonedds_cpp's 16-byte request header.
TEST(Ros2Cdr, EveryTypeRoundTripsThroughTheIndependentCodec) {
  if (!haveNpmReference()) {
    if (test::runningInCi()) FAIL() << "the npm reference encoder is missing under CI=true";
    GTEST_SKIP() << "SKIPPED: tests/ros2/cdr_reference/node_modules missing (scripts/install-deps.sh installs it)";
  }
  const std::string tmp = (std::filesystem::temp_directory_path() / ("artvs_rt_" + std::to_string(getpid()))).string();
  const node::Header h{1798000001000000500LL, "camera_color_optical_frame"};
  const node::ImageMessage image = node::imageMessage(texture(5, 3), h);
  const node::ImageMessage depth = node::imageMessage(cv::Mat(2, 4, CV_32F, cv::Scalar(0.75)), h);
  ros2::CameraInfoStorage info;
  ros2::fillCameraInfo({h, 1080, 1440, {1200.5, 0, 720.25, 0, 1201.5, 540.75, 0, 0, 1}}, info);
  const node::TwistMessage twist_message{h, (Twist() << 0.1, -0.2, 0.3, -0.04, 0.05, -0.06).finished()};
  const ros2::TwistStamped twist = ros2::twistStruct(twist_message);  // points into twist_message
  ros2::String text{const_cast<char*>("{\"state\":\"servoing\",\"mean_px\":1.5}")};
  ros2::Float64 value{-0.7853981633974483};
  geometry_msgs_msg_dds__TransformStamped_ chain[2] = {};
  chain[0].header.frame_id = const_cast<char*>("tool0");
  chain[0].child_frame_id = const_cast<char*>("camera_link");
  chain[0].transform.translation = {0, 0, 0.1};
  chain[0].transform.rotation = {0, 0, 0, 1};
  chain[1].header.frame_id = const_cast<char*>("camera_link");
  chain[1].child_frame_id = const_cast<char*>("camera_color_optical_frame");
  chain[1].transform.rotation = {-0.5, 0.5, -0.5, 0.5};
  ros2::TFMessage tf{{2, 2, chain, false}};
  rmw_dds_common_msg_dds__Gid_ gids[2] = {};
  for (int i = 0; i < 16; ++i)
    gids[0].data[i] = static_cast<uint8_t>(i), gids[1].data[i] = static_cast<uint8_t>(200 + i);
  rmw_dds_common_msg_dds__NodeEntitiesInfo_ node_info{};
  std::strcpy(node_info.node_namespace, "/");
  std::strcpy(node_info.node_name, "artvs_servo_node");
  node_info.reader_gid_seq = {1, 1, &gids[0], false};
  node_info.writer_gid_seq = {2, 2, gids, false};
  rmw_dds_common_msg_dds__ParticipantEntitiesInfo_ graph{};
  graph.gid = gids[1];
  graph.node_entities_info_seq = {1, 1, &node_info, false};
  std_srvs_srv_dds__Trigger_Request_ request{7, 8, 0};
  std_srvs_srv_dds__Trigger_Response_ response{7, 8, true, const_cast<char*>("start: ok")};
  const ros2::Image image_struct = ros2::imageStruct(image), depth_struct = ros2::imageStruct(depth);
  struct Case {
    const char* type;
    const void* sample;
    const dds_topic_descriptor_t* desc;
    size_t header;  // bytes of rmw_cyclonedds_cpp's request header before the body
  };
  const std::vector<Case> cases = {
      {"sensor_msgs/msg/Image", &image_struct, &sensor_msgs_msg_dds__Image__desc, 0},
      {"sensor_msgs/msg/Image", &depth_struct, &sensor_msgs_msg_dds__Image__desc, 0},
      {"sensor_msgs/msg/CameraInfo", &info.msg, &sensor_msgs_msg_dds__CameraInfo__desc, 0},
      {"geometry_msgs/msg/TwistStamped", &twist, &geometry_msgs_msg_dds__TwistStamped__desc, 0},
      {"std_msgs/msg/String", &text, &std_msgs_msg_dds__String__desc, 0},
      {"std_msgs/msg/Float64", &value, &std_msgs_msg_dds__Float64__desc, 0},
      {"tf2_msgs/msg/TFMessage", &tf, &tf2_msgs_msg_dds__TFMessage__desc, 0},
      {"rmw_dds_common/msg/ParticipantEntitiesInfo", &graph, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, 0},
      {"std_srvs/srv/Trigger_Request", &request, &std_srvs_srv_dds__Trigger_Request__desc, 16},
      {"std_srvs/srv/Trigger_Response", &response, &std_srvs_srv_dds__Trigger_Response__desc, 16},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.type);
    const std::vector<uint8_t> ours = dds::serialize(c.sample, *c.desc);
    std::vector<uint8_t> body(ours.begin(), ours.begin() + 4);  // the encapsulation, then the body alone
    body.insert(body.end(), ours.begin() + 4 + static_cast<long>(c.header), ours.end());
    const nlohmann::json decoded = npmDecode(c.type, body, tmp);
    ASSERT_FALSE(decoded.is_null());
    const std::vector<uint8_t> theirs = npmEncode(c.type, decoded, tmp);
    ASSERT_FALSE(theirs.empty());
    expectSameBody(ours, theirs, c.header);
    // Their bytes, read by us (the request header put back), serialise to ours.
    std::vector<uint8_t> with_header(theirs.begin(), theirs.begin() + 4);
    with_header.insert(with_header.end(), ours.begin() + 4, ours.begin() + 4 + static_cast<long>(c.header));
    with_header.insert(with_header.end(), theirs.begin() + 4, theirs.end());
    const std::shared_ptr<void> back = dds::deserialize(with_header.data(), with_header.size(), *c.desc);
    ASSERT_TRUE(back);
    expectSameBody(dds::serialize(back.get(), *c.desc), ours);
  }
}

// --- the DDS servo node as a process -------------------------------------------------------------------------

std::string binary(const std::string& name) { return std::string(ARTVS_BINARY_DIR) + "/bin/" + name; }

struct Received {
  std::mutex m;
  std::vector<node::TwistMessage> twists;
  std::vector<nlohmann::json> states;
  std::vector<std::string> node_names;
  std::vector<std_srvs_srv_dds__Trigger_Response_> replies;
  std::vector<std::string> reply_messages;
};

class Ros2NodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    testing::useLoopbackDds();
    dir_ = std::filesystem::temp_directory_path() / ("artvs_ros2_" + std::to_string(getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    peer_ = std::make_unique<dds::Participant>("artvs_test_peer");
    colour_ = std::make_unique<dds::Writer<ros2::Image>>(*peer_, "rt/color/image_raw", sensor_msgs_msg_dds__Image__desc,
                                                         dds::Profile::Default, 1);
    depth_ = std::make_unique<dds::Writer<ros2::Image>>(*peer_, "rt/depth/image_raw", sensor_msgs_msg_dds__Image__desc,
                                                        dds::Profile::Default, 1);
    info_ = std::make_unique<dds::Writer<ros2::CameraInfo>>(
        *peer_, "rt/color/camera_info", sensor_msgs_msg_dds__CameraInfo__desc, dds::Profile::Default, 1);
    twists_ = std::make_unique<dds::Reader<ros2::TwistStamped>>(
        *peer_, "rt/artvs_servo_node/cmd_vel", geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 10,
        [this](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
          std::lock_guard<std::mutex> l(got_.m);
          got_.twists.push_back(ros2::twistOf(*t));
        });
    states_ = std::make_unique<dds::Reader<ros2::String>>(
        *peer_, "rt/artvs_servo_node/state", std_msgs_msg_dds__String__desc, dds::Profile::Latched, 10,
        [this](std::shared_ptr<const ros2::String> s, const dds_sample_info_t&) {
          std::lock_guard<std::mutex> l(got_.m);
          got_.states.push_back(nlohmann::json::parse(s->data));
        });
    graph_ = std::make_unique<dds::Reader<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>>(
        *peer_, "ros_discovery_info", rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc, dds::Profile::Latched, 1,
        [this](std::shared_ptr<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_> g, const dds_sample_info_t&) {
          std::lock_guard<std::mutex> l(got_.m);
          for (uint32_t i = 0; i < g->node_entities_info_seq._length; ++i) {
            const auto& n = g->node_entities_info_seq._buffer[i];
            if (n.writer_gid_seq._length > 0 && n.reader_gid_seq._length > 0)
              got_.node_names.push_back(std::string(n.node_namespace) + "|" + n.node_name);
          }
        });
  }

  ChildProcess& startServo(const std::vector<std::string>& params) {
    std::vector<std::string> argv = {binary("artvs_ros2_servo_node"), "--ros-args"};
    for (const std::string& p : params) argv.insert(argv.end(), {"-p", p});
    children_.push_back(std::make_unique<ChildProcess>(argv, (dir_ / "servo.log").string()));
    return *children_.back();
  }

  bool waitForState(double timeout_s, const std::function<bool(const nlohmann::json&)>& pred) {
    return waitFor(timeout_s, [&] {
      std::lock_guard<std::mutex> l(got_.m);
      for (const auto& s : got_.states)
        if (pred(s)) return true;
      return false;
    });
  }

  // One frame: colour (given encoding), 32FC1 depth of 0.5 m, camera_info of the image's size, one stamp.
  void publishFrame(node::StampNs stamp, const cv::Mat& colour, const std::string& encoding = "") {
    node::ImageMessage c = node::imageMessage(colour, {stamp, "camera_color_optical_frame"});
    if (!encoding.empty()) c.encoding = encoding;
    node::ImageMessage d = node::imageMessage(cv::Mat(colour.size(), CV_32F, cv::Scalar(0.5)), c.header);
    ros2::CameraInfoStorage info;
    const double f = colour.cols;
    ros2::fillCameraInfo({c.header,
                          static_cast<uint32_t>(colour.rows),
                          static_cast<uint32_t>(colour.cols),
                          {f, 0, colour.cols / 2.0, 0, f, colour.rows / 2.0, 0, 0, 1}},
                         info);
    info_->write(info.msg);
    depth_->write(ros2::imageStruct(d));
    colour_->write(ros2::imageStruct(c));
  }

  void TearDown() override {
    for (auto& c : children_) c->stop();
    if (HasFailure()) std::cerr << "servo log:\n" << std::ifstream(dir_ / "servo.log").rdbuf() << '\n';
  }

  std::filesystem::path dir_;
  Received got_;
  std::unique_ptr<dds::Participant> peer_;
  std::unique_ptr<dds::Writer<ros2::Image>> colour_, depth_;
  std::unique_ptr<dds::Writer<ros2::CameraInfo>> info_;
  std::unique_ptr<dds::Reader<ros2::TwistStamped>> twists_;
  std::unique_ptr<dds::Reader<ros2::String>> states_;
  std::unique_ptr<dds::Reader<rmw_dds_common_msg_dds__ParticipantEntitiesInfo_>> graph_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
};

TEST_F(Ros2NodeTest, NodeIsInTheRosGraphAndAnswersCycloneServiceCalls) {
  startServo({"method:=orb"});
  // ros2 node list: our participant says which node it holds, with its endpoints.
  ASSERT_TRUE(waitFor(20, [&] {
    std::lock_guard<std::mutex> l(got_.m);
    return std::find(got_.node_names.begin(), got_.node_names.end(), "/|artvs_servo_node") != got_.node_names.end();
  })) << "no ros_discovery_info naming /artvs_servo_node";
  dds::Writer<std_srvs_srv_dds__Trigger_Request_> request(
      *peer_, "rq/artvs_servo_node/startRequest", std_srvs_srv_dds__Trigger_Request__desc, dds::Profile::Default, 10);
  dds::Reader<std_srvs_srv_dds__Trigger_Response_> reply(
      *peer_, "rr/artvs_servo_node/startReply", std_srvs_srv_dds__Trigger_Response__desc, dds::Profile::Default, 10,
      [this](std::shared_ptr<const std_srvs_srv_dds__Trigger_Response_> r, const dds_sample_info_t&) {
        std::lock_guard<std::mutex> l(got_.m);
        got_.replies.push_back(*r);
        got_.reply_messages.push_back(r->message);
      });
  ASSERT_TRUE(waitFor(20, [&] { return request.matched() > 0; }));
  std_srvs_srv_dds__Trigger_Request_ req{0xfeedbeef01020304ULL, 77, 0};
  ASSERT_TRUE(waitFor(10, [&] {  // the reply writer may match a moment after the request reader
    request.write(req);
    return waitFor(0.5, [&] {
      std::lock_guard<std::mutex> l(got_.m);
      return !got_.replies.empty();
    });
  }));
  std::lock_guard<std::mutex> l(got_.m);
  EXPECT_EQ(got_.replies[0].guid_, req.guid_);  // echoed: the client keeps only its own replies
  EXPECT_EQ(got_.replies[0].seq_, req.seq_);
  EXPECT_FALSE(got_.replies[0].success);  // no desired image yet
  EXPECT_NE(got_.reply_messages[0].find("start"), std::string::npos);
}

// The ROS 1 node's fault table over DDS (docs/ros.md): each bad frame gives one zero twist, stamped with the frame,
// and the reason on the state topic.
TEST_F(Ros2NodeTest, BadFramesGiveAZeroTwistWithTheReason) {
  const std::string desired = (dir_ / "desired.png").string();
  const cv::Mat image = texture(160, 120);
  cv::imwrite(desired, image);
  startServo({"method:=orb", "desired_image:=" + desired, "autostart:=true", "max_stamp_age:=5.0"});
  ASSERT_TRUE(waitFor(20, [&] { return colour_->matched() > 0 && info_->matched() > 0 && depth_->matched() > 0; }));
  node::StampNs stamp = node::systemNow();
  struct Case {
    std::string fault;  // the state's fault starts with it
    std::function<void(node::StampNs)> publish;
  };
  const auto frame = [&](node::StampNs t, const cv::Mat& colour, const cv::Mat& depth, const std::string& encoding,
                         int info_width) {
    node::ImageMessage c = node::imageMessage(colour, {t, "camera_color_optical_frame"});
    if (!encoding.empty()) c.encoding = encoding;
    const node::ImageMessage d = node::imageMessage(depth, c.header);
    ros2::CameraInfoStorage info;
    ros2::fillCameraInfo({c.header,
                          static_cast<uint32_t>(colour.rows),
                          static_cast<uint32_t>(info_width),
                          {160, 0, 80, 0, 160, 60, 0, 0, 1}},
                         info);
    info_->write(info.msg);
    depth_->write(ros2::imageStruct(d));
    colour_->write(ros2::imageStruct(c));
  };
  const cv::Mat good_depth(120, 160, CV_32F, cv::Scalar(0.5));
  const std::vector<Case> cases = {
      {"bad_image", [&](node::StampNs t) { frame(t, image, good_depth, "yuv422", 160); }},
      {"bad_depth", [&](node::StampNs t) { frame(t, image, cv::Mat(120, 160, CV_8U, cv::Scalar(5)), "", 160); }},
      {"depth_size_mismatch",
       [&](node::StampNs t) { frame(t, image, cv::Mat(60, 80, CV_32F, cv::Scalar(0.5)), "", 160); }},
      {"no_valid_depth",
       [&](node::StampNs t) { frame(t, image, cv::Mat(120, 160, CV_32F, cv::Scalar(std::nan(""))), "", 160); }},
      {"no_valid_depth", [&](node::StampNs t) { frame(t, image, cv::Mat(120, 160, CV_16U, cv::Scalar(0)), "", 160); }},
      {"camera_info_mismatch", [&](node::StampNs t) { frame(t, image, good_depth, "", 320); }},
      {"stale_frame", [&](node::StampNs t) { frame(t - 10000000000LL, image, good_depth, "", 160); }},
  };
  for (const Case& c : cases) {
    size_t seen = 0;
    {
      std::lock_guard<std::mutex> l(got_.m);
      seen = got_.states.size();
    }
    const bool ok = waitFor(10, [&] {
      stamp += 1000000;
      c.publish(stamp);
      return waitFor(0.3, [&] {
        std::lock_guard<std::mutex> l(got_.m);
        for (size_t i = seen; i < got_.states.size(); ++i) {
          const auto& s = got_.states[i];
          if (s.value("fault", "").rfind(c.fault, 0) != 0) continue;
          for (const auto& t : got_.twists)  // the zero twist that goes with the fault, on the same stamp
            if (t.header.stamp_ns == s.value("stamp_ns", -1LL)) return t.twist.isZero(0);
        }
        return false;
      });
    });
    EXPECT_TRUE(ok) << c.fault;
  }
}

// A peer that puts other bytes under the right type name (truncated samples, absurd sequence lengths, another
// type's bytes): Cyclone refuses them before the node sees them; the node lives on and serves the next good frame.
TEST_F(Ros2NodeTest, MalformedSamplesNeverReachOrCrashTheNode) {
  const std::string desired = (dir_ / "desired.png").string();
  const cv::Mat image = texture(160, 120);
  cv::imwrite(desired, image);
  ChildProcess& servo = startServo({"method:=orb", "desired_image:=" + desired, "autostart:=true"});
  ASSERT_TRUE(waitFor(20, [&] { return colour_->matched() > 0; }));
  // An Image's bytes after the header: sec, nanosec, frame_id (count, text), height, width, encoding, ...
  const std::string truncated = "0100000002000000";                        // a header cut after the stamp
  const std::string absurd_frame_id = "0100000002000000ffffff7f61626300";  // a 2 GB frame_id
  const std::string absurd_pixels =  // a whole header, sizes, "bgr8", then 0x7fffffff pixels announced
      "01000000020000000200000061000000"
      "02000000020000000500000062677238"
      "00000000"
      "00000000"
      "06000000"
      "ffffff7f010203040506";
  const std::string twist_bytes = "0000000000000000";  // another type's bytes (too short for an Image)
  ChildProcess junk({binary("artvs_dds_junk_peer"), "image", truncated, absurd_frame_id, absurd_pixels, twist_bytes},
                    (dir_ / "junk.log").string());
  ChildProcess junk_info({binary("artvs_dds_junk_peer"), "info", truncated, absurd_frame_id},
                         (dir_ / "junk_info.log").string());
  EXPECT_EQ(junk.wait(60), 0);
  EXPECT_EQ(junk_info.wait(60), 0);
  EXPECT_TRUE(servo.running());
  {
    std::lock_guard<std::mutex> l(got_.m);
    EXPECT_TRUE(got_.twists.empty()) << "a malformed sample reached the node";
  }
  // Still serving: a good frame gets a command.
  node::StampNs stamp = node::systemNow();
  EXPECT_TRUE(waitFor(10, [&] {
    publishFrame(stamp += 1000000, image);
    return waitFor(0.3, [&] {
      std::lock_guard<std::mutex> l(got_.m);
      return !got_.twists.empty();
    });
  }));
}

// The watchdog over DDS: a running node whose camera stops sends one zero twist within its timeout, saying why.
TEST_F(Ros2NodeTest, WatchdogZeroesTheTwistWhenTheCameraStops) {
  const std::string desired = (dir_ / "desired.png").string();
  cv::Mat image = texture(160, 120);
  cv::imwrite(desired, image);
  cv::Mat shifted;
  const cv::Mat shift = (cv::Mat_<double>(2, 3) << 1, 0, 3, 0, 1, 2);
  cv::warpAffine(image, shifted, shift, image.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  startServo({"method:=orb", "desired_image:=" + desired, "autostart:=true", "timeout:=0.5"});
  ASSERT_TRUE(waitFor(20, [&] { return colour_->matched() > 0 && info_->matched() > 0 && depth_->matched() > 0; }));
  node::StampNs stamp = node::systemNow();
  ASSERT_TRUE(waitFor(10, [&] {  // frames until the run is servoing
    publishFrame(stamp += 50000000, shifted);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard<std::mutex> l(got_.m);
    for (const auto& s : got_.states)
      if (s.value("state", "") == "servoing") return true;
    return false;
  }));
  const double stopped = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  std::vector<double> fault_wall;
  ASSERT_TRUE(waitFor(3, [&] {
    std::lock_guard<std::mutex> l(got_.m);
    for (const auto& s : got_.states)
      if (s.value("fault", "") == "no_fresh_frame") return true;
    return false;
  }));
  const double seen = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  EXPECT_LT(seen - stopped, 0.5 + 0.5 / 5 + 0.3);  // the timeout, one watchdog period, and delivery
  std::lock_guard<std::mutex> l(got_.m);
  EXPECT_TRUE(got_.twists.back().twist.isZero(0));
}

// --- the DDS sim camera node and the DDS servo node in lock-step ----------------------------------------------

// (a) Lock-step over DDS ends like `artvs sim` on the same pose and clock, as tests/ros/test_ros_nodes.cpp's
// LockStep*EndsLikeArtvsSim do over ROS 1, at the benchmark's full size: the alignment roll applied instantly as the
// simulator does, no ramp-in and the simulator's per-component clip as the only limit; the desired image comes
// without depth, so both sides name the alignment without the rectification. A full-size frame (4.7 MB colour,
// 6.2 MB depth) is one burst of fragments that overflows a socket buffer of the kernel's default; best-effort image
// readers would lose nearly every frame, so the servo node's readers are reliable here (~image_reliability) and
// take the lost fragments again from the camera's reliable writers.
void expectLockStepEndsLikeArtvsSim(const std::string& method, int index) {
  testing::useLoopbackDds();
  const auto dir = std::filesystem::temp_directory_path() /
                   ("artvs_ros2_lockstep_" + method + std::to_string(index) + "_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string result = (dir / "result.json").string();
  std::filesystem::remove(result);
  std::vector<std::string> servo_argv = {binary("artvs_ros2_servo_node"), "--ros-args"};
  const std::vector<std::string> servo_params = {"autostart:=true",
                                                 "method:=" + method,
                                                 "index:=" + std::to_string(index),
                                                 "external_alignment:=true",
                                                 "limits/ramp_in_s:=0",
                                                 "limits/max_linear:=1.0",
                                                 "limits/max_angular:=1.0",
                                                 "alignment:=fine-1024-rescored",
                                                 "image_reliability:=reliable"};
  for (const std::string& p : servo_params) servo_argv.insert(servo_argv.end(), {"-p", p});
  // The servo node's ~/cmd_vel, ~/alignment_roll and ~/state are the camera's cmd_vel, alignment_roll, servo_state.
  const std::vector<std::string> sim_argv = {binary("artvs_ros2_sim_camera_node"),
                                             "--ros-args",
                                             "-p",
                                             "index:=" + std::to_string(index),
                                             "-p",
                                             "instant_alignment:=true",
                                             "-p",
                                             "result:=" + result,
                                             "-r",
                                             "cmd_vel:=/artvs_servo_node/cmd_vel",
                                             "-r",
                                             "alignment_roll:=/artvs_servo_node/alignment_roll",
                                             "-r",
                                             "servo_state:=/artvs_servo_node/state"};
  int rc = -1;
  {
    ChildProcess servo(servo_argv, (dir / "servo.log").string());
    ChildProcess sim(sim_argv, (dir / "sim.log").string());
    rc = sim.wait(600);
    servo.stop();
    sim.stop();
  }
  const auto logs = [&] {
    std::stringstream s;
    s << "servo log:\n"
      << std::ifstream(dir / "servo.log").rdbuf() << "\nsim log:\n"
      << std::ifstream(dir / "sim.log").rdbuf();
    return s.str();
  };
  ASSERT_EQ(rc, 0) << "sim camera node did not end well in time; logs in " << dir << "\n" << logs();
  std::ifstream f(result);
  ASSERT_TRUE(f) << "no result record in " << dir << "\n" << logs();
  const nlohmann::json got = nlohmann::json::parse(f);
  SimRunConfig config =
      simRunConfigFrom({{"method", method}, {"index", std::to_string(index)}, {"alignment", "fine-1024-rescored"}});
  const TrialResult expected = SimTrials(config).run(index);
  SCOPED_TRACE(method + " pose " + std::to_string(index) + ": " + got.dump());
  std::printf("lock-step over DDS, %s pose %d: %d iterations, %.4f cm (artvs sim: %d, %.4f cm), %.1f s\n",
              method.c_str(), index, got["iterations"].get<int>(), got["et_cm"].get<double>(), expected.iterations,
              expected.et_cm, got["wall_s"].get<double>());
  testing::expectEndsLike(got, expected);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

TEST(Ros2Slow, LockStepOrbOverDdsEndsLikeArtvsSim) {
  expectLockStepEndsLikeArtvsSim("orb", 0);
  expectLockStepEndsLikeArtvsSim("orb", 5);
}

TEST(Ros2Slow, LockStepBuiltinArtvsOverDdsEndsLikeArtvsSim) {
  expectLockStepEndsLikeArtvsSim("artvs", 0);
  expectLockStepEndsLikeArtvsSim("artvs", 5);
}

// Free-running over DDS, as tests/ros/test_ros_nodes.cpp's FreeRunningOrbConverges over ROS 1: frames at 15 Hz on
// the wall clock, twists executed from their arrival, the default limits and ramp-in; poses whose goal needs a roll
// of 270 (pose 0) and 90 deg (100), at half size. The MoveIt Servo output runs beside it on the servo node's twists:
// while servoing its stream keeps its rate with fresh stamps, whatever the servo node's own rate.
TEST(Ros2Slow, FreeRunningOrbConvergesAndTheMoveitStreamKeepsItsRate) {
  testing::useLoopbackDds();
  dds::Participant peer("artvs_test_robot");
  std::mutex m;
  std::vector<std::pair<double, node::StampNs>> stream;  // receive time (steady s), stamp age (ns)
  dds::Reader<ros2::TwistStamped> moveit(
      peer, "rt/servo_node/delta_twist_cmds", geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 100,
      [&](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        std::lock_guard<std::mutex> l(m);
        if (!ros2::twistOf(*t).twist.isZero(0))
          stream.push_back({now, node::systemNow() - ros2::stampOf(t->header.stamp)});
      });
  for (const int index : {0, 100}) {
    const std::string i = std::to_string(index);
    const auto dir = std::filesystem::temp_directory_path() / ("artvs_ros2_free_" + i + "_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    const std::string result = (dir / "result.json").string();
    {
      ChildProcess servo({binary("artvs_ros2_servo_node"), "--ros-args", "-p", "method:=orb", "-p", "index:=" + i, "-p",
                          "autostart:=true", "-p", "image_reliability:=reliable"},
                         (dir / "servo.log").string());
      ChildProcess relay(
          {binary("artvs_ros2_moveit_servo_output"), "--ros-args", "-r", "cmd_vel:=/artvs_servo_node/cmd_vel", "-p",
           "camera_to_tool:=[0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 1.0]"},
          (dir / "relay.log").string());
      ChildProcess sim(
          {binary("artvs_ros2_sim_camera_node"), "--ros-args", "-p", "index:=" + i, "-p", "mode:=free", "-p",
           "rate:=15", "-p", "scale:=0.5", "-p", "result:=" + result, "-r", "cmd_vel:=/artvs_servo_node/cmd_vel", "-r",
           "alignment_roll:=/artvs_servo_node/alignment_roll", "-r", "servo_state:=/artvs_servo_node/state"},
          (dir / "sim.log").string());
      EXPECT_EQ(sim.wait(600), 0) << "logs in " << dir;
    }
    std::ifstream f(result);
    ASSERT_TRUE(f) << "no result record in " << dir;
    const nlohmann::json got = nlohmann::json::parse(f);
    SCOPED_TRACE("pose " + i + ": " + got.dump());
    std::printf("free-running over DDS, ORB pose %d: %s, %d iterations, %.3f cm, %.3f deg, %.0f s\n", index,
                got["stop_reason"].get<std::string>().c_str(), got["iterations"].get<int>(), got["et_cm"].get<double>(),
                got["er_deg"].get<double>(), got["wall_s"].get<double>());
    EXPECT_TRUE(got["converged"].get<bool>());
    EXPECT_LT(got["et_cm"].get<double>(), 1.0);
    EXPECT_LT(got["er_deg"].get<double>(), 1.0);
    if (!HasFailure()) std::filesystem::remove_all(dir);
  }
  // The stream while servoing: in each second with commands, close to the relay's 100 Hz, stamps a few ms old.
  std::lock_guard<std::mutex> l(m);
  ASSERT_GT(stream.size(), 200u);
  std::map<long, int> per_second;
  std::vector<double> ages;
  for (const auto& [t, age] : stream) {
    ++per_second[static_cast<long>(t)];
    ages.push_back(static_cast<double>(age) * 1e-6);
  }
  std::vector<double> rates;
  for (auto it = std::next(per_second.begin()); it != per_second.end() && std::next(it) != per_second.end(); ++it)
    rates.push_back(it->second);  // whole seconds only (the first and the last are partial)
  std::sort(rates.begin(), rates.end());
  std::sort(ages.begin(), ages.end());
  const double median_rate = rates[rates.size() / 2], p90_age = ages[ages.size() * 9 / 10];
  std::printf("MoveIt Servo stream while servoing: median %.0f twists/s over %zu s, stamp age p90 %.2f ms\n",
              median_rate, rates.size(), p90_age);
  EXPECT_GE(median_rate, 80);
  EXPECT_LT(p90_age, 20);
}

}  // namespace
}  // namespace artvs
