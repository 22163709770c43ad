"""ibjps: I-BJPS global planning, Bezier smoothing and DWA local planning on occupancy grids.

The public API lives here; everything else is reachable through its layer (``ibjps.grid``,
``ibjps.search``, ``ibjps.path``, ...).
"""

from ibjps import _numba_cache  # noqa: F401  (first: sets the kernel cache before any kernel is defined)
from ibjps import maps as maps
from ibjps._version import __version__
from ibjps.errors import CellError, MapFormatError
from ibjps.grid import GridMap
from ibjps.grid.formats import load_map, save_map
from ibjps.grid.formats.scenarios import Scenario, load_scenarios
from ibjps.path.smooth import SmoothPath, smooth
from ibjps.planner import Planner, plan
from ibjps.result import PlanResult
from ibjps.ros import bag as _bag  # noqa: F401  (registers the bag loader with load_map; no rosbags import)
from ibjps.search.presets import algorithm_names

__all__ = [
    "__version__",
    "CellError",
    "GridMap",
    "MapFormatError",
    "Scenario",
    "load_map",
    "plan",
    "Planner",
    "PlanResult",
    "algorithm_names",
    "load_scenarios",
    "save_map",
    "smooth",
    "SmoothPath",
]
