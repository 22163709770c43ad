"""``ibjps ros``: run the ROS 1 navigation node (``move_base`` compatible; see ``docs/ros.md``)."""

from __future__ import annotations

import argparse
import sys

from ibjps.cli._core import EXIT_USER_ERROR, PROG, command
from ibjps.ros import RosUnavailable

_ROS_DESCRIPTION = """\
Run the ibjps ROS 1 navigation node, a drop-in for move_base: it subscribes
map, odom and (optionally) scan, offers ~make_plan (nav_msgs/GetPlan) and the
move_base action (move_base_msgs/MoveBaseAction), accepts
move_base_simple/goal, and publishes ~plan and cmd_vel. The global plan is
I-BJPS + Bezier smoothing, the local planner the DWA.

Parameters: the planner defaults, then --params FILE (YAML: the names of
ibjps/local/default_params.yaml plus the node's own, see docs/ros.md), then
the node's private ROS parameters (~name). Trailing NAME:=VALUE arguments are
ROS remappings (e.g. map:=/static_map __name:=nav).

Needs ROS 1 (rospy): sh tools/install-ros.sh on Debian 12. The same node runs
as 'python -m ibjps.ros1'."""


def _ros_args(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("--params", metavar="FILE", help="YAML file of parameters (see docs/ros.md)")
    p.add_argument("--name", default="move_base", help="node name (default: move_base, as the node it replaces)")
    p.add_argument("remappings", nargs="*", metavar="NAME:=VALUE", help="ROS remapping arguments")


@command("ros", help="run the ROS 1 navigation node (move_base compatible)", args=_ros_args,
         description=_ROS_DESCRIPTION)
def cmd_ros(args) -> int:
    from ibjps.ros.node import run  # lazy: the node loads the local planner (scipy); ibjps --help need not

    bad = [a for a in args.remappings if ":=" not in a]
    if bad:
        raise ValueError(f"unexpected argument(s) {' '.join(bad)}: only NAME:=VALUE remappings may follow the options")
    if args.params is not None:
        with open(args.params, encoding="utf-8"):  # a missing file is a user error before ROS starts
            pass
    try:
        return run(args.params, [sys.argv[0] if sys.argv else PROG, *args.remappings], name=args.name)
    except RosUnavailable as exc:
        print(f"{PROG}: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return EXIT_USER_ERROR
