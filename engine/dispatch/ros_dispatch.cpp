#include "dispatch/ros_dispatch.h"

#include <algorithm>
#include <cstdio>

#include <ros/ros.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "core/errors.h"
#include "core/format.h"
#include "rosgraph/ros_master.h"

namespace grasp::dispatch {
namespace {

std::string pointLine(std::size_t i, const robot::Waypoint& w, double t_s) {
    std::string s = "  point " + std::to_string(i) + " " + w.name + " at " + formatText("%.3f", t_s) + " s: [";
    for (int j = 0; j < 6; ++j) s += (j ? " " : "") + formatText("%.4f", w.q[j]);
    return s + "] rad";
}

}  // namespace


DispatchReport dispatchToRos(const robot::Plan& plan, const RosDispatchOptions& options) {
    checkDispatchable(plan, options);

    const std::string uri = rosgraph::joinRosGraph(options.master_uri, options.master_timeout_s);
    if (!ros::master::check()) throw UnavailableError("ros: the ROS master at " + uri + " stopped answering");

    const std::string topic = controllerTopic(plan.arm);
    trajectory_msgs::JointTrajectory msg;
    msg.header.stamp = ros::Time(0);  // start on receipt
    msg.joint_names = robotJointNames(plan.arm);
    for (std::size_t i = 0; i < plan.waypoints.size(); ++i) {
        const robot::Waypoint& w = plan.waypoints[i];
        trajectory_msgs::JointTrajectoryPoint p;
        p.positions.assign(w.q.data(), w.q.data() + 6);
        p.time_from_start = ros::Duration(sentTime(plan, i, options));
        msg.points.push_back(p);
    }

    ros::NodeHandle nh;
    ros::Publisher pub = nh.advertise<trajectory_msgs::JointTrajectory>(topic, 1, /*latch=*/true);
    if (!pub) throw UnavailableError("ros: cannot advertise " + topic + " on " + uri);
    const auto deadline = ros::WallTime::now() + ros::WallDuration(options.subscriber_timeout_s);
    while (pub.getNumSubscribers() == 0) {
        if (ros::WallTime::now() > deadline || !ros::ok()) {
            pub.shutdown();
            throw UnavailableError("ros: no subscriber on " + topic + " at " + uri + " within " +
                                   formatText("%.1f", options.subscriber_timeout_s) +
                                   " s (is hironx_ros_bridge running?); nothing was sent");
        }
        ros::WallDuration(0.02).sleep();
    }
    const uint32_t subscribers = pub.getNumSubscribers();
    pub.publish(msg);
    ros::WallDuration(options.linger_s).sleep();
    pub.shutdown();

    DispatchReport report{"ros", {}};
    const std::size_t n = plan.waypoints.size();
    report.lines.push_back("ros: " + topic + " on " + uri + " (" + std::to_string(subscribers) +
                           (subscribers == 1 ? " subscriber" : " subscribers") +
                           "): trajectory_msgs/JointTrajectory, " + std::to_string(n) + " points for " +
                           msg.joint_names.front() + "..5 over " + formatText("%.3f", sentTime(plan, n - 1, options)) +
                           " s (lead-in " + formatText("%.3f", options.lead_in_s) + " s to the start pose)");
    for (std::size_t i = 0; i < n; ++i)
        report.lines.push_back(pointLine(i, plan.waypoints[i], sentTime(plan, i, options)));
    std::string hand = "hand: not sent (the hand has no ROS controller on HIRO; use the file target's script):";
    for (std::size_t i = 0; i < n; ++i) {
        const robot::Waypoint& w = plan.waypoints[i];
        if (i == 0 || w.gripper_width_m != plan.waypoints[i - 1].gripper_width_m)
            hand += " " + formatText("%.1f", 1000.0 * w.gripper_width_m) + " mm at " + w.name + " (" +
                    formatText("%.3f", sentTime(plan, i, options)) + " s);";
    }
    hand.pop_back();
    report.lines.push_back(hand);
    return report;
}

}  // namespace grasp::dispatch
