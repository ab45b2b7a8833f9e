#pragma once
// The offline replay of a recorded run (`artvs_servo_node --bag`, `artvs_ros2_servo_node --bag`), without the
// middleware: the transport reads its recording and decodes each message into the node's messages; this pairs
// colour, depth and camera info by stamp, feeds each complete frame to a ServoCore and writes one JSON line per
// twist, {"stamp_ns": ..., "twist": [vx, vy, vz, wx, wy, wz]}.
#include <map>
#include <optional>
#include <ostream>
#include <string>

#include "artvs/node/node_messages.h"
#include "artvs/node/servo_core.h"

namespace artvs::node {

// The recorded topics the replay reads (`--colour`, `--depth`, `--info`, `--desired`).
struct ReplayTopics {
  enum class Kind { Colour, Depth, Info, Desired, Other };
  std::string colour = "/color/image_raw", depth = "/depth/image_raw", info = "/color/camera_info",
              desired = "/desired/image";
  Kind kind(const std::string& topic) const;
};

class BagReplay {
 public:
  BagReplay(ServoCore& core, std::ostream& out) : core_(core), out_(out) {}
  // A desired image sets the core's desired view; a frame's parts wait for one another by stamp (lock-step and
  // RealSense triples share one), and the parts of older stamps are dropped once a later frame is complete.
  void onDesired(const ImageMessage& image) { core_.setDesired(image); }
  void onColour(const ImageMessage& image);
  void onDepth(const ImageMessage& image);
  void onInfo(const CameraInfoMessage& info);
  int frames() const { return frames_; }
  int twists() const { return twists_; }

 private:
  struct Pending {
    std::optional<ImageMessage> colour, depth;  // the messages' owners keep their pixels alive
    std::optional<CameraInfoMessage> info;
  };
  void complete(StampNs stamp);

  ServoCore& core_;
  std::ostream& out_;
  std::map<StampNs, Pending> pending_;
  int frames_ = 0, twists_ = 0;
};

// The replay's command line, as both nodes take it: `--bag PATH --out FILE [--colour T] [--depth T] [--info T]
// [--desired T]` (before any `--ros-args`). Error when the recording or the output is not named.
struct ReplayArguments {
  std::string bag, out;
  ReplayTopics topics;
};
ReplayArguments replayArguments(int argc, char** argv);
// Whether `--bag` is on the command line (before any `--ros-args`).
bool wantsReplay(int argc, char** argv);

// One line of the replay's output, without the newline.
std::string twistJsonLine(const TwistMessage& twist);

}  // namespace artvs::node
