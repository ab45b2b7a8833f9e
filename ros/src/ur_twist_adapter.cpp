// artvs_ur_twist_adapter: camera-frame TwistStamped (the servo node's ~cmd_vel) -> base-frame geometry_msgs/Twist of
// the tool point, the command ur_robot_driver's twist_controller reads (/twist_controller/command). The frames come
// from tf2: base <- camera for the rotation, base <- tool for the point whose velocity is commanded (LIVE.md
// "Changing a twist's frame"). A missing transform, a non-finite input or silence on the input gives a zero twist.
#include <cmath>
#include <cstdio>

#include <geometry_msgs/Twist.h>
#include <geometry_msgs/TwistStamped.h>
#include <ros/ros.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_ros/transform_listener.h>

#include "artvs/core/error.h"
#include "artvs/live/twist_frame.h"
#include "artvs/live/twist_safety.h"
#include "ros_io.h"

namespace {

class UrTwistAdapter {
 public:
  UrTwistAdapter(ros::NodeHandle nh, ros::NodeHandle pnh) : listener_(buffer_) {
    const artvs::node::ParamLookup p = artvs::ros_io::privateParams(pnh);
    base_frame_ = artvs::ros_io::param(p, "base_frame", "base");
    tool_frame_ = artvs::ros_io::param(p, "tool_frame", "tool0");
    timeout_ = artvs::ros_io::param(p, "timeout", 0.5);
    max_linear_ = artvs::ros_io::param(p, "max_linear", 0.25);
    max_angular_ = artvs::ros_io::param(p, "max_angular", 1.0);
    if (!(timeout_ > 0) || !(max_linear_ > 0) || !(max_angular_ > 0))
      throw artvs::Error("~timeout, ~max_linear and ~max_angular must be > 0");
    const std::string output = artvs::ros_io::param(p, "output_topic", "/twist_controller/command");
    pub_ = nh.advertise<geometry_msgs::Twist>(output, 1);
    sub_ = nh.subscribe("cmd_vel", 1, &UrTwistAdapter::onTwist, this);
    watchdog_ = nh.createWallTimer(ros::WallDuration(timeout_ / 5), &UrTwistAdapter::onWatchdog, this);
  }
  void publishZero() { pub_.publish(geometry_msgs::Twist()); }

 private:
  void onTwist(const geometry_msgs::TwistStamped::ConstPtr& m) {
    last_input_ = ros::WallTime::now().toSec();
    zero_sent_ = false;
    const artvs::Twist v_c = artvs::ros_io::twistOf(m->twist);
    if (!v_c.allFinite()) {
      ROS_ERROR_THROTTLE(1, "artvs_ur_twist_adapter: non-finite twist: zero sent");
      return publishZero();
    }
    try {
      // Latest transforms: the extrinsics are static and the arm's motion within one command period is small.
      const Eigen::Isometry3d bMc =
          tf2::transformToEigen(buffer_.lookupTransform(base_frame_, m->header.frame_id, ros::Time(0)));
      const Eigen::Isometry3d bMt =
          tf2::transformToEigen(buffer_.lookupTransform(base_frame_, tool_frame_, ros::Time(0)));
      const artvs::Twist v_b =
          artvs::saturateTwist(artvs::twistAtPoint(v_c, bMc, bMt.translation()), max_linear_, max_angular_);
      geometry_msgs::Twist out;
      out.linear.x = v_b[0], out.linear.y = v_b[1], out.linear.z = v_b[2];
      out.angular.x = v_b[3], out.angular.y = v_b[4], out.angular.z = v_b[5];
      pub_.publish(out);
    } catch (const tf2::TransformException& e) {
      ROS_ERROR_THROTTLE(1, "artvs_ur_twist_adapter: %s: zero sent", e.what());
      publishZero();
    }
  }
  void onWatchdog(const ros::WallTimerEvent&) {
    if (last_input_ > 0 && !zero_sent_ && ros::WallTime::now().toSec() - last_input_ > timeout_) {
      ROS_WARN("artvs_ur_twist_adapter: no command for %.2f s: zero sent", timeout_);
      publishZero();
      zero_sent_ = true;
    }
  }

  tf2_ros::Buffer buffer_;
  tf2_ros::TransformListener listener_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  ros::WallTimer watchdog_;
  std::string base_frame_, tool_frame_;
  double timeout_ = 0.5, max_linear_ = 0.25, max_angular_ = 1.0, last_input_ = 0;
  bool zero_sent_ = false;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "artvs_ur_twist_adapter");
  try {
    ros::NodeHandle nh, pnh("~");
    UrTwistAdapter adapter(nh, pnh);
    ros::spin();
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "artvs_ur_twist_adapter: %s\n", e.what());
    return 1;
  }
}
