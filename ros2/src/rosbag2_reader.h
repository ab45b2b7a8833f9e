#pragma once
// rosbag2 recordings without ROS 2: the sqlite3 storage (`.db3`: tables topics and messages) through Debian's
// libsqlite3, the MCAP storage (`.mcap`, the format of mcap.dev/spec: Header, Schema, Channel, Message, Chunk with
// compression "", "lz4" or "zstd", Data End, Footer) by our own parser, or a rosbag2 folder (metadata.yaml and its
// files). Messages come in log-time order (file order among equal times). A corrupt, truncated or unsupported file
// is an artvs::Error naming the file and the problem; the parsers never read outside the bytes they were given.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace artvs::ros2 {

struct BagMessage {
  std::string topic, type;  // type: ROS 2's name, e.g. sensor_msgs/msg/Image ("" where MCAP gives no schema)
  std::string encoding;     // serialisation: "cdr" for ROS 2 (rosbag2's serialization_format, MCAP's message_encoding)
  int64_t log_time_ns = 0;  // the recorder's receive time
  std::vector<uint8_t> data;
};

// A .db3 file, an .mcap file (told apart by their first bytes) or a rosbag2 folder.
std::vector<BagMessage> readBag(const std::filesystem::path& path);
std::vector<BagMessage> readDb3(const std::filesystem::path& path);
std::vector<BagMessage> readMcapFile(const std::filesystem::path& path);
// MCAP bytes in memory; `what` names them in errors.
std::vector<BagMessage> readMcap(const uint8_t* data, size_t size, const std::string& what = "MCAP data");

}  // namespace artvs::ros2
