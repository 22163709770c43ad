#!/bin/sh
# Install the ROS 1 (ros_comm 1.15) Python packages that Debian 12 ships, for the ibjps ROS node and its
# tests (tests/test_ros_*.py). Idempotent: returns at once when everything is installed already. Runs as
# root without sudo, with sudo otherwise. On a machine without apt-get, or where nothing can be installed,
# it says so and exits 0: the ROS tests then skip with the reason (and fail under CI=true).
#
# The packages go to /usr/lib/python3/dist-packages; ibjps appends that folder to sys.path only when it
# imports rospy (ibjps.ros._rospath), never before pip-installed packages.
set -eu

PACKAGES="python3-rosmaster python3-rospy python3-actionlib python3-nav-msgs python3-geometry-msgs
python3-move-base-msgs python3-sensor-msgs python3-rostopic python3-rosservice"

missing=""
for pkg in $PACKAGES; do
    if ! dpkg-query -W -f='${Status}\n' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $pkg"
    fi
done
if [ -z "$missing" ]; then
    echo "install-ros: ROS 1 packages already installed"
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-ros: no apt-get here; install ROS 1 (rospy, rosmaster, actionlib, nav_msgs, move_base_msgs," \
         "sensor_msgs) yourself to run the ROS tests" >&2
    exit 0
fi
if [ "$(id -u)" = 0 ]; then
    SUDO=""
elif command -v sudo >/dev/null 2>&1; then
    SUDO="sudo"
else
    echo "install-ros: not root and no sudo: cannot install$missing" >&2
    exit 0
fi

echo "install-ros: installing$missing"
export DEBIAN_FRONTEND=noninteractive
# shellcheck disable=SC2086  # word splitting of the package list is wanted
if ! $SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null 2>&1; then
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
fi
echo "install-ros: done"
