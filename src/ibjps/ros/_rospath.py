"""Importing ROS 1 (rospy, actionlib, the message packages) from Debian's packages into this Python.

Debian 12 ships ROS 1 (ros_comm 1.15) as ``python3-rospy`` etc. under ``/usr/lib/python3/dist-packages``,
which a pyenv/venv CPython 3.11 does not search. :func:`import_rospy` **appends** that folder to
``sys.path`` -- and only when rospy is not importable already -- so every pip-installed package keeps
precedence (prepending it, or putting it on ``PYTHONPATH``, lets Debian's older copies such as ``cffi``
shadow pip's). Install pip dependencies before this runs, or pip may think Debian's copies satisfy them.
``sh tools/install-ros.sh`` installs the Debian packages.
"""

from __future__ import annotations

import importlib
import os
import sys

DEBIAN_DIST_PACKAGES = "/usr/lib/python3/dist-packages"
#: the modules the node needs (each from its own Debian package)
REQUIRED = ("rospy", "actionlib", "nav_msgs.msg", "nav_msgs.srv", "geometry_msgs.msg", "sensor_msgs.msg",
            "move_base_msgs.msg")
INSTALL_HINT = ("install ROS 1 with 'sh tools/install-ros.sh' (Debian 12: apt-get install python3-rospy "
                "python3-rosmaster python3-actionlib python3-nav-msgs python3-geometry-msgs "
                "python3-move-base-msgs python3-sensor-msgs)")


class RosUnavailable(ImportError):
    """ROS 1 cannot be imported; the message says what is missing and how to install it."""


def import_rospy():
    """Import and return ``rospy`` (checking the other modules the node needs), appending Debian's
    dist-packages to ``sys.path`` if needed. Raises :class:`RosUnavailable`."""
    try:
        for name in REQUIRED:
            importlib.import_module(name)
    except ImportError:
        if os.path.isdir(DEBIAN_DIST_PACKAGES) and DEBIAN_DIST_PACKAGES not in sys.path:
            sys.path.append(DEBIAN_DIST_PACKAGES)  # appended: pip's packages stay first
        for name in REQUIRED:
            try:
                importlib.import_module(name)
            except ImportError as exc:
                raise RosUnavailable(f"ROS 1 is not available ({name}: {exc}); {INSTALL_HINT}") from None
    return importlib.import_module("rospy")


def ros_available() -> tuple[bool, str]:
    """``(True, "")`` when ROS 1 imports (see :func:`import_rospy`), else ``(False, reason)``."""
    try:
        import_rospy()
    except RosUnavailable as exc:
        return False, str(exc)
    return True, ""
