"""The exceptions ibjps raises for bad user input.

Both derive from ``ValueError`` so that ``except ValueError`` keeps working for callers that do not care
which kind of input was wrong. The CLI turns them into one line on stderr and exit code 2.
"""

from __future__ import annotations

import os


class MapFormatError(ValueError):
    """A map, scenario or configuration file that cannot be read.

    ``path`` is the file and ``line`` the 1-based line number where the problem was found (``None`` when
    the problem is not tied to one line, e.g. an image that cannot be decoded).
    """

    def __init__(self, path: str | os.PathLike | None, message: str, line: int | None = None):
        self.path = None if path is None else os.fspath(path)
        self.line = line
        self.reason = message
        where = self.path if self.path is not None else "<input>"
        if line is not None:
            where = f"{where}:{line}"
        super().__init__(f"{where}: {message}")


class CellError(ValueError):
    """A start, goal or other cell that is off the map or inside an obstacle."""
