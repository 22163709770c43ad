"""``python -m ibjps.ros1 [--params FILE] [ROS arguments]``: the ROS 1 navigation node (``move_base``
compatible), the same as ``ibjps ros``. The node lives in :mod:`ibjps.ros.node`; see ``docs/ros.md``."""

from ibjps.ros.node import main, run

__all__ = ["main", "run"]

if __name__ == "__main__":
    raise SystemExit(main())
