#include "artvs/simulation/clock.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "artvs/core/error.h"
#include "artvs/core/geometry.h"

namespace artvs {

namespace {

bool parsePositive(const char* text, double& out) {
  char* end = nullptr;
  const double f = std::strtod(text, &end);
  if (end == text || !end || *end != '\0' || !std::isfinite(f) || f <= 0) return false;
  out = f;
  return true;
}

}  // namespace

SimClock SimClock::parse(const std::string& text) {
  SimClock c;
  if (text == "fixed") return c;
  if (text == "wall") {
    c.mode = Mode::Wall;
    return c;
  }
  if (text == "camera") {
    c.mode = Mode::Camera;
    return c;
  }
  for (const auto& [prefix, mode] : {std::pair{"fps:", Mode::Fps}, std::pair{"camera:", Mode::Camera}}) {
    const std::string p = prefix;
    if (text.rfind(p, 0) == 0 && parsePositive(text.c_str() + p.size(), c.fps)) {
      c.mode = mode;
      return c;
    }
  }
  throw Error("invalid clock '" + text + "' (expected fixed, wall, fps:F or camera[:F] with F > 0)");
}

std::string SimClock::toString() const {
  if (mode == Mode::Fixed) return "fixed";
  if (mode == Mode::Wall) return "wall";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%s:%g", mode == Mode::Fps ? "fps" : "camera", fps);
  return buf;
}

double SimClock::parseCost(const std::string& text) {
  if (text == "measured") return -1;
  char* end = nullptr;
  const double s = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(s) || s < 0)
    throw Error("invalid method cost '" + text + "' (expected measured or seconds >= 0)");
  return s;
}

void RobotMotion::advance(double& now, Pose& pose, Twist& active, std::vector<Arrival>& pending, double t) {
  size_t used = 0;
  for (; used < pending.size() && pending[used].time <= t; ++used) {
    if (pending[used].time > now) pose = integrateBodyTwist(pose, active, pending[used].time - now);
    now = std::max(now, pending[used].time);
    active = pending[used].command;
  }
  pending.erase(pending.begin(), pending.begin() + static_cast<long>(used));
  if (t > now) pose = integrateBodyTwist(pose, active, t - now);
  now = std::max(now, t);
}

void RobotMotion::command(double time, const Twist& command) { pending_.push_back({time, command}); }

const Pose& RobotMotion::moveTo(double t) {
  advance(now_, pose_, active_, pending_, t);
  return pose_;
}

Pose RobotMotion::poseAt(double t) const {
  double now = now_;
  Pose pose = pose_;
  Twist active = active_;
  std::vector<Arrival> pending = pending_;
  advance(now, pose, active, pending, t);
  return pose;
}

CameraTimeline::CameraTimeline(double fps, const Pose& start) : fps_(fps), robot_(start) {}

int CameraTimeline::nextFrame() const {
  // The tolerance keeps a frame due exactly at the end of a computation (k / F in floating point) the newest one.
  const int newest = static_cast<int>(std::floor(free_at_ * fps_ + 1e-9));
  return std::max(last_frame_ + 1, newest);
}

CameraTimeline::Slot CameraTimeline::nextSlot() {
  Slot s;
  s.frame = nextFrame();
  s.frame_time = s.frame / fps_;
  s.start = std::max(free_at_, s.frame_time);
  s.wMc = robot_.moveTo(s.frame_time);
  last_frame_ = s.frame;
  start_ = s.start;
  return s;
}

void CameraTimeline::deliver(const Twist& command, double cost) {
  free_at_ = start_ + cost;
  robot_.command(free_at_, command);
}

double CameraTimeline::cycleEnd() const { return std::max(free_at_, nextFrame() / fps_); }

std::optional<RefreshSchedule::Computation> RefreshSchedule::resultAt(int j) const {
  if (busy_ && busy_->arrival <= j / fps_ + 1e-9) return busy_;
  return std::nullopt;
}

std::optional<RefreshSchedule::Computation> RefreshSchedule::startAt(int j) {
  if (busy_) return std::nullopt;
  // The newest frame when the method became free (the tolerance as in CameraTimeline::nextFrame).
  const int newest = std::min(j, static_cast<int>(std::floor(free_at_ * fps_ + 1e-9)));
  Computation c;
  if (newest > last_frame_) {
    c.frame = newest;
    c.start = std::max(free_at_, newest / fps_);
  } else if (j > last_frame_) {
    c.frame = j;
    c.start = j / fps_;
  } else {
    return std::nullopt;  // frame j was computed on already: wait for the next one
  }
  c.arrival = INFINITY;
  last_frame_ = c.frame;
  busy_ = c;
  return c;
}

void RefreshSchedule::setCost(double cost) {
  if (!busy_) throw Error("RefreshSchedule: no computation to cost");
  busy_->arrival = busy_->start + cost;
  free_at_ = busy_->arrival;
}

}  // namespace artvs
