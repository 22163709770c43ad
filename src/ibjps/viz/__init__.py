"""Figures in the paper's style (matplotlib, off-screen only; imported lazily inside the functions).

``style`` holds the colours and markers; ``maps`` draws occupancy grids with start and target; ``paths``
draws a planning result (searched cells, path) on top.
"""

from ibjps.viz.maps import draw_map, new_figure, save_map_png
from ibjps.viz.paths import draw_plan, plan_title, save_plan_panels, save_plan_png
from ibjps.viz.smoothing import draw_smoothing, save_smoothing_png

__all__ = [
    "draw_map", "draw_plan", "draw_smoothing", "new_figure", "plan_title", "save_map_png", "save_plan_panels",
    "save_plan_png", "save_smoothing_png",
]
