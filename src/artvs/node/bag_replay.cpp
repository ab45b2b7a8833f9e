#include "artvs/node/bag_replay.h"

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

}  // namespace artvs::node
