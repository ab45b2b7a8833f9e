#pragma once
// The servo node without its middleware (docs/ros.md, docs/ros2.md): frames in, twists and state out, with the
// threads and the fault rules a robot needs. The method runs on its own thread, so that the watchdog and `stop`
// send their zero twist at once while it computes; a frame is served once and only the newest is served; a command
// computed for longer than the watchdog timeout is not sent. The ROS 1 node (ros/) and the DDS node (ros2/) are
// transports that feed it messages and implement ServoNodeOutputs.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "artvs/node/frame_sync.h"
#include "artvs/node/servo_core.h"

namespace artvs::node {

// Where the node's results go; called with the node's publish lock held, from any of its threads.
class ServoNodeOutputs {
 public:
  virtual ~ServoNodeOutputs() = default;
  virtual void publishTwist(const TwistMessage& twist) = 0;  // camera optical frame, stamped with its frame
  virtual void publishState(const std::string& json) = 0;
  virtual void publishRoll(double roll_rad) = 0;    // external alignment: the roll to execute
  virtual void publishGripper(double value) = 0;    // grasp: close the gripper
  virtual bool wantsDebugImage() { return false; }  // someone reads the overlay
  virtual void publishDebugImage(const ImageMessage&) {}
};

struct TriggerResult {
  bool success = false;
  std::string message;
};

class ServoNode {
 public:
  // Reads the parameters (ServoCore's, plus timeout, gripper/close_value, sync_slop); Error when one is bad.
  // Starts the method and watchdog threads.
  ServoNode(const ParamLookup& params, ServoNodeOutputs& outputs, Clock now = systemNow);
  ~ServoNode();
  ServoNode(const ServoNode&) = delete;
  ServoNode& operator=(const ServoNode&) = delete;

  // Inputs, from any thread (the transport's receive threads).
  void onColour(ImageMessage m);
  void onDepth(ImageMessage m);
  void onInfo(CameraInfoMessage m);
  void onDesired(const ImageMessage& m);
  // The Trigger services: start, stop, reset, capture_desired, load_desired. Unknown names fail.
  TriggerResult call(const std::string& service);
  static const std::vector<std::string>& serviceNames();
  // Stops the threads and publishes a last zero twist ("node_shutdown").
  void shutdown();
  double timeoutSeconds() const { return timeout_s_; }

 private:
  void methodLoop();
  void watchdogLoop();
  void onFrame(const SyncedFrame& f);
  void offer(std::optional<SyncedFrame> f);
  template <typename Message, typename Add>
  void receive(Message m, std::atomic<double>& seen, Add add);
  void publish(const FrameResult& result);         // with publish_mutex_ held
  void publishZeroNow(const std::string& reason);  // with publish_mutex_ held; touches no core_ state
  void raise(const std::string& reason);           // a fault from outside the method thread
  TriggerResult trigger(const std::function<void()>& action, const std::string& what);
  static double wallNow();

  ParamLookup params_;
  ServoNodeOutputs& out_;
  ServoCore core_;
  double timeout_s_ = 0.5;
  double gripper_close_value_ = 1.0;
  // Two locks, so that a stop or a watchdog zero never waits for the method: core_mutex_ guards core_ (the method
  // thread holds it while it computes); publish_mutex_ guards the outputs and the fields below it. Order: core,
  // then publish; the watchdog only try-locks core.
  std::mutex core_mutex_, publish_mutex_;
  std::mutex sync_mutex_;  // guards sync_ and pending_
  std::condition_variable frame_ready_;
  FrameSync sync_;
  std::optional<SyncedFrame> pending_;  // the newest complete frame not yet served
  std::atomic<double> colour_wall_{0}, depth_wall_{0}, info_wall_{0}, frame_wall_{0};
  std::string frame_id_ = "camera_color_optical_frame";
  bool faulted_ = false;
  nlohmann::json last_state_;  // the state last published, for a zero sent while the method computes
  std::string pending_fault_;  // a fault raised while the method computed: applied to the run when it returns
  // `stop` called and the run not stopped yet: every frame until then ends in a zero (with publish_mutex_ held). A
  // frame that takes the core before the service does must not send a command after the stop's zero.
  bool stopping_ = false;
  std::atomic<bool> running_{false};
  double last_publish_ms_ = 0;  // serialising and sending the previous frame's twist and state
  std::atomic<bool> quit_{false};
  std::mutex quit_mutex_;
  std::condition_variable quit_cv_;
  std::thread worker_, watchdog_;
  bool shut_down_ = false;
};

}  // namespace artvs::node
