"""Map file formats: ``load_map`` / ``save_map`` dispatch on the file extension.

(Stub: filled in by the formats work.)
"""

from __future__ import annotations


def load_map(path, **options):
    raise NotImplementedError


def save_map(grid, path, **options):
    raise NotImplementedError
