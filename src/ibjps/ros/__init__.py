"""ROS integration: OccupancyGrid <-> GridMap (:mod:`ibjps.ros.occupancy`, no ROS import), maps from bags
(:mod:`ibjps.ros.bag`, the ``rosbags`` package), and the ROS 1 navigation node (:mod:`ibjps.ros.node`,
needs rospy; see ``docs/ros.md``).

Importing this package imports no ROS module. :class:`RosUnavailable` (raised when ROS 1 cannot be imported)
and :func:`import_rospy` are public here for the other layers (the CLI); they live in ``ibjps.ros._rospath``.
"""

from ibjps.ros._rospath import RosUnavailable, import_rospy
from ibjps.ros.occupancy import grid_from_msg, grid_from_occupancy, occupancy_from_grid, to_msg

__all__ = ["RosUnavailable", "grid_from_msg", "grid_from_occupancy", "import_rospy", "occupancy_from_grid", "to_msg"]
