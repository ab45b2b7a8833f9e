// artvs_sim_camera_node: the library's renderer as a ROS camera on a robot that executes twists (docs/ros.md).
// It renders colour, depth and camera_info of the benchmark scene from the camera pose, integrates the twists it
// receives and judges the trial with the ground truth, as `artvs sim` does. Two timing modes:
//   lockstep  one frame, wait for the twist stamped with that frame, integrate one clock step, next frame: a ROS run
//             that is deterministic and comparable with `artvs sim` for the same pose and clock;
//   free      frames at ~rate on the wall clock, the latest twist integrated over the wall time, like a real camera.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <tf2_ros/transform_broadcaster.h>
#include <nlohmann/json.hpp>

#include "artvs/benchmark/sim_runner.h"
#include "artvs/core/error.h"
#include "artvs/core/geometry.h"
#include "artvs/simulation/trial.h"
#include "ros_io.h"

namespace {

using artvs::Pose;
using artvs::ros_io::param;

struct SimNodeConfig {
  bool lockstep = true;
  double rate = 15;       // free mode: frames per second
  double scale = 1;       // image size relative to 1440 x 1080
  bool depth_mm = false;  // 16UC1 millimetres instead of 32FC1 metres
  bool instant_alignment = false;
  bool judge = true;  // false: a plain camera that runs until max_frames, whatever the servo does
  int max_frames = 5000;
  double command_timeout = 0.5;  // free mode: an older twist is not executed any more
  double resend_after = 2.0;     // lockstep: a frame without answer is sent again after this
  double start_timeout = 60;     // waiting for the servo node / its answer, overall
  std::string result_path, frame_id = "camera_color_optical_frame", world_frame = "world";
};

// Fields of the servo's state JSON, with the type checked (a malformed state reads as absent).
std::string text(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}
long number(const nlohmann::json& j, const char* key, long fallback) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number_integer() ? it->get<long>() : fallback;
}
bool flag(const nlohmann::json& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_boolean() && it->get<bool>();
}

artvs::CameraIntrinsics scaled(artvs::CameraIntrinsics k, double s) {
  k.fx *= s, k.fy *= s, k.cx *= s, k.cy *= s;
  k.width = static_cast<int>(std::lround(k.width * s));
  k.height = static_cast<int>(std::lround(k.height * s));
  return k;
}

class SimCameraNode {
 public:
  SimCameraNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), pnh_(pnh) {
    const artvs::ros_io::ParamLookup p = artvs::ros_io::privateParams(pnh_);
    artvs::SimSettings settings = artvs::ros_io::settingsFromParams(p);
    settings["method"] = "oracle";  // this node renders and judges; the method runs in the servo node
    sim_ = artvs::simRunConfigFrom(settings);
    const std::string mode = param(p, "mode", std::string("lockstep"));
    if (mode != "lockstep" && mode != "free") throw artvs::Error("~mode must be lockstep or free");
    c_.lockstep = mode == "lockstep";
    c_.rate = param(p, "rate", c_.rate);
    c_.scale = param(p, "scale", c_.scale);
    c_.depth_mm = param(p, "depth_encoding", std::string("32FC1")) == "16UC1";
    c_.instant_alignment = param(p, "instant_alignment", c_.instant_alignment);
    c_.judge = param(p, "judge", c_.judge);
    c_.max_frames = param(p, "max_frames", c_.max_frames);
    c_.command_timeout = param(p, "command_timeout", c_.command_timeout);
    c_.resend_after = param(p, "resend_after", c_.resend_after);
    c_.start_timeout = param(p, "start_timeout", c_.start_timeout);
    c_.result_path = param(p, "result", std::string());
    c_.frame_id = param(p, "frame_id", c_.frame_id);
    c_.world_frame = param(p, "world_frame", c_.world_frame);
    if (!(c_.rate > 0) || !(c_.scale > 0) || c_.scale > 4) throw artvs::Error("~rate must be > 0, ~scale in (0, 4]");
    trials_ = std::make_unique<artvs::SimTrials>(sim_, scaled(artvs::simulationCamera(), c_.scale));
    index_ = sim_.indices.empty() ? 0 : sim_.indices.front();
    setup_ = trials_->setup(index_);
    wMc_ = setup_.initial_wMc;
    std::vector<double> offset;
    if (pnh_.getParam("offset_from_desired", offset)) {  // a start near the goal (grasp tests, demos)
      if (offset.size() != 3) throw artvs::Error("~offset_from_desired must be [dx, dy, dz] in metres");
      wMc_ = trials_->desiredPose() * Eigen::Translation3d(offset[0], offset[1], offset[2]);
    }
    std::vector<double> pose;
    if (pnh_.getParam("pose", pose)) {
      if (pose.size() != 7) throw artvs::Error("~pose must be [x, y, z, qx, qy, qz, qw] (world from optical frame)");
      const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
      if (std::abs(q.norm() - 1) > 1e-3) throw artvs::Error("~pose quaternion is not unit");
      wMc_ = Eigen::Translation3d(pose[0], pose[1], pose[2]) * q.normalized();
    }
    initial_ = wMc_;
    et0_ = artvs::translationErrorCm(wMc_, trials_->desiredPose());
    er0_ = artvs::rotationErrorDeg(wMc_, trials_->desiredPose());

    colour_pub_ = nh_.advertise<sensor_msgs::Image>("color/image_raw", 1);
    depth_pub_ = nh_.advertise<sensor_msgs::Image>("depth/image_raw", 1);
    info_pub_ = nh_.advertise<sensor_msgs::CameraInfo>("color/camera_info", 1);
    desired_pub_ = nh_.advertise<sensor_msgs::Image>("desired/image", 1, true);
    result_pub_ = pnh_.advertise<std_msgs::String>("trial_result", 1, true);
    twist_sub_ = nh_.subscribe("cmd_vel", 5, &SimCameraNode::onTwist, this);
    roll_sub_ = nh_.subscribe("alignment_roll", 5, &SimCameraNode::onRoll, this);
    state_sub_ = nh_.subscribe("servo_state", 50, &SimCameraNode::onState, this);
    gripper_sub_ = nh_.subscribe("gripper/command", 5, &SimCameraNode::onGripper, this);
    std_msgs::Header h;
    h.stamp = ros::Time::now();
    h.frame_id = c_.frame_id;
    desired_pub_.publish(artvs::ros_io::imageMessage(trials_->desired().image, "bgr8", h));
  }

  int run() {
    wall_start_ = ros::WallTime::now().toSec();
    waitForServo();
    std::string end = c_.lockstep ? runLockstep() : runFree();
    return finish(end);
  }

 private:
  void onTwist(const geometry_msgs::TwistStamped::ConstPtr& m) {
    last_twist_ = *m;
    last_twist_wall_ = ros::WallTime::now().toSec();
    have_twist_ = true;
  }
  void onRoll(const std_msgs::Float64::ConstPtr& m) {
    if (!std::isfinite(m->data)) return;
    pending_roll_ = m->data;
  }
  void onState(const std_msgs::String::ConstPtr& m) {
    try {
      nlohmann::json j = nlohmann::json::parse(m->data);
      if (flag(j, "has_desired")) servo_ready_ = true;
      // Lock-step judges each frame by its own state; free-running only the latest (nothing to keep).
      if (const long stamp = number(j, "stamp_ns", -1); c_.lockstep && stamp >= 0)
        states_[static_cast<uint64_t>(stamp)] = j;
      latest_state_ = j;
    } catch (const std::exception&) {
      ROS_WARN("artvs_sim_camera_node: unreadable servo state");
    }
  }
  void onGripper(const std_msgs::Float64::ConstPtr&) {
    gripper_closed_ = true;
    depth_at_close_ = centreDepth();
  }

  bool spinFor(double seconds, const std::function<bool()>& done) {
    const double until = ros::WallTime::now().toSec() + seconds;
    while (ros::ok() && ros::WallTime::now().toSec() < until) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.002));
      if (done()) return true;
    }
    return done();
  }

  void waitForServo() {
    // The servo node must hold the desired image before the first frame, or a recorded run would not replay.
    if (!spinFor(c_.start_timeout, [&] { return servo_ready_ && colour_pub_.getNumSubscribers() > 0; }))
      ROS_WARN("artvs_sim_camera_node: no servo node ready after %.0f s; publishing anyway", c_.start_timeout);
  }

  double centreDepth() const {
    if (last_frame_.depth.empty()) return NAN;
    return last_frame_.depth.at<float>(last_frame_.depth.rows / 2, last_frame_.depth.cols / 2);
  }

  void publishFrame(const ros::Time& stamp) {
    setup_.renderer->render(wMc_, last_frame_);
    std_msgs::Header h;
    h.stamp = stamp;
    h.frame_id = c_.frame_id;
    cv::Mat depth = last_frame_.depth;
    if (c_.depth_mm) {
      cv::Mat mm;
      cv::Mat finite = depth.clone();
      cv::patchNaNs(finite, 0);
      finite.convertTo(mm, CV_16U, 1000.0);
      depth = mm;
    }
    const artvs::CameraIntrinsics& k = trials_->camera();
    sensor_msgs::CameraInfo info;
    info.header = h;
    info.width = static_cast<uint32_t>(k.width);
    info.height = static_cast<uint32_t>(k.height);
    info.distortion_model = "plumb_bob";
    info.D = {0, 0, 0, 0, 0};
    info.K = {k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {k.fx, 0, k.cx, 0, 0, k.fy, k.cy, 0, 0, 0, 1, 0};
    geometry_msgs::TransformStamped tf;
    tf.header.stamp = stamp;
    tf.header.frame_id = c_.world_frame;
    tf.child_frame_id = c_.frame_id;
    const Eigen::Quaterniond q(wMc_.rotation());
    tf.transform.translation.x = wMc_.translation().x();
    tf.transform.translation.y = wMc_.translation().y();
    tf.transform.translation.z = wMc_.translation().z();
    tf.transform.rotation.x = q.x();
    tf.transform.rotation.y = q.y();
    tf.transform.rotation.z = q.z();
    tf.transform.rotation.w = q.w();
    tf_.sendTransform(tf);
    info_pub_.publish(info);
    depth_pub_.publish(artvs::ros_io::imageMessage(depth, c_.depth_mm ? "16UC1" : "32FC1", h));
    colour_pub_.publish(artvs::ros_io::imageMessage(last_frame_.image, "bgr8", h));
    ++frames_;
  }

  void applyRoll() {
    if (!pending_roll_) return;
    if (c_.instant_alignment) wMc_ = artvs::rollAboutOpticalAxis(wMc_, *pending_roll_);
    // The angle a the servo node chose (it rolls by -a), to a micro-degree: the roll went through a float message.
    rotation_deg_ = std::fmod(std::round((-*pending_roll_ * 180 / M_PI + 360) * 1e6) / 1e6, 360.0);
    pending_roll_.reset();
  }

  // Ground-truth judging after a servo state (trial.cpp's rules): the end reason, or "" to go on.
  std::string judge(const nlohmann::json& state) {
    const artvs::TrialConfig& t = sim_.trial;
    const double et = artvs::translationErrorCm(wMc_, trials_->desiredPose());
    const double er = artvs::rotationErrorDeg(wMc_, trials_->desiredPose());
    iterations_ = static_cast<int>(number(state, "iteration", iterations_));
    const std::string s = text(state, "state");
    if (!c_.judge) return frames_ >= c_.max_frames ? "max_frames" : "";
    if (s == "grasping" || s == "done") {
      // The servo converged and the grasp moves the camera on purpose: the trial is judged where servoing ended.
      if (!servo_end_) servo_end_ = ServoEnd{et, er, text(state, "stop_reason")};
      if (s == "done") {
        grasp_done_ = true;
        return servo_end_->reason;
      }
      return frames_ >= c_.max_frames ? "max_frames" : "";
    }
    if (et > t.divergence_factor * et0_) return "diverged";
    pose_settled_ = (et < 0.1 && er < 0.1 && s == "servoing") ? pose_settled_ + 1 : 0;
    if (iterations_ >= t.early_stop_after && pose_settled_ >= t.pose_settled_iterations) return "converged_pose";
    if (s == "converged" || s == "stopped" || s == "done") {
      const std::string reason = text(state, "stop_reason");
      return reason.empty() ? s : reason;
    }
    if (frames_ >= c_.max_frames) return "max_frames";
    return "";
  }

  std::string runLockstep() {
    const ros::Time t0 = ros::Time::now();
    double sim_time = 0;
    for (;;) {
      if (!ros::ok()) return "interrupted";
      const ros::Time stamp = t0 + ros::Duration(sim_time);
      const uint64_t key = stamp.toNSec();
      have_twist_ = false;
      const double sent = ros::WallTime::now().toSec();
      double answered = 0;
      publishFrame(stamp);
      const double give_up = sent + c_.start_timeout;
      bool twist = false;
      while (true) {
        const bool got = spinFor(c_.resend_after, [&] {
          return pending_roll_.has_value() || (have_twist_ && last_twist_.header.stamp.toNSec() == key);
        });
        if (got) {
          twist = !pending_roll_.has_value();
          answered = ros::WallTime::now().toSec();
          break;
        }
        if (ros::WallTime::now().toSec() > give_up || !ros::ok()) return "servo_timeout";
        --frames_;
        publishFrame(stamp);  // lost or not yet served: the same frame again (the servo drops true duplicates)
      }
      if (!twist) {  // the alignment answer: roll (instantly here), then the next frame
        applyRoll();
        sim_time += 1.0 / 15;
        continue;
      }
      const double dt = sim_.trial.clock.step(answered - sent);
      sim_time += dt;
      wMc_ = artvs::integrateBodyTwist(wMc_, artvs::ros_io::twistOf(last_twist_.twist), dt);
      spinFor(1.0, [&] { return states_.count(key) > 0; });
      if (!states_.count(key)) continue;  // a zero twist without state (none expected): keep going
      const std::string end = judge(states_[key]);
      states_.erase(key);
      if (!end.empty()) return end;
    }
  }

  std::string runFree() {
    const double period = 1.0 / c_.rate;
    double last = ros::WallTime::now().toSec(), next = last;
    const double give_up = last + 3600;
    for (;;) {
      if (!ros::ok()) return "interrupted";
      spinFor(std::max(0.0, next - ros::WallTime::now().toSec()), [] { return false; });
      next += period;
      const double now = ros::WallTime::now().toSec();
      // The robot executes the latest command until it is older than the command timeout.
      if (have_twist_ && now - last_twist_wall_ <= c_.command_timeout)
        wMc_ = artvs::integrateBodyTwist(wMc_, artvs::ros_io::twistOf(last_twist_.twist), now - last);
      last = now;
      applyRoll();
      publishFrame(ros::Time::now());
      if (!latest_state_.is_null()) {
        const std::string end = judge(latest_state_);
        latest_state_ = nullptr;
        if (!end.empty()) return end;
      }
      if (now > give_up) return "max_time";
    }
  }

  int finish(const std::string& end) {
    const double et = servo_end_ ? servo_end_->et : artvs::translationErrorCm(wMc_, trials_->desiredPose());
    const double er = servo_end_ ? servo_end_->er : artvs::rotationErrorDeg(wMc_, trials_->desiredPose());
    const bool converged = end != "diverged" && end != "no_matches" && end != "servo_timeout" && end != "interrupted" &&
                           artvs::judgeConverged(et, er, et0_, er0_);
    nlohmann::json r = {{"index", index_},
                        {"mode", c_.lockstep ? "lockstep" : "free"},
                        {"clock", sim_.trial.clock.toString()},
                        {"perturbed", sim_.perturb},
                        {"converged", converged},
                        {"stop_reason", end},
                        {"iterations", iterations_},
                        {"frames", frames_},
                        {"et0_cm", et0_},
                        {"er0_deg", er0_},
                        {"et_cm", et},
                        {"er_deg", er},
                        {"rotation_deg", rotation_deg_},
                        {"ideal_rotation_deg", artvs::idealRotationDeg(initial_, trials_->desiredPose())},
                        {"gripper_closed", gripper_closed_},
                        {"grasp_done", grasp_done_},
                        {"depth_at_close_m", std::isfinite(depth_at_close_) ? depth_at_close_ : -1.0},
                        {"final_depth_m", centreDepth()},
                        {"wall_s", ros::WallTime::now().toSec() - wall_start_}};
    if (!c_.result_path.empty()) {
      std::ofstream f(c_.result_path);
      f << r.dump() << '\n';
      if (!f) ROS_ERROR("artvs_sim_camera_node: cannot write %s", c_.result_path.c_str());
    }
    std_msgs::String s;
    s.data = r.dump();
    result_pub_.publish(s);
    ROS_INFO("artvs_sim_camera_node: trial %d ended (%s): %s", index_, end.c_str(), s.data.c_str());
    return 0;
  }

  ros::NodeHandle nh_, pnh_;
  SimNodeConfig c_;
  artvs::SimRunConfig sim_;
  std::unique_ptr<artvs::SimTrials> trials_;
  artvs::SimTrials::Setup setup_;
  int index_ = 0;
  Pose wMc_, initial_;
  double et0_ = 0, er0_ = 0;
  ros::Publisher colour_pub_, depth_pub_, info_pub_, desired_pub_, result_pub_;
  ros::Subscriber twist_sub_, roll_sub_, state_sub_, gripper_sub_;
  tf2_ros::TransformBroadcaster tf_;
  artvs::RenderedFrame last_frame_;
  geometry_msgs::TwistStamped last_twist_;
  double last_twist_wall_ = 0, wall_start_ = 0;
  bool have_twist_ = false, servo_ready_ = false, gripper_closed_ = false;
  std::optional<double> pending_roll_;
  std::map<uint64_t, nlohmann::json> states_;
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

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "artvs_sim_camera_node");
  try {
    ros::NodeHandle nh, pnh("~");
    SimCameraNode node(nh, pnh);
    const int rc = node.run();
    ros::WallDuration(0.3).sleep();  // let the latched result reach its subscribers
    return rc;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_sim_camera_node: %s\n", e.what());
    return 1;
  }
}
