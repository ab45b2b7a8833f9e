#include "artvs/servoing/match_tracking.h"

#include <string>

#include <opencv2/imgproc.hpp>

#include "artvs/core/error.h"

namespace artvs {

MatchTracker::MatchTracker(const MatchTrackingParams& params) : params_(params) {
  if (!(params_.scale > 0 && params_.scale <= 1)) throw Error("match tracking: scale must lie in (0, 1]");
}

void MatchTracker::reset() {
  frames_.clear();
  size_ = {};
  matches_.clear();
  source_ = -1;
  dropped_ = 0;
}

Correspondences MatchTracker::carry(const Correspondences& matches, const TrackingPyramid& a,
                                    const TrackingPyramid& b) const {
  const double s = params_.scale;
  std::vector<cv::Point2f> points, tracked;
  points.reserve(matches.size());
  for (const Correspondence& m : matches)
    points.emplace_back(static_cast<float>(m.current.x() * s), static_cast<float>(m.current.y() * s));
  PointTrackingParams lk = params_.lk;
  lk.max_fb_error_px *= s;
  const std::vector<uint8_t> keep = trackPoints(a, b, points, tracked, lk);
  Correspondences out;
  out.reserve(matches.size());
  for (size_t i = 0; i < matches.size(); ++i)
    if (keep[i]) {
      Correspondence m = matches[i];
      m.current = {tracked[i].x / s, tracked[i].y / s};
      out.push_back(m);
    }
  return out;
}

void MatchTracker::addFrame(int64_t id, const cv::Mat& image) {
  const cv::Mat grey = trackingGrey(image);
  if (!frames_.empty()) {
    if (id <= frames_.back().id)
      throw Error("match tracking: frame " + std::to_string(id) + " after frame " + std::to_string(frames_.back().id));
    if (grey.size() != size_) throw Error("match tracking: the frame size changed");
  }
  size_ = grey.size();
  cv::Mat scaled;
  if (params_.scale < 1) cv::resize(grey, scaled, cv::Size(), params_.scale, params_.scale, cv::INTER_AREA);
  else scaled = grey;
  Held held{id, buildTrackingPyramid(scaled, params_.lk)};  // owns its pixels: the caller's buffer may be reused
  if (!frames_.empty() && !matches_.empty()) {
    const size_t before = matches_.size();
    matches_ = carry(matches_, frames_.back().pyramid, held.pyramid);
    dropped_ += static_cast<int>(before - matches_.size());
    if (static_cast<int>(matches_.size()) < params_.min_points) matches_.clear();
  }
  frames_.push_back(std::move(held));
  while (static_cast<int>(frames_.size()) > params_.max_history) frames_.pop_front();
}

int MatchTracker::refresh(int64_t id, const Correspondences& matches) {
  size_t at = 0;
  while (at < frames_.size() && frames_[at].id != id) ++at;
  if (at == frames_.size()) return -1;
  Correspondences carried = matches;
  for (size_t i = at; i + 1 < frames_.size() && !carried.empty(); ++i)
    carried = carry(carried, frames_[i].pyramid, frames_[i + 1].pyramid);
  const int kept = static_cast<int>(carried.size());
  if (kept >= params_.min_points) {
    matches_ = std::move(carried);
    source_ = id;
    dropped_ = static_cast<int>(matches.size()) - kept;
  }
  return kept;
}

void MatchTracker::keepFrom(int64_t id) {
  while (frames_.size() > 1 && frames_.front().id < id) frames_.pop_front();
}

}  // namespace artvs
