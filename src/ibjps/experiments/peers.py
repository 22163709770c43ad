"""Adapters for the Python path-planning peers, each configured as close to our movement model as it allows.

Our model: 8-connected, cardinal step 1, diagonal sqrt(2), no corner cutting (a diagonal step needs both
cardinal cells beside it free). How each peer is set up (``shared/anchors/python-peers.md`` lists the same
configurations):

* ``tcod``: ``tcod.path.CustomGraph`` with 8 edges, costs 10000/14142, each diagonal edge gated by a
  per-direction condition array (both cardinal cells free, read at the source cell), octile heuristic (A*).
  Graph and ``Pathfinder`` are built once per map; a query is ``clear`` + ``add_root`` + ``path_to``.
  Optimal under our model.
* ``pyastar2d``: ``astar_path(..., allow_diagonal=True)``. It cuts corners and charges 1 per diagonal: it
  cannot be configured to our model, so most of its paths are invalid here; reported as they are.
* ``pathfinding``: ``AStarFinder`` (optimal) and ``BiAStarFinder`` (not optimal) with
  ``DiagonalMovement.only_when_no_obstacle``; one ``Grid`` per map, ``grid.cleanup()`` inside each timed query.
* ``pmp``: python-motion-planning 2.x JPS. Not installed by any extra of this project but ``bench-pmp`` (it
  pulls about 1.3 GB); the adapter follows its 2.x API and has not been run here.

A peer's answer is its dense cell path; its validity and length are judged by the caller under our model
(:func:`ibjps.path.validity.check_cells`), never taken from the peer. Times are end to end per query.

Each peer library is imported when its adapter is built (lazy: they are optional, the ``bench`` extra).
"""

from __future__ import annotations

import inspect
import time
from dataclasses import dataclass

import numpy as np

from ibjps.experiments._deps import require
from ibjps.path.validity import densify

#: peer name -> the module it needs
PEER_MODULES = {"tcod": "tcod", "pyastar2d": "pyastar2d", "pathfinding": "pathfinding",
                "pmp": "python_motion_planning"}
PEER_NAMES = tuple(PEER_MODULES)
_INSTALL = {
    "pmp": "it is deliberately not part of the 'bench' extra (about 1.3 GB): pip install 'ibjps[bench-pmp]'",
}


def check_peers(names) -> tuple[str, ...]:
    """The peer names, checked: ``ValueError`` for an unknown one, ``MissingDependencyError`` when its package
    is not installed."""
    out = []
    for name in names:
        if name not in PEER_MODULES:
            raise ValueError(f"unknown peer {name!r}; choose from: {', '.join(PEER_NAMES)}")
        require(PEER_MODULES[name], f"peer {name!r}",
                _INSTALL.get(name, "install the peers with: pip install 'ibjps[bench]'"))
        if name not in out:
            out.append(name)
    return tuple(out)


@dataclass(frozen=True)
class PeerAnswer:
    """What one peer query returned: its dense path (``None`` when it found none) and its wall time."""

    found: bool
    cells: np.ndarray | None
    wall_s: float
    #: the part of ``wall_s`` spent resetting the peer's state (pathfinding's ``cleanup``), when separate
    reset_s: float | None = None


class Peer:
    """One peer library on one map. ``optimal``: its lengths are checked against the scenario's optimum
    (what it claims); ``corner_cutting``: what its own movement model allows (for the notes)."""

    name = "peer"
    note = ""
    optimal = True
    corner_cutting = False
    build_s = 0.0

    def query(self, start, goal) -> PeerAnswer:  # pragma: no cover - interface
        raise NotImplementedError


class TcodPeer(Peer):
    name = "tcod"
    note = "CustomGraph, condition arrays for no corner cutting, costs 10000/14142, A* (octile)"

    def __init__(self, blocked: np.ndarray):
        import tcod.path

        t0 = time.perf_counter()
        h, w = blocked.shape
        free = ~np.asarray(blocked, dtype=bool)
        cost = free.astype(np.int8)  # cost of moving *into* a cell; 0 = blocked
        pad = np.zeros((h + 2, w + 2), dtype=bool)
        pad[1:-1, 1:-1] = free
        graph = tcod.path.CustomGraph((h, w))
        for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            graph.add_edge((dy, dx), 10000, cost=cost)
        for dy, dx in ((-1, -1), (-1, 1), (1, -1), (1, 1)):
            # read at the source cell (y, x): both (y + dy, x) and (y, x + dx) must be free
            cond = pad[1 + dy:1 + dy + h, 1:1 + w] & pad[1:1 + h, 1 + dx:1 + dx + w]
            graph.add_edge((dy, dx), 14142, cost=cost, condition=cond.astype(np.int8))
        graph.set_heuristic(cardinal=10000, diagonal=14142)
        self.pf = tcod.path.Pathfinder(graph)
        self.build_s = time.perf_counter() - t0

    def query(self, start, goal) -> PeerAnswer:
        pf = self.pf
        (sx, sy), (gx, gy) = start, goal
        t0 = time.perf_counter()
        pf.clear()
        pf.add_root((sy, sx))
        path = pf.path_to((gy, gx))
        wall = time.perf_counter() - t0
        cells = np.asarray(path, dtype=np.int64).reshape(-1, 2)[:, ::-1]
        found = len(cells) > 0 and tuple(cells[-1]) == (gx, gy) and (len(cells) > 1 or tuple(start) == tuple(goal))
        return PeerAnswer(bool(found), cells if found else None, wall)


class Pyastar2dPeer(Peer):
    name = "pyastar2d"
    note = "allow_diagonal=True: corner cutting, diagonal cost 1 (cannot be set to our model)"
    corner_cutting = True

    def __init__(self, blocked: np.ndarray):
        import pyastar2d

        self._astar = pyastar2d.astar_path
        t0 = time.perf_counter()
        self.weights = np.where(blocked, np.inf, 1.0).astype(np.float32)
        self.build_s = time.perf_counter() - t0

    def query(self, start, goal) -> PeerAnswer:
        (sx, sy), (gx, gy) = start, goal
        t0 = time.perf_counter()
        path = self._astar(self.weights, (sy, sx), (gy, gx), allow_diagonal=True)
        wall = time.perf_counter() - t0
        if path is None:
            return PeerAnswer(False, None, wall)
        return PeerAnswer(True, np.asarray(path, dtype=np.int64)[:, ::-1], wall)


def pathfinding_grid(blocked: np.ndarray):
    """(pathfinding ``Grid`` of the map, seconds it took to build)."""
    from pathfinding.core.grid import Grid

    t0 = time.perf_counter()
    g = Grid(matrix=(~np.asarray(blocked, dtype=bool)).astype(np.int8).tolist())
    return g, time.perf_counter() - t0


class PathfindingPeer(Peer):
    """``finder`` is ``"AStarFinder"`` or ``"BiAStarFinder"``; ``grid`` a :func:`pathfinding_grid` (the two
    finders may share one: each query resets it)."""

    FINDERS = ("AStarFinder", "BiAStarFinder")

    def __init__(self, blocked: np.ndarray, finder: str = "AStarFinder", grid=None, build_s: float | None = None):
        from pathfinding.core.diagonal_movement import DiagonalMovement
        from pathfinding.finder.a_star import AStarFinder
        from pathfinding.finder.bi_a_star import BiAStarFinder

        cls = {"AStarFinder": AStarFinder, "BiAStarFinder": BiAStarFinder}[finder]
        self.name = f"pathfinding.{finder}"
        self.optimal = finder == "AStarFinder"
        self.note = "DiagonalMovement.only_when_no_obstacle" + (
            "" if self.optimal else "; bidirectional, not optimal")
        if grid is None:
            grid, build_s = pathfinding_grid(blocked)
        self.grid = grid
        self.build_s = build_s or 0.0
        self.finder = cls(diagonal_movement=DiagonalMovement.only_when_no_obstacle)

    def query(self, start, goal) -> PeerAnswer:
        g = self.grid
        (sx, sy), (gx, gy) = start, goal
        t0 = time.perf_counter()
        g.cleanup()
        t1 = time.perf_counter()
        path, _runs = self.finder.find_path(g.node(sx, sy), g.node(gx, gy), g)
        wall = time.perf_counter() - t0
        cells = np.array([(p.x, p.y) if hasattr(p, "x") else tuple(p) for p in path], dtype=np.int64).reshape(-1, 2)
        found = len(cells) > 0
        return PeerAnswer(found, cells if found else None, wall, reset_s=t1 - t0)


class PmpPeer(Peer):
    """python-motion-planning 2.x JPS (``Grid(bounds, type_map)`` indexed ``[x, y]``,
    ``JPS(map_, start, goal).plan()``). ``strict_collision=True`` (no corner cutting, as the anchor table was
    measured) is passed where the installed version's constructors accept it; the note says whether it was."""

    name = "pmp.JPS"

    def __init__(self, blocked: np.ndarray):
        from python_motion_planning.common import TYPES, Grid
        from python_motion_planning.path_planner import JPS

        t0 = time.perf_counter()
        h, w = blocked.shape
        type_map = np.where(np.asarray(blocked, dtype=bool).T, TYPES.OBSTACLE, TYPES.FREE).astype(np.int8)
        grid_kw = {"strict_collision": True} if _accepts(Grid, "strict_collision") else {}
        self.map = Grid(bounds=[[0, w], [0, h]], type_map=type_map, **grid_kw)
        self.cls = JPS
        self.kw = {"strict_collision": True} if _accepts(JPS, "strict_collision") else {}
        strict = bool(grid_kw or self.kw)
        self.note = ("python-motion-planning JPS (pure Python, very slow); "
                     + ("strict_collision=True" if strict else "strict_collision not accepted: its default model"))
        self.build_s = time.perf_counter() - t0

    def query(self, start, goal) -> PeerAnswer:
        t0 = time.perf_counter()
        planner = self.cls(map_=self.map, start=tuple(start), goal=tuple(goal), **self.kw)
        path, info = planner.plan()
        wall = time.perf_counter() - t0
        ok = bool(info.get("success")) if isinstance(info, dict) else bool(path)
        if not ok or path is None or len(path) == 0:
            return PeerAnswer(False, None, wall)
        pts = np.rint(np.asarray(path, dtype=float)).astype(np.int64)
        return PeerAnswer(True, densify(pts), wall)


def _accepts(cls, keyword: str) -> bool:
    try:
        return keyword in inspect.signature(cls).parameters
    except (TypeError, ValueError):
        return False


def make_peers(name: str, blocked: np.ndarray) -> list[Peer]:
    """The adapters of peer ``name`` on a map (``pathfinding`` gives two finders sharing one grid)."""
    blocked = np.asarray(blocked, dtype=bool)
    if name == "tcod":
        return [TcodPeer(blocked)]
    if name == "pyastar2d":
        return [Pyastar2dPeer(blocked)]
    if name == "pathfinding":
        grid, build = pathfinding_grid(blocked)
        return [PathfindingPeer(blocked, f, grid, build) for f in PathfindingPeer.FINDERS]
    if name == "pmp":
        return [PmpPeer(blocked)]
    raise ValueError(f"unknown peer {name!r}; choose from: {', '.join(PEER_NAMES)}")
