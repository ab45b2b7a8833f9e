#pragma once
// The simulated camera-robot without its middleware (docs/ros.md, artvs_sim_camera_node): the library's renderer as
// a camera on a robot that executes twists. It renders colour, depth and camera_info of the benchmark scene from the
// camera pose, integrates the twists it receives and judges the trial with the ground truth, as `artvs sim` does.
// Two timing modes:
//   lockstep  one frame, wait for the twist stamped with that frame, integrate one clock step, next frame: a run
//             that is deterministic and comparable with `artvs sim` for the same pose and clock;
//   free      frames at ~rate on the wall clock, the latest twist integrated over the wall time, like a real camera.
// A transport (ROS 1's ros/src/sim_camera_node.cpp, a DDS one later) sends what it publishes and calls its inputs.
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/node/node_messages.h"
#include "artvs/node/node_params.h"

namespace artvs::node {

enum class LogLevel { Info, Warn, Error };

// What the simulated camera-robot sends and how it waits: a transport implements it (ROS 1 here, DDS later).
class SimCameraTransport {
 public:
  virtual ~SimCameraTransport() = default;
  // One frame: colour (bgr8), depth (32FC1 or 16UC1) and camera_info share the header (stamp, optical frame); the
  // camera pose goes out with the same stamp as the transform world_frame -> colour.header.frame_id (ROS: tf).
  virtual void publishFrame(const ImageMessage& colour, const ImageMessage& depth, const CameraInfoMessage& info,
                            const Pose& world_from_camera, const std::string& world_frame) = 0;
  virtual void publishDesired(const ImageMessage& desired) = 0;  // latched / transient-local
  virtual void publishResult(const std::string& json) = 0;       // latched / transient-local
  virtual bool servoSubscribed() = 0;                            // someone reads the colour topic
  // Runs the transport's callbacks for up to `seconds` of wall time, returning early (true) once done() holds;
  // at the end, done() as it then stands.
  virtual bool spinFor(double seconds, const std::function<bool()>& done) = 0;
  virtual bool ok() = 0;      // false once the process is asked to stop
  virtual StampNs now() = 0;  // the transport's clock (ROS 1: ros::Time::now(), may be simulated)
  // The node's diagnostics (ROS 1: ROS_INFO / ROS_WARN / ROS_ERROR). Default: standard error.
  virtual void log(LogLevel level, const std::string& text);
};

// The ~parameters of the node besides the preset keys (settingsFromParams) and the start pose.
struct SimCameraConfig {
  bool lockstep = true;
  double rate = 15;       // free mode: frames per second
  double scale = 1;       // image size relative to 1440 x 1080
  bool depth_mm = false;  // 16UC1 millimetres instead of 32FC1 metres
  bool instant_alignment = false;
  bool judge = true;  // false: a plain camera that runs until max_frames, whatever the servo does
  int max_frames = 5000;
  double command_timeout = 0.5;  // free mode: an older twist is not executed any more
  double resend_after = 2.0;     // a frame without answer (lockstep) or an unacknowledged desired image is sent again
  double start_timeout = 60;     // waiting for the servo node / its answer, overall
  std::string result_path, frame_id = "camera_color_optical_frame", world_frame = "world";
};

class SimCamera {
 public:
  // Reads every ~parameter of the node (Error naming a bad one), sets the trial up and publishes the desired image.
  SimCamera(const ParamLookup& params, SimCameraTransport& transport);
  SimCamera(const SimCamera&) = delete;
  SimCamera& operator=(const SimCamera&) = delete;

  // Waits for the servo, runs lockstep or free, writes ~result, publishes the result; returns 0.
  int run();

  // Inputs, called by the transport from inside spinFor():
  void onTwist(const TwistMessage& twist);  // cmd_vel, camera frame
  void onRoll(double roll_rad);             // alignment_roll: the servo node rolls by this
  void onState(const std::string& state_json);
  void onGripper();  // gripper/command: the gripper closes

  const SimCameraConfig& config() const { return c_; }

 private:
  void waitForServo();
  double centreDepth() const;
  void publishFrame(StampNs stamp);
  void applyRoll();
  std::string judge(const nlohmann::json& state);
  std::string runLockstep();
  std::string runFree();
  void advanceFree(double now);  // free mode: moves the camera by the commands executed until `now` (wall seconds)
  int finish(const std::string& end);

  SimCameraTransport& transport_;
  SimCameraConfig c_;
  SimRunConfig sim_;
  std::unique_ptr<SimTrials> trials_;
  SimTrials::Setup setup_;
  int index_ = 0;
  Pose wMc_, initial_;
  double et0_ = 0, er0_ = 0;
  RenderedFrame last_frame_;
  ImageMessage desired_;  // kept to send again until the servo node holds it
  TwistMessage last_twist_;
  double last_twist_wall_ = 0, wall_start_ = 0;  // steady-clock seconds
  double moved_until_ = 0;                       // free mode: the camera pose holds the motion until this time
  bool have_twist_ = false, servo_ready_ = false, gripper_closed_ = false;
  std::optional<double> pending_roll_;
  std::map<StampNs, nlohmann::json> states_;
  nlohmann::json latest_state_;
  int frames_ = 0, iterations_ = 0, pose_settled_ = 0;
  double rotation_deg_ = -1;
  double depth_at_close_ = NAN;
  struct ServoEnd {
    double et, er;
    std::string reason;
  };
  std::optional<ServoEnd> servo_end_;  // where servoing ended when a grasp followed
  bool grasp_done_ = false;
};

}  // namespace artvs::node
