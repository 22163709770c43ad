"""Figures in the paper's style (matplotlib, off-screen only; imported lazily inside the functions).

``style`` holds the colours and markers; ``maps`` draws occupancy grids with start and target.
"""

from ibjps.viz.maps import draw_map, new_figure, save_map_png

__all__ = ["draw_map", "new_figure", "save_map_png"]
