"""``ibjps ros``: argument and environment errors are one line and exit code 2 (the node itself is tested
against a real rosmaster in test_ros_node.py)."""

from __future__ import annotations

import ibjps.ros.node
from clihelp import assert_user_error, run
from ibjps.ros._rospath import RosUnavailable


def test_missing_params_file(capsys, tmp_path):
    code, _, err = run(capsys, "ros", "--params", tmp_path / "absent.yaml")
    assert_user_error(code, err, "absent.yaml")


def test_only_remappings_after_the_options(capsys):
    code, _, err = run(capsys, "ros", "map:=/static_map", "oops")
    assert_user_error(code, err, "oops", "NAME:=VALUE")


def test_without_ros_installed(capsys, monkeypatch):
    seen = {}

    def fake_run(params_file=None, argv=None, name="move_base"):
        seen.update(params=params_file, argv=argv, name=name)
        raise RosUnavailable("ROS 1 is not available (rospy: No module named 'rospy');\n install it")

    monkeypatch.setattr(ibjps.ros.node, "run", fake_run)
    code, _, err = run(capsys, "ros", "--name", "nav", "map:=/m")
    assert_user_error(code, err, "ROS 1 is not available", "install it")
    assert seen["name"] == "nav" and seen["argv"][1:] == ["map:=/m"]
