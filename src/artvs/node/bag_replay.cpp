#include "artvs/node/bag_replay.h"
#include "artvs/core/error.h"

#include <cstring>

#include <nlohmann/json.hpp>

namespace artvs::node {

ReplayTopics::Kind ReplayTopics::kind(const std::string& topic) const {
  if (topic == colour) return Kind::Colour;
  if (topic == depth) return Kind::Depth;
  if (topic == info) return Kind::Info;
  if (topic == desired) return Kind::Desired;
  return Kind::Other;
}

void BagReplay::onColour(const ImageMessage& image) {
  pending_[image.header.stamp_ns].colour = image;
  complete(image.header.stamp_ns);
}

void BagReplay::onDepth(const ImageMessage& image) {
  pending_[image.header.stamp_ns].depth = image;
  complete(image.header.stamp_ns);
}

void BagReplay::onInfo(const CameraInfoMessage& info) {
  pending_[info.header.stamp_ns].info = info;
  complete(info.header.stamp_ns);
}

void BagReplay::complete(StampNs stamp) {
  const auto it = pending_.find(stamp);
  const Pending& p = it->second;
  if (!p.colour || !p.depth || !p.info) return;
  const FrameResult r = core_.process(*p.colour, *p.depth, *p.info);
  pending_.erase(pending_.begin(), std::next(it));
  ++frames_;
  if (!r.twist) return;
  out_ << twistJsonLine(*r.twist) << '\n';
  ++twists_;
}

std::string twistJsonLine(const TwistMessage& twist) {
  const Twist& t = twist.twist;
  return nlohmann::json{{"stamp_ns", twist.header.stamp_ns}, {"twist", {t[0], t[1], t[2], t[3], t[4], t[5]}}}.dump();
}

namespace {

// The value after `name`, or fallback; options end at `--ros-args` (ROS 2's own arguments follow it).
std::string option(int argc, char** argv, const char* name, const std::string& fallback) {
  for (int i = 1; i + 1 < argc && std::strcmp(argv[i], "--ros-args") != 0; ++i)
    if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
  return fallback;
}

}  // namespace

bool wantsReplay(int argc, char** argv) {
  for (int i = 1; i < argc && std::strcmp(argv[i], "--ros-args") != 0; ++i)
    if (std::strcmp(argv[i], "--bag") == 0) return true;
  return false;
}

ReplayArguments replayArguments(int argc, char** argv) {
  ReplayArguments a;
  a.bag = option(argc, argv, "--bag", "");
  a.out = option(argc, argv, "--out", "");
  a.topics.colour = option(argc, argv, "--colour", a.topics.colour);
  a.topics.depth = option(argc, argv, "--depth", a.topics.depth);
  a.topics.info = option(argc, argv, "--info", a.topics.info);
  a.topics.desired = option(argc, argv, "--desired", a.topics.desired);
  if (a.bag.empty()) throw Error("--bag needs a recording");
  if (a.out.empty()) throw Error("--bag needs --out FILE (the replayed twists, JSON lines)");
  return a;
}

}  // namespace artvs::node
