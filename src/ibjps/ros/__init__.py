"""ROS integration: OccupancyGrid <-> GridMap (:mod:`ibjps.ros.occupancy`, no ROS import), maps from bags
(:mod:`ibjps.ros.bag`, the ``rosbags`` package), and the ROS 1 navigation node (:mod:`ibjps.ros.node`,
needs rospy; see ``docs/ros.md``).

Importing this package imports no ROS module.
"""

from ibjps.ros.occupancy import grid_from_msg, grid_from_occupancy, occupancy_from_grid, to_msg

__all__ = ["grid_from_msg", "grid_from_occupancy", "occupancy_from_grid", "to_msg"]
