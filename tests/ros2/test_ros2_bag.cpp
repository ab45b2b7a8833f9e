// rosbag2 replay (issue 41 item 5, test g): recordings written by independent writers (@mcap/core under node for
// MCAP, Python's sqlite3 module for .db3) read back by ros2/src/rosbag2_reader.h, and `artvs_ros2_servo_node --bag`
// giving bit for bit the twists that feeding the same CDR messages to node::ServoCore gives in this process.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"
#include "artvs/node/bag_replay.h"
#include "artvs/node/servo_core.h"
#include "cdr.h"
#include "child_process.h"
#include "dds.h"
#include "dds_harness.h"
#include "ros2_args.h"
#include "ros2_convert.h"
#include "rosbag2_reader.h"
#include "test_support.h"

namespace artvs {
namespace {

const std::filesystem::path kSource = ARTVS_SOURCE_DIR;
const std::filesystem::path kReference = kSource / "tests/ros2/cdr_reference";

std::string hex(const std::vector<uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) s += {digits[b >> 4], digits[b & 15]};
  return s;
}

std::vector<uint8_t> readBytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void writeBytes(const std::filesystem::path& p, const std::vector<uint8_t>& bytes) {
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// The exit status of a shell command: -1 when it did not exit (a signal: a crash).
int run(const std::string& command) {
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string shellQuoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// The independent writers: skipped visibly where node (with @mcap/core) or python3 is missing, failed under CI.
bool haveWriters(std::string& why) {
  if (!std::filesystem::exists(kReference / "node_modules/@mcap/core") || run("command -v node >/dev/null 2>&1") != 0)
    why = "node or tests/ros2/cdr_reference/node_modules/@mcap/core missing (scripts/install-deps.sh installs them)";
  else if (run("python3 -c 'import sqlite3' >/dev/null 2>&1") != 0) why = "python3 with its sqlite3 module missing";
  return why.empty();
}
#define ARTVS_REQUIRE_WRITERS()                                   \
  do {                                                            \
    std::string why;                                              \
    if (!haveWriters(why)) {                                      \
      if (test::runningInCi()) FAIL() << why << " under CI=true"; \
      GTEST_SKIP() << "SKIPPED: " << why;                         \
    }                                                             \
  } while (0)

struct Recorded {
  std::string topic, type;
  int64_t log_time;
  std::vector<uint8_t> cdr;
};

class Ros2Bag : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("artvs_ros2_bag_" + std::to_string(getpid()) + "_" +
                                                     ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  // The messages as {topic, type, log_time, cdr_hex}, the writers' input.
  std::filesystem::path writeList(const std::vector<Recorded>& messages) {
    nlohmann::json list = nlohmann::json::array();
    for (const Recorded& m : messages)
      list.push_back(
          {{"topic", m.topic}, {"type", m.type}, {"log_time", std::to_string(m.log_time)}, {"cdr_hex", hex(m.cdr)}});
    const auto path = dir_ / "messages.json";
    std::ofstream(path) << list.dump();
    return path;
  }
  std::filesystem::path writeMcap(const std::filesystem::path& list, const std::string& mode) {
    const auto out = dir_ / ("bag_" + mode + ".mcap");
    const int rc = run("node " + shellQuoted(kReference / "write_mcap.mjs") + " " + shellQuoted(list) + " " +
                       shellQuoted(out) + " " + mode);
    if (rc == 3) return {};  // the lz4 / zstd command is missing
    EXPECT_EQ(rc, 0) << "write_mcap.mjs " << mode;
    return out;
  }
  std::filesystem::path writeDb3(const std::filesystem::path& list, bool folder = false) {
    const auto out = dir_ / "bag.db3";
    std::string cmd = "python3 " + shellQuoted(kSource / "tests/ros2/write_db3.py") + " " + shellQuoted(list) + " ";
    cmd += folder ? "bag.db3 --folder " + shellQuoted(dir_ / "rosbag2_folder") : shellQuoted(out);
    EXPECT_EQ(run(cmd), 0) << cmd;
    return folder ? dir_ / "rosbag2_folder" : out;
  }

  std::filesystem::path dir_;
};

// Texture shifted by `dx` pixels: what a camera sees when it moves sideways over a poster.
cv::Mat shifted(const cv::Mat& base, double dx) {
  cv::Mat out;
  const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, dx, 0, 1, 0.5 * dx);
  cv::warpAffine(base, out, m, base.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
  return out;
}

cv::Mat poster(int w, int h) {
  cv::Mat noise(h / 8, w / 8, CV_8UC3);
  cv::RNG rng(41);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat m;
  cv::resize(noise, m, cv::Size(w, h), 0, 0, cv::INTER_CUBIC);
  cv::Mat fine(h, w, CV_8UC3);
  rng.fill(fine, cv::RNG::UNIFORM, 0, 60);
  return m + fine;
}

TEST_F(Ros2Bag, ReaderGivesEveryWritersMessagesInLogTimeOrder) {
  ARTVS_REQUIRE_WRITERS();
  // Out of log-time order in the file, two topics, one type each, equal times keeping their file order.
  const std::vector<Recorded> in = {{"/b", "std_msgs/msg/String", 30, {0, 1, 0, 0, 2, 0, 0, 0, 'x', 0}},
                                    {"/a", "std_msgs/msg/Float64", 10, {0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0xf0, 0x3f}},
                                    {"/a", "std_msgs/msg/Float64", 30, {0, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x40}},
                                    {"/b", "std_msgs/msg/String", 20, {0, 1, 0, 0, 1, 0, 0, 0, 0}}};
  const auto list = writeList(in);
  std::vector<std::filesystem::path> bags = {writeMcap(list, "chunked"),
                                             writeMcap(list, "unchunked"),
                                             writeMcap(list, "lz4"),
                                             writeMcap(list, "zstd"),
                                             writeDb3(list),
                                             writeDb3(list, true)};
  for (const auto& bag : bags) {
    if (bag.empty()) {
      std::cout << "[ NOTE ] the lz4 or zstd command is missing: that MCAP compression is not checked\n";
      continue;
    }
    SCOPED_TRACE(bag.string());
    const std::vector<ros2::BagMessage> got = ros2::readBag(bag);
    ASSERT_EQ(got.size(), 4u);
    const int order[4] = {1, 3, 0, 2};
    for (int i = 0; i < 4; ++i) {
      const Recorded& want = in[static_cast<size_t>(order[i])];
      EXPECT_EQ(got[static_cast<size_t>(i)].topic, want.topic);
      EXPECT_EQ(got[static_cast<size_t>(i)].type, want.type);
      EXPECT_EQ(got[static_cast<size_t>(i)].encoding, "cdr");
      EXPECT_EQ(got[static_cast<size_t>(i)].log_time_ns, want.log_time);
      EXPECT_EQ(got[static_cast<size_t>(i)].data, want.cdr);
    }
  }
}

TEST_F(Ros2Bag, ReplayGivesBitForBitTheTwistsOfServoCore) {
  ARTVS_REQUIRE_WRITERS();
  const cv::Mat desired = poster(160, 120);
  const auto desired_path = dir_ / "desired.png";
  ASSERT_TRUE(cv::imwrite(desired_path.string(), desired));
  // Frames: colour shifted a few pixels more each step, 32FC1 depth of 0.5 m, camera info; one stamp per frame,
  // recorded info, depth, colour; the desired image on its topic first (the replay's `--desired`), overridden by
  // the file. A frame with a missing part (stamp 3) is dropped once a later one completes.
  std::vector<Recorded> messages;
  const std::string image_type = "sensor_msgs/msg/Image", info_type = "sensor_msgs/msg/CameraInfo";
  {
    node::ImageMessage d = node::imageMessage(desired, {1, "camera_color_optical_frame"});
    const ros2::Image s = ros2::imageStruct(d);
    messages.push_back({"/desired/image", image_type, 1, dds::serialize(&s, sensor_msgs_msg_dds__Image__desc)});
  }
  for (int k = 1; k <= 6; ++k) {
    const node::StampNs stamp = 1700000000000000000LL + k * 33000000LL;
    const node::Header header{stamp, "camera_color_optical_frame"};
    const node::ImageMessage c = node::imageMessage(shifted(desired, 1.5 * k), header);
    const node::ImageMessage d = node::imageMessage(cv::Mat(desired.size(), CV_32F, cv::Scalar(0.5)), header);
    ros2::CameraInfoStorage info;
    ros2::fillCameraInfo({header, 120, 160, {160, 0, 80, 0, 160, 60, 0, 0, 1}}, info);
    const ros2::Image cs = ros2::imageStruct(c), ds = ros2::imageStruct(d);
    const int64_t t = stamp + 1000;  // received a moment after its stamp
    messages.push_back(
        {"/color/camera_info", info_type, t, dds::serialize(&info.msg, sensor_msgs_msg_dds__CameraInfo__desc)});
    if (k != 3)
      messages.push_back(
          {"/depth/image_raw", image_type, t + 1, dds::serialize(&ds, sensor_msgs_msg_dds__Image__desc)});
    messages.push_back({"/color/image_raw", image_type, t + 2, dds::serialize(&cs, sensor_msgs_msg_dds__Image__desc)});
    messages.push_back({"/other/topic", "std_msgs/msg/String", t + 3, {0, 1, 0, 0, 1, 0, 0, 0, 0}});
  }
  const std::vector<std::string> params = {"method:=orb", "desired_image:=" + desired_path.string(), "autostart:=true",
                                           "limits/ramp_in_s:=0"};

  // Expected: the same CDR bytes decoded here and fed to a ServoCore in this process.
  std::vector<std::string> argv_storage = {"test", "--ros-args"};
  for (const std::string& p : params) argv_storage.insert(argv_storage.end(), {"-p", p});
  std::vector<char*> argv;
  for (std::string& s : argv_storage) argv.push_back(s.data());
  const ros2::RosArgs args = ros2::parseRosArgs(static_cast<int>(argv.size()), argv.data(), "artvs_servo_node");
  std::vector<nlohmann::json> expected;
  {
    node::ServoCore core(args.params);
    std::map<node::StampNs, std::shared_ptr<const ros2::Image>> colour, depth;
    std::map<node::StampNs, std::shared_ptr<const ros2::CameraInfo>> info;
    for (const Recorded& m : messages) {
      if (m.topic == "/desired/image") {
        core.setDesired(ros2::imageView(dds::deserializeAs<ros2::Image>(m.cdr, sensor_msgs_msg_dds__Image__desc)));
        continue;
      }
      node::StampNs stamp = 0;
      if (m.topic == "/color/image_raw" || m.topic == "/depth/image_raw") {
        auto image = dds::deserializeAs<ros2::Image>(m.cdr, sensor_msgs_msg_dds__Image__desc);
        ASSERT_TRUE(image);
        stamp = ros2::stampOf(image->header.stamp);
        (m.topic == "/color/image_raw" ? colour : depth)[stamp] = image;
      } else if (m.topic == "/color/camera_info") {
        auto i = dds::deserializeAs<ros2::CameraInfo>(m.cdr, sensor_msgs_msg_dds__CameraInfo__desc);
        ASSERT_TRUE(i);
        stamp = ros2::stampOf(i->header.stamp);
        info[stamp] = i;
      } else {
        continue;
      }
      if (!colour.count(stamp) || !depth.count(stamp) || !info.count(stamp)) continue;
      const node::FrameResult r =
          core.process(ros2::imageView(colour[stamp]), ros2::imageView(depth[stamp]), ros2::cameraInfo(*info[stamp]));
      if (r.twist) expected.push_back(nlohmann::json::parse(node::twistJsonLine(*r.twist)));
    }
  }
  ASSERT_EQ(expected.size(), 5u) << "one twist per complete frame";
  bool moving = false;
  for (const auto& e : expected)
    for (const auto& v : e["twist"]) moving |= v.get<double>() != 0;
  EXPECT_TRUE(moving) << "the shifted frames should give non-zero twists";

  const auto list = writeList(messages);
  const std::vector<std::filesystem::path> bags = {writeMcap(list, "chunked"), writeMcap(list, "zstd"),
                                                   writeMcap(list, "lz4"), writeDb3(list), writeDb3(list, true)};
  int replayed = 0;
  for (const auto& bag : bags) {
    if (bag.empty()) continue;
    SCOPED_TRACE(bag.string());
    const auto out = dir_ / (bag.filename().string() + ".jsonl");
    std::string cmd = shellQuoted(std::string(ARTVS_BINARY_DIR) + "/bin/artvs_ros2_servo_node") + " --bag " +
                      shellQuoted(bag) + " --out " + shellQuoted(out) + " --ros-args";
    for (const std::string& p : params) cmd += " -p " + shellQuoted(p);
    ASSERT_EQ(run(cmd + " 2>" + shellQuoted(dir_ / "replay.log")), 0) << std::ifstream(dir_ / "replay.log").rdbuf();
    std::ifstream f(out);
    std::vector<nlohmann::json> got;
    for (std::string line; std::getline(f, line);) got.push_back(nlohmann::json::parse(line));
    ASSERT_EQ(got.size(), expected.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i]["stamp_ns"], expected[i]["stamp_ns"]);
      for (size_t j = 0; j < 6; ++j)  // bitwise: the JSON numbers print every double exactly
        EXPECT_EQ(std::bit_cast<uint64_t>(got[i]["twist"][j].get<double>()),
                  std::bit_cast<uint64_t>(expected[i]["twist"][j].get<double>()))
            << "twist " << i << " component " << j;
    }
    ++replayed;
  }
  EXPECT_GE(replayed, 3);
}

TEST_F(Ros2Bag, CorruptRecordingsGiveAClearErrorAndANonZeroExit) {
  ARTVS_REQUIRE_WRITERS();
  std::vector<Recorded> in;
  for (int k = 0; k < 20; ++k)
    in.push_back(
        {"/color/image_raw", "sensor_msgs/msg/Image", 100 + k, std::vector<uint8_t>(5000, static_cast<uint8_t>(k))});
  const auto list = writeList(in);
  const auto mcap = writeMcap(list, "chunked"), db3 = writeDb3(list);
  const auto mcap_bytes = readBytes(mcap), db3_bytes = readBytes(db3);
  ASSERT_GT(mcap_bytes.size(), 100000u);

  struct Case {
    std::string name;
    std::vector<uint8_t> bytes;
    std::string message;
  };
  std::vector<Case> cases;
  cases.push_back({"half.mcap",
                   {mcap_bytes.begin(), mcap_bytes.begin() + static_cast<long>(mcap_bytes.size() / 2)},
                   "truncated MCAP file"});
  auto flipped = mcap_bytes;
  flipped[flipped.size() / 3] ^= 0x5a;  // inside a chunk's records: its CRC no longer matches
  cases.push_back({"flipped.mcap", flipped, "CRC"});
  auto bad_length = mcap_bytes;
  for (int i = 0; i < 8; ++i) bad_length[8 + 1 + static_cast<size_t>(i)] = 0xff;  // the Header's length
  cases.push_back({"length.mcap", bad_length, "truncated record"});
  cases.push_back({"head.mcap", {mcap_bytes.begin(), mcap_bytes.begin() + 12}, "truncated MCAP file"});
  cases.push_back({"half.db3",
                   {db3_bytes.begin(), db3_bytes.begin() + static_cast<long>(db3_bytes.size() / 2)},
                   "rosbag2 sqlite3 file"});
  auto zeroed = db3_bytes;
  std::fill(zeroed.begin() + 100, zeroed.begin() + std::min<long>(static_cast<long>(zeroed.size()), 20000), 0);
  cases.push_back({"zeroed.db3", zeroed, "rosbag2 sqlite3 file"});
  cases.push_back({"garbage.bag", std::vector<uint8_t>(64, 'x'), "neither a rosbag2 sqlite3"});
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const auto path = dir_ / c.name;
    writeBytes(path, c.bytes);
    test::expectErrorMentioning([&] { ros2::readBag(path); }, c.message);
    const auto log = dir_ / (c.name + ".log");
    const int rc = run(shellQuoted(std::string(ARTVS_BINARY_DIR) + "/bin/artvs_ros2_servo_node") + " --bag " +
                       shellQuoted(path) + " --out " + shellQuoted(dir_ / "out.jsonl") + " 2>" + shellQuoted(log));
    EXPECT_EQ(rc, 1) << "a clean failure, not a crash (-1) or success";
    std::stringstream text;
    text << std::ifstream(log).rdbuf();
    EXPECT_NE(text.str().find(c.message), std::string::npos) << text.str();
  }
  test::expectErrorMentioning([&] { ros2::readBag(dir_ / "missing.mcap"); }, "cannot read bag");
  // A valid recording whose colour message is not an Image: the replay names the message.
  const std::vector<Recorded> wrong = {{"/color/image_raw", "sensor_msgs/msg/Image", 5, {0, 1, 0, 0, 1, 2}}};
  const auto wrong_bag = writeMcap(writeList(wrong), "chunked");
  const auto log = dir_ / "wrong.log";
  EXPECT_EQ(run(shellQuoted(std::string(ARTVS_BINARY_DIR) + "/bin/artvs_ros2_servo_node") + " --bag " +
                shellQuoted(wrong_bag) + " --out " + shellQuoted(dir_ / "out.jsonl") + " --ros-args -p method:=orb 2>" +
                shellQuoted(log)),
            1);
  std::stringstream text;
  text << std::ifstream(log).rdbuf();
  EXPECT_NE(text.str().find("not a valid sensor_msgs/msg/Image"), std::string::npos) << text.str();
}

// (g) A lock-step run over DDS, recorded off the wire (every colour, depth, camera_info and desired sample as the
// servo node received it, and the twists it sent), written by both independent writers, replays to the twists of the
// live run, bit for bit: the recording carries all that the node computed from.
TEST_F(Ros2Bag, RecordedLockStepRunReplaysToTheLiveTwists) {
  ARTVS_REQUIRE_WRITERS();
  testing::useLoopbackDds();
  dds::Participant recorder("artvs_test_recorder");
  std::mutex m;
  std::vector<Recorded> recorded;
  std::vector<std::string> live;
  const auto record = [&](const char* topic, const char* type, const void* sample, const dds_topic_descriptor_t& d) {
    std::lock_guard<std::mutex> l(m);
    recorded.push_back({topic, type, node::systemNow(), dds::serialize(sample, d)});
  };
  using ros2::CameraInfo;
  using ros2::Image;
  dds::Reader<Image> colour(recorder, "rt/color/image_raw", sensor_msgs_msg_dds__Image__desc, dds::Profile::Default, 50,
                            [&](std::shared_ptr<const Image> s, const dds_sample_info_t&) {
                              record("/color/image_raw", "sensor_msgs/msg/Image", s.get(),
                                     sensor_msgs_msg_dds__Image__desc);
                            });
  dds::Reader<Image> depth(recorder, "rt/depth/image_raw", sensor_msgs_msg_dds__Image__desc, dds::Profile::Default, 50,
                           [&](std::shared_ptr<const Image> s, const dds_sample_info_t&) {
                             record("/depth/image_raw", "sensor_msgs/msg/Image", s.get(),
                                    sensor_msgs_msg_dds__Image__desc);
                           });
  dds::Reader<CameraInfo> info(
      recorder, "rt/color/camera_info", sensor_msgs_msg_dds__CameraInfo__desc, dds::Profile::Default, 50,
      [&](std::shared_ptr<const CameraInfo> s, const dds_sample_info_t&) {
        record("/color/camera_info", "sensor_msgs/msg/CameraInfo", s.get(), sensor_msgs_msg_dds__CameraInfo__desc);
      });
  dds::Reader<Image> desired(recorder, "rt/desired/image", sensor_msgs_msg_dds__Image__desc, dds::Profile::Latched, 1,
                             [&](std::shared_ptr<const Image> s, const dds_sample_info_t&) {
                               record("/desired/image", "sensor_msgs/msg/Image", s.get(),
                                      sensor_msgs_msg_dds__Image__desc);
                             });
  dds::Reader<ros2::TwistStamped> twists(recorder, "rt/artvs_servo_node/cmd_vel",
                                         geometry_msgs_msg_dds__TwistStamped__desc, dds::Profile::Default, 50,
                                         [&](std::shared_ptr<const ros2::TwistStamped> t, const dds_sample_info_t&) {
                                           std::lock_guard<std::mutex> l(m);
                                           live.push_back(node::twistJsonLine(ros2::twistOf(*t)));
                                         });
  const std::string bin = std::string(ARTVS_BINARY_DIR) + "/bin/";
  {
    testing::ChildProcess servo({bin + "artvs_ros2_servo_node", "--ros-args", "-p", "method:=orb", "-p", "index:=5",
                                 "-p", "autostart:=true", "-p", "image_reliability:=reliable"},
                                (dir_ / "servo.log").string());
    testing::ChildProcess sim(
        {bin + "artvs_ros2_sim_camera_node", "--ros-args", "-p", "index:=5", "-p", "scale:=0.25", "-p", "judge:=false",
         "-p", "max_frames:=12", "-r", "cmd_vel:=/artvs_servo_node/cmd_vel", "-r",
         "alignment_roll:=/artvs_servo_node/alignment_roll", "-r", "servo_state:=/artvs_servo_node/state"},
        (dir_ / "sim.log").string());
    ASSERT_EQ(sim.wait(120), 0) << std::ifstream(dir_ / "sim.log").rdbuf();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the last twist
  }
  std::lock_guard<std::mutex> l(m);
  ASSERT_GE(live.size(), 11u);
  std::sort(recorded.begin(), recorded.end(),
            [](const Recorded& a, const Recorded& b) { return a.log_time < b.log_time; });
  // The desired image first (it came latched, before the frames), then the frames in arrival order.
  std::stable_partition(recorded.begin(), recorded.end(),
                        [](const Recorded& r) { return r.topic == "/desired/image"; });
  for (size_t i = 0; i < recorded.size(); ++i) recorded[i].log_time = 1000 + static_cast<int64_t>(i);
  const auto list = writeList(recorded);
  for (const std::filesystem::path& bag : {writeMcap(list, "chunked"), writeDb3(list)}) {
    SCOPED_TRACE(bag.string());
    const auto out = dir_ / (bag.filename().string() + ".jsonl");
    ASSERT_EQ(
        run(shellQuoted(bin + "artvs_ros2_servo_node") + " --bag " + shellQuoted(bag) + " --out " + shellQuoted(out) +
            " --ros-args -p method:=orb -p index:=5 -p autostart:=true 2>" + shellQuoted(dir_ / "replay.log")),
        0)
        << std::ifstream(dir_ / "replay.log").rdbuf();
    std::vector<std::string> replayed;
    std::ifstream f(out);
    for (std::string line; std::getline(f, line);) replayed.push_back(line);
    // Every frame's twist of the live run, in order (the live run also sent the zeros of its shutdown and of the
    // watchdog once the camera had stopped, on stamps of no frame).
    std::vector<std::string> live_frames;
    for (const std::string& t : live)
      if (std::find(replayed.begin(), replayed.end(), t) != replayed.end()) live_frames.push_back(t);
    EXPECT_GE(live_frames.size(), 11u);
    EXPECT_GE(replayed.size(), 12u);
    const std::vector<std::string> tail(
        replayed.end() - static_cast<long>(std::min(live_frames.size(), replayed.size())), replayed.end());
    EXPECT_EQ(tail, live_frames);
  }
}

}  // namespace
}  // namespace artvs
