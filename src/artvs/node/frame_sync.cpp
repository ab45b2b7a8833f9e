#include "artvs/node/frame_sync.h"

#include <cstdlib>

namespace artvs::node {

namespace {

template <typename T>
void push(std::deque<T>& q, T m, size_t limit) {
  q.push_back(std::move(m));
  while (q.size() > limit) q.pop_front();
}

// The entry closest in time to `stamp` within slop, or end().
template <typename T>
typename std::deque<T>::iterator closest(std::deque<T>& q, StampNs stamp, StampNs slop) {
  auto best = q.end();
  StampNs best_d = slop + 1;
  for (auto it = q.begin(); it != q.end(); ++it) {
    const StampNs d = std::llabs(it->header.stamp_ns - stamp);
    if (d < best_d) best = it, best_d = d;
  }
  return best;
}

template <typename T>
void dropUpTo(std::deque<T>& q, StampNs stamp) {
  while (!q.empty() && q.front().header.stamp_ns <= stamp) q.pop_front();
}

}  // namespace

std::optional<SyncedFrame> FrameSync::addColour(ImageMessage m) {
  push(colour_, std::move(m), queue_);
  return match();
}
std::optional<SyncedFrame> FrameSync::addDepth(ImageMessage m) {
  push(depth_, std::move(m), queue_);
  return match();
}
std::optional<SyncedFrame> FrameSync::addInfo(CameraInfoMessage m) {
  push(info_, std::move(m), queue_);
  return match();
}

void FrameSync::clear() {
  colour_.clear();
  depth_.clear();
  info_.clear();
}

std::optional<SyncedFrame> FrameSync::match() {
  for (auto c = colour_.rbegin(); c != colour_.rend(); ++c) {  // newest colour frame first
    const StampNs t = c->header.stamp_ns;
    const auto d = closest(depth_, t, slop_);
    const auto i = closest(info_, t, slop_);
    if (d == depth_.end() || i == info_.end()) continue;
    SyncedFrame f{*c, *d, *i};
    const StampNs dt = d->header.stamp_ns, it = i->header.stamp_ns;
    dropUpTo(colour_, t);
    dropUpTo(depth_, dt);
    dropUpTo(info_, it);
    return f;
  }
  return std::nullopt;
}

}  // namespace artvs::node
