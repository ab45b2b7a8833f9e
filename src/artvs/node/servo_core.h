#pragma once
// The servo node's per-frame logic without threads or middleware: parameters and presets, frame checks, the
// desired view (file, message or captured frame), ROI mode, the state JSON, and the fault -> zero twist rule.
// ServoNode (servo_node.h) runs it on its method thread; `--bag` replays run it directly.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "artvs/live/live_servo.h"
#include "artvs/node/node_messages.h"
#include "artvs/node/node_params.h"
#include "artvs/roi/roi_target.h"

namespace artvs::node {

using Clock = std::function<StampNs()>;
StampNs systemNow();  // nanoseconds since the epoch, the default clock of the DDS nodes and of replays

// What one synchronised frame produced; the live node publishes it, the offline replay writes it.
struct FrameResult {
  std::optional<TwistMessage> twist;  // empty: nothing is published for this frame
  std::optional<double> alignment_roll_rad;
  bool close_gripper = false;
  nlohmann::json state;  // the state topic's JSON; null: nothing to say
  Correspondences matches;
  cv::Mat image;  // the current colour image, for the overlay
};

// The state topic's JSON (std_msgs/String): phase, iteration, matches, mean pixel error, converged, stop reason,
// fault and the frame's stamp; no custom message types, so no message generation step is needed.
nlohmann::json stateJson(const LiveReport& report, StampNs stamp);

class ServoCore {
 public:
  // Reads the parameters (docs/ros.md); Error when one is bad. `now` is the node's clock (ROS 1 may simulate it).
  ServoCore(const ParamLookup& params, Clock now = systemNow);
  // One synchronised frame. The messages' pixels stay valid during the call; the core keeps their owners.
  FrameResult process(const ImageMessage& colour, const ImageMessage& depth, const CameraInfoMessage& info);
  FrameResult fault(const std::string& reason, StampNs stamp, const std::string& frame_id);
  // Desired view: from a file, a message or the last good frame. Error with the reason when unusable. Only the
  // captured frame keeps its depth, which the depth-rectified alignment needs (align_rectify): a file or a message
  // gives the image alone, and the views are then scored unrectified.
  void setDesiredFromFile(const std::string& path);
  void setDesired(const ImageMessage& image);
  void setDesired(const cv::Mat& image, const cv::Mat& depth = cv::Mat());
  void captureDesired();
  void start();
  void stop(const std::string& reason);
  void reset();
  bool running() const { return servo_->running(); }
  const cv::Mat& desiredImage() const { return desired_image_; }
  nlohmann::json stateJson(StampNs stamp) const;
  StampNs now() const { return now_(); }

 private:
  Clock now_;
  std::unique_ptr<LiveServo> servo_;
  bool roi_mode_ = false;
  TargetSource roi_source_;  // where each desired image's target comes from
  TrackerKind roi_tracker_ = TrackerKind::Csrt;
  RoiTrackingParams roi_tracking_;
  bool autostart_ = false;
  bool started_once_ = false;
  double max_stamp_age_ = 0;
  cv::Mat desired_image_, last_image_, last_depth_;             // last_depth_: metres, last_image_'s size
  std::shared_ptr<const void> last_colour_, last_depth_owner_;  // own the last frame's pixels when not copied
  StampNs last_stamp_ = 0;
  bool have_last_stamp_ = false;
};

}  // namespace artvs::node
