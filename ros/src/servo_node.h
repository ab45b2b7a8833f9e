#pragma once
// artvs_servo_node: the library's LiveServo behind ROS 1 topics (docs/ros.md). Colour, aligned depth and
// camera_info are synchronised by approximate time on queues of one (the newest frame only); the method runs on its
// own thread, so that the watchdog and ~stop send their zero twist at once, while it computes.
#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>

#include "artvs/live/live_servo.h"
#include "artvs/roi/roi_target.h"
#include "ros_io.h"

namespace artvs::ros_nodes {

// What one synchronised frame produced; the live node publishes it, the offline replay writes it.
struct FrameResult {
  std::optional<geometry_msgs::TwistStamped> twist;  // empty: nothing is published for this frame
  std::optional<double> alignment_roll_rad;
  bool close_gripper = false;
  nlohmann::json state;  // the state topic's JSON; null: nothing to say
  Correspondences matches;
  cv::Mat image;  // the current colour image, for the overlay
};

// The node's logic without its ROS plumbing, shared by the live node and `_bag:=` replay.
class ServoCore {
 public:
  explicit ServoCore(const ros_io::ParamLookup& param);  // reads the parameters (docs/ros.md); Error when bad
  FrameResult process(const sensor_msgs::ImageConstPtr& colour, const sensor_msgs::ImageConstPtr& depth,
                      const sensor_msgs::CameraInfoConstPtr& info);
  FrameResult fault(const std::string& reason, const ros::Time& stamp, const std::string& frame_id);
  // Desired view: from a file, a message or the last good frame. Error with the reason when unusable. Only the
  // captured frame keeps its depth, which the depth-rectified alignment needs (align_rectify): a file or a message
  // gives the image alone, and the views are then scored unrectified.
  void setDesiredFromFile(const std::string& path);
  void setDesired(const sensor_msgs::Image& image);
  void setDesired(const cv::Mat& image, const cv::Mat& depth = cv::Mat());
  void captureDesired();
  void start();
  void stop(const std::string& reason);
  void reset();
  bool running() const { return servo_->running(); }
  const cv::Mat& desiredImage() const { return desired_image_; }
  nlohmann::json stateJson(const ros::Time& stamp) const;

 private:
  std::unique_ptr<LiveServo> servo_;
  bool roi_mode_ = false;
  TargetSource roi_source_;  // where each desired image's target comes from
  TrackerKind roi_tracker_ = TrackerKind::Csrt;
  RoiTrackingParams roi_tracking_;
  bool autostart_ = false;
  bool started_once_ = false;
  double max_stamp_age_ = 0;
  cv::Mat desired_image_, last_image_, last_depth_;          // last_depth_: metres, last_image_'s size
  sensor_msgs::ImageConstPtr last_colour_, last_depth_msg_;  // own the last frame's pixels when they were not copied
  ros::Time last_stamp_;
};

class ServoNode {
 public:
  ServoNode(ros::NodeHandle nh, ros::NodeHandle private_nh);
  ~ServoNode();
  void shutdown();  // stops the method thread and publishes a last zero twist
  ServoNode(const ServoNode&) = delete;
  ServoNode& operator=(const ServoNode&) = delete;

 private:
  using SyncPolicy =
      message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image, sensor_msgs::CameraInfo>;
  void onFrame(const sensor_msgs::ImageConstPtr& colour, const sensor_msgs::ImageConstPtr& depth,
               const sensor_msgs::CameraInfoConstPtr& info);
  void onWatchdog(const ros::WallTimerEvent&);
  void publish(const FrameResult& result);         // with publish_mutex_ held
  void publishZeroNow(const std::string& reason);  // with publish_mutex_ held; touches no core_ state
  void raise(const std::string& reason);           // a fault from outside the method thread
  bool trigger(std_srvs::Trigger::Response& res, const std::function<void()>& action, const std::string& what);

  ros::NodeHandle nh_, pnh_;
  ServoCore core_;
  // Two locks, so that a stop or a watchdog zero never waits for the method: core_mutex_ guards core_ (the method
  // thread holds it while it computes); publish_mutex_ guards the publishers and the fields below it. Order: core,
  // then publish; the watchdog only try-locks core.
  std::mutex core_mutex_, publish_mutex_;
  ros::CallbackQueue frame_queue_;
  ros::NodeHandle frames_nh_;
  message_filters::Subscriber<sensor_msgs::Image> colour_sub_, depth_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  message_filters::Synchronizer<SyncPolicy> sync_;
  ros::Subscriber colour_seen_, depth_seen_, info_seen_, desired_sub_;
  ros::Publisher cmd_pub_, state_pub_, debug_pub_, roll_pub_, gripper_pub_;
  std::vector<ros::ServiceServer> services_;
  ros::WallTimer watchdog_;
  double timeout_s_ = 0.5;
  double gripper_close_value_ = 1.0;
  std::atomic<double> colour_wall_{0}, depth_wall_{0}, info_wall_{0}, frame_wall_{0};
  std::string frame_id_ = "camera_color_optical_frame";
  bool faulted_ = false;
  nlohmann::json last_state_;  // the state last published, for a zero sent while the method computes
  std::string pending_fault_;  // a fault raised while the method computed: applied to the run when it returns
  // ~stop called and the run not stopped yet: every frame until then ends in a zero (with publish_mutex_ held). A
  // frame that takes the core before the service does must not send a command after the stop's zero.
  bool stopping_ = false;
  std::atomic<bool> running_{false};
  double last_publish_ms_ = 0;  // serialising and sending the previous frame's twist and state
  std::thread worker_;
  std::atomic<bool> quit_{false};
};

}  // namespace artvs::ros_nodes
