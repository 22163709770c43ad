"""The one place for colours, markers and sizes of ibjps figures (the paper's conventions, Section 4).

Paper style: obstacles black, free cells white, the start a small red circle, the target a green
pentagram ("Target"), jump points grey squares, global paths red, Bezier-smoothed segments black, the
driven DWA trajectory blue, dynamic obstacles yellow.
"""

from __future__ import annotations

# ----------------------------------------------------------------- map cells
FREE = "white"
OBSTACLE = "black"
UNKNOWN = "#9e9e9e"  # cells that were "unknown" in a ROS map
GRID_LINE = "#c8c8c8"
GRID_LINE_WIDTH = 0.4
#: draw the cell borders (the "raster" look of the paper's figures) only up to this many cells a side
GRID_LINES_MAX_CELLS = 100

# ----------------------------------------------------------------- markers
START = dict(marker="o", color="red", markeredgecolor="darkred", label="Start")
GOAL = dict(marker="*", color="limegreen", markeredgecolor="darkgreen", label="Target")
#: marker size as a fraction of one cell, clipped to [MARKER_MIN_PT, MARKER_MAX_PT] points
MARKER_CELL_FRACTION = 0.9
STAR_SCALE = 1.5  # a star looks smaller than a circle of the same size
MARKER_MIN_PT = 6.0
MARKER_MAX_PT = 16.0
LABEL_FONT_SIZE = 9

# ----------------------------------------------------------------- search results (for the other viz modules)
JUMP_POINT = "#a0a0a0"
EXPANDED = "#d9d9d9"
PATH = "red"
SMOOTH_PATH = "black"
TRAJECTORY = "blue"
DYNAMIC_OBSTACLE = "gold"
PATH_WIDTH = 1.8

# ----------------------------------------------------------------- figures
FIG_INCHES = 6.0  # the longer side
DPI = 120

# ----------------------------------------------------------------- Bezier smoothing (Fig. 11)
SMOOTH_BEFORE = "blue"  # the path before smoothing (Fig. 11a, c)
SMOOTH_AFTER = "red"  # the straight parts of the smoothed path (Fig. 11b, d)
SMOOTH_CURVE = SMOOTH_PATH  # the fitted Bezier curves, black
SMOOTH_BEFORE_WIDTH = 1.2
