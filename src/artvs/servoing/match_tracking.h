#pragma once
// The multi-rate loop's point carrier (docs/camera-rate.md): the method's correspondences are refreshed at the rate
// the backbone allows (a tiled DINOv3-S iteration takes 0.7-1.3 s on two cores), and between refreshes the current
// points of the last refresh are carried to every new camera frame by pyramidal Lucas-Kanade tracking, so that the
// IBVS law runs at camera rate on measurements one frame old instead of one computation old.
//
// Design (why):
// - Only the current points move; the desired points are the goal image's and stay. Tracking is frame to frame
//   (consecutive frames differ by a few pixels at servo speeds, where one LK pyramid is reliable), and every point
//   is checked forward-backward; a point that fails is dropped, never re-found: the next refresh brings new ones.
// - A refresh was computed on an older frame (the one its computation started on). Its points are tracked from that
//   frame through every frame since to the newest, with the same check, and only then replace the tracked set, so
//   that the law never mixes points of two instants.
// - A refresh that keeps fewer than min_points (the method found too few matches, or tracking lost them) does not
//   replace a live set: the older set is geometrically right, only older. A set that falls below min_points is
//   dropped: the law then has nothing (a zero command) until the next refresh, which the method, always computing
//   back to back, delivers within one computation. Nothing is "forced": the method never idles.
// - Frames are kept only from the frame of the computation in flight on (keepFrom), and at most max_history.
#include <cstdint>
#include <deque>

#include <opencv2/core.hpp>

#include "artvs/core/correspondence.h"
#include "artvs/features/point_tracking.h"

namespace artvs {

struct MatchTrackingParams {
  PointTrackingParams lk;
  // Fewer points left: the set is dropped (the law's own minimum is 4 points; 6 keep a 6-DOF law determined).
  int min_points = 6;
  int max_history = 32;  // frames held for bringing refreshes forward (2.1 s at 15 Hz: a 1.34 s f32 iteration)
  // Tracking runs on the frames scaled by this (0.5: a 1440 x 1080 frame is tracked at 720 x 540, where one frame's
  // pyramid costs a quarter; points stay in full-resolution pixels, the forward-backward tolerance too).
  double scale = 0.5;
};

class MatchTracker {
 public:
  // Error when scale is outside (0, 1].
  explicit MatchTracker(const MatchTrackingParams& params = {});

  void reset();
  // The newest camera frame (8-bit grey or BGR; ids increase): the tracked set is carried to it from the previous
  // frame. Error when the id does not increase or the size changes.
  void addFrame(int64_t id, const cv::Mat& image);
  // A refresh computed on frame `id`: its current points are tracked from that frame to the newest one, and replace
  // the tracked set when at least min_points survive. Returns how many survived; -1 when frame `id` is not held.
  int refresh(int64_t id, const Correspondences& matches);
  // Frames before `id` are no longer needed (the computation in flight started on `id`).
  void keepFrom(int64_t id);

  const Correspondences& matches() const { return matches_; }  // on the newest frame; empty when lost
  int64_t sourceFrame() const { return source_; }              // the refresh behind matches(), -1: none
  int droppedSinceRefresh() const { return dropped_; }
  size_t heldFrames() const { return frames_.size(); }

 private:
  struct Held {
    int64_t id;
    TrackingPyramid pyramid;  // of the frame at params_.scale
  };
  // Carries `matches` from frame a to frame b (adjacent held frames), dropping the points that fail.
  Correspondences carry(const Correspondences& matches, const TrackingPyramid& a, const TrackingPyramid& b) const;

  MatchTrackingParams params_;
  std::deque<Held> frames_;
  cv::Size size_;  // of the frames, full resolution
  Correspondences matches_;
  int64_t source_ = -1;
  int dropped_ = 0;
};

}  // namespace artvs
