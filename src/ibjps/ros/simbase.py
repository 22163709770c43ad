"""A simulated robot base for ROS 1: ``cmd_vel`` in, ``odom`` out, integrating the kinematics of
:class:`ibjps.local.FourWheelDiffDrive` (the robot of the local planner and of ``ibjps.sim``).

``python -m ibjps.ros.simbase [--params FILE] [ROS arguments]``. Private parameters: ``~x``, ``~y``,
``~yaw`` (start pose, metres / rad, default 0), ``~rate`` (Hz, default 50), ``~frame_id`` (frame of the
published pose, default ``map``), ``~child_frame_id`` (``base_link``), ``~cmd_timeout`` (s, default 0.5:
without a command for that long the base stops, as real bases do). A geometry_msgs/PoseWithCovarianceStamped on
``initialpose`` (RViz's "2D Pose Estimate") puts the robot there, at rest. A command is clamped to the robot's
speed limits (:meth:`FourWheelDiffDrive.clamp`) and held until the next one. There are no obstacles: the
base drives wherever it is told.
"""

from __future__ import annotations

import argparse
import math
import sys
import threading
import time

from ibjps.local import load_config
from ibjps.ros._rospath import RosUnavailable, import_rospy
from ibjps.ros.occupancy import quaternion_from_yaw, yaw_from_quaternion

__all__ = ["main", "run"]


def run(params_file=None, argv=None) -> int:
    rospy = import_rospy()
    # lazy: ROS message packages, importable only once import_rospy has found ROS 1 (an optional install)
    from geometry_msgs.msg import PoseWithCovarianceStamped, Twist
    from nav_msgs.msg import Odometry

    robot, _ = load_config(params_file)
    rospy.init_node("ibjps_sim_base", argv=argv)
    pose = [float(rospy.get_param("~x", 0.0)), float(rospy.get_param("~y", 0.0)),
            float(rospy.get_param("~yaw", 0.0))]
    rate_hz = float(rospy.get_param("~rate", 50.0))
    frame_id = str(rospy.get_param("~frame_id", "map"))
    child = str(rospy.get_param("~child_frame_id", "base_link"))
    timeout = float(rospy.get_param("~cmd_timeout", 0.5))
    lock = threading.Lock()
    cmd = {"v": 0.0, "w": 0.0, "t": -math.inf}

    def on_cmd(msg):
        v, w = float(msg.linear.x), float(msg.angular.z)
        if not (math.isfinite(v) and math.isfinite(w)):
            rospy.logwarn_throttle(5.0, f"sim base: ignoring a non-finite cmd_vel ({v}, {w})")
            return
        v, w = robot.clamp(v, w)
        with lock:
            cmd.update(v=v, w=w, t=time.monotonic())

    def on_initial_pose(msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        try:
            new = [float(p.x), float(p.y), yaw_from_quaternion(q.x, q.y, q.z, q.w)]
        except ValueError:
            new = [math.nan]
        if not all(math.isfinite(c) for c in new):
            rospy.logwarn("sim base: ignoring a non-finite initial pose")
            return
        with lock:
            reset.append(new)
            cmd.update(v=0.0, w=0.0, t=-math.inf)
        rospy.loginfo(f"sim base: robot placed at {new}")

    reset = []
    pub = rospy.Publisher("odom", Odometry, queue_size=1)
    rospy.Subscriber("cmd_vel", Twist, on_cmd, queue_size=1)
    rospy.Subscriber("initialpose", PoseWithCovarianceStamped, on_initial_pose, queue_size=1)
    rate = rospy.Rate(rate_hz)
    last = time.monotonic()
    while not rospy.is_shutdown():
        now = time.monotonic()
        dt, last = now - last, now
        with lock:
            v, w = (cmd["v"], cmd["w"]) if now - cmd["t"] <= timeout else (0.0, 0.0)
            if reset:
                pose, v, w, dt = reset.pop(), 0.0, 0.0, 0.0
                reset.clear()
        pose = list(robot.integrate(pose, v, w, dt))
        odom = Odometry()
        odom.header.stamp = rospy.Time.now()
        odom.header.frame_id = frame_id
        odom.child_frame_id = child
        odom.pose.pose.position.x, odom.pose.pose.position.y = pose[0], pose[1]
        q = odom.pose.pose.orientation
        q.x, q.y, q.z, q.w = quaternion_from_yaw(pose[2])
        odom.twist.twist.linear.x, odom.twist.twist.angular.z = v, w
        pub.publish(odom)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m ibjps.ros.simbase", description=__doc__.split("\n\n")[0])
    parser.add_argument("--params", metavar="FILE", help="robot parameters (YAML, ibjps.local's names)")
    args = parser.parse_args([a for a in argv[1:] if ":=" not in a])
    try:
        return run(args.params, [argv[0], *[a for a in argv[1:] if ":=" in a]])
    except (RosUnavailable, ValueError, OSError) as exc:
        print(f"ibjps: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
