"""Occupancy grids: the :class:`GridMap` type, map formats, inflation and clearance."""

from ibjps.grid.gridmap import MAX_CELLS, GridMap

__all__ = ["GridMap", "MAX_CELLS"]
