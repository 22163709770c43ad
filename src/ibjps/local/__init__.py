"""Local planning: the 4WD differential robot (Eq. 7), the Dynamic Window Approach (Eq. 8) and the
navigator that combines them with the global planner, replanning and recovery."""

from ibjps.local.costmap import LocalMap
from ibjps.local.dwa import DWAPlanner, DWAResult
from ibjps.local.navigator import GlobalPath, NavCommand, Navigator, resample_polyline
from ibjps.local.params import DEFAULT_PARAMS_FILE, DWAParams, config_from_dict, default_params_yaml, load_config
from ibjps.local.robot import FourWheelDiffDrive, wrap_angle

__all__ = ["DEFAULT_PARAMS_FILE", "DWAParams", "DWAPlanner", "DWAResult", "FourWheelDiffDrive", "GlobalPath",
           "LocalMap", "NavCommand", "Navigator", "config_from_dict", "default_params_yaml", "resample_polyline",
           "load_config", "wrap_angle"]
