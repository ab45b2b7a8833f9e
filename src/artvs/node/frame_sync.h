#pragma once
// Colour, depth and camera_info arrive on three topics; a servo step needs the three of one instant. FrameSync
// pairs them by stamp (RealSense's aligned depth and camera_info carry the colour frame's stamp; a simulated camera
// stamps all three alike) and keeps only the newest complete frame: a method slower than the camera skips frames,
// it never queues them.
#include <deque>
#include <optional>

#include "artvs/node/node_messages.h"

namespace artvs::node {

struct SyncedFrame {
  ImageMessage colour, depth;
  CameraInfoMessage info;
};

class FrameSync {
 public:
  // slop_ns: how far depth and camera_info stamps may be from the colour stamp (0: equal stamps only).
  explicit FrameSync(StampNs slop_ns = 0, size_t queue = 3) : slop_(slop_ns), queue_(queue) {}
  // Each returns the newest complete frame this message completed, if any; older partial frames are dropped then.
  std::optional<SyncedFrame> addColour(ImageMessage m);
  std::optional<SyncedFrame> addDepth(ImageMessage m);
  std::optional<SyncedFrame> addInfo(CameraInfoMessage m);
  void clear();

 private:
  std::optional<SyncedFrame> match();
  StampNs slop_;
  size_t queue_;
  std::deque<ImageMessage> colour_, depth_;
  std::deque<CameraInfoMessage> info_;
};

}  // namespace artvs::node
