"""Regenerate the bundled "complex environment" maps (``complex30``, ``complex50``, ``complex80``).

The shipped artifacts are the ``.map`` files and ``bundled.json`` next to this script; this generator only
documents how they were made and lets a test check that they are reproducible::

    python src/ibjps/grid/data/make_bundled.py            # rewrite the files next to this script
    python src/ibjps/grid/data/make_bundled.py --check    # exit 1 if the shipped files differ
    python src/ibjps/grid/data/make_bundled.py --stats    # print size, blocked share, BFS steps, crossings

The maps imitate the raster maps of Section 4.1 (Figs. 8-10) of the I-BJPS paper: start near the
bottom-left, target near the top-right, dense rectangular obstacles, walls with 1-2 cell doorways, and
U-shaped traps placed on the start-target line with their mouth towards the start (a few towards the
target, for the backward search of a bidirectional planner), so that a greedy search walks into them.

Everything is deterministic: the random numbers come from a SplitMix64 generator written out below (not
``numpy.random`` or ``random``, whose streams are not promised to stay the same across versions), and
every obstacle is accepted only if the free cells stay one 4-connected region.

Only numpy and scipy are needed; the script does not import ibjps.
"""

from __future__ import annotations

import argparse
import heapq
import json
import sys
from collections import deque
from pathlib import Path

import numpy as np
from scipy import ndimage

DATA_DIR = Path(__file__).resolve().parent
INDEX_FILE = "bundled.json"

_MASK64 = (1 << 64) - 1

#: One entry per map: size, seed, start / goal cells (x, y) and how much of each obstacle kind to place.
SPECS: dict[str, dict] = {
    "complex30": dict(
        size=30, seed=302029, start=(1, 28), goal=(28, 1), figure="Fig. 8",
        traps=3, goal_traps=1, trap_size=(4, 7), walls=3, wall_len=(0.35, 0.6), target=0.28,
        block_size=(1, 4),
    ),
    "complex50": dict(
        size=50, seed=502025, start=(2, 47), goal=(47, 2), figure="Fig. 9",
        traps=5, goal_traps=2, trap_size=(5, 9), walls=5, wall_len=(0.3, 0.55), target=0.28,
        block_size=(1, 5),
    ),
    "complex80": dict(
        size=80, seed=802035, start=(2, 77), goal=(77, 2), figure="Fig. 10",
        traps=8, goal_traps=3, trap_size=(6, 12), walls=9, wall_len=(0.25, 0.5), target=0.28,
        block_size=(1, 6),
    ),
}


class SplitMix64:
    """A tiny, fully specified pseudo-random generator (Steele, Lea & Flood 2014)."""

    def __init__(self, seed: int):
        self.state = seed & _MASK64

    def next64(self) -> int:
        self.state = (self.state + 0x9E3779B97F4A7C15) & _MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
        return z ^ (z >> 31)

    def randint(self, lo: int, hi: int) -> int:
        """An integer in ``lo..hi`` inclusive."""
        return lo + self.next64() % (hi - lo + 1)

    def uniform(self, lo: float, hi: float) -> float:
        return lo + (hi - lo) * (self.next64() >> 11) / float(1 << 53)

    def choice(self, seq):
        return seq[self.randint(0, len(seq) - 1)]


# --------------------------------------------------------------------------- analysis helpers
def segment_cells(start, goal, step: float = 0.02) -> list[tuple[int, int]]:
    """Cells visited by the straight segment between the centres of ``start`` and ``goal``, in order,
    sampled every ``step`` cells (consecutive duplicates removed)."""
    (x0, y0), (x1, y1) = start, goal
    n = max(1, int(np.ceil(np.hypot(x1 - x0, y1 - y0) / step)))
    t = np.linspace(0.0, 1.0, n + 1)
    xs = np.floor(x0 + t * (x1 - x0) + 0.5).astype(int)
    ys = np.floor(y0 + t * (y1 - y0) + 0.5).astype(int)
    cells: list[tuple[int, int]] = []
    for c in zip(xs.tolist(), ys.tolist(), strict=True):
        if not cells or cells[-1] != c:
            cells.append(c)
    return cells


def crossings(blocked: np.ndarray, start, goal) -> int:
    """How many separate obstacle runs the straight start-goal segment passes through."""
    count, inside = 0, False
    for x, y in segment_cells(start, goal):
        b = bool(blocked[y, x])
        if b and not inside:
            count += 1
        inside = b
    return count


def bfs_steps(blocked: np.ndarray, start, goal) -> int | None:
    """Fewest 4-connected moves from ``start`` to ``goal`` (``None`` if unreachable)."""
    h, w = blocked.shape
    dist = np.full(blocked.shape, -1, dtype=np.int64)
    sx, sy = start
    dist[sy, sx] = 0
    queue = deque([(sx, sy)])
    while queue:
        x, y = queue.popleft()
        if (x, y) == tuple(goal):
            return int(dist[y, x])
        for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
            if 0 <= nx < w and 0 <= ny < h and not blocked[ny, nx] and dist[ny, nx] < 0:
                dist[ny, nx] = dist[y, x] + 1
                queue.append((nx, ny))
    return None


def octile_length(blocked: np.ndarray, start, goal) -> float | None:
    """Shortest 8-connected path length (diagonal = sqrt 2, no cutting of obstacle corners), by Dijkstra."""
    h, w = blocked.shape
    r2 = 2**0.5
    best = {tuple(start): 0.0}
    heap = [(0.0, tuple(start))]
    while heap:
        d, (x, y) = heapq.heappop(heap)
        if (x, y) == tuple(goal):
            return d
        if d > best[(x, y)]:
            continue
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                if dx == dy == 0:
                    continue
                nx, ny = x + dx, y + dy
                if not (0 <= nx < w and 0 <= ny < h) or blocked[ny, nx]:
                    continue
                if dx and dy and (blocked[y, nx] or blocked[ny, x]):
                    continue
                nd = d + (r2 if dx and dy else 1.0)
                if nd < best.get((nx, ny), float("inf")) - 1e-12:
                    best[(nx, ny)] = nd
                    heapq.heappush(heap, (nd, (nx, ny)))
    return None


def n_components(blocked: np.ndarray) -> int:
    return int(ndimage.label(~blocked)[1])


# --------------------------------------------------------------------------- generator
class _Builder:
    def __init__(self, name: str, spec: dict):
        self.name = name
        self.spec = spec
        self.n = spec["size"]
        self.rng = SplitMix64(spec["seed"])
        self.blocked = np.zeros((self.n, self.n), dtype=bool)
        self.keep_out = np.zeros_like(self.blocked)
        for x, y in (spec["start"], spec["goal"]):
            self.keep_out[max(0, y - 1): y + 2, max(0, x - 1): x + 2] = True

    # every obstacle goes through here: reject it if it touches the start / goal surroundings or splits
    # the free space into more than one region
    def place(self, cells: np.ndarray) -> bool:
        if (cells & self.keep_out).any():
            return False
        trial = self.blocked | cells
        if n_components(trial) != 1:
            return False
        self.blocked = trial
        return True

    def rect(self, x0: int, y0: int, x1: int, y1: int) -> np.ndarray:
        """Mask of the cells with x0 <= x <= x1 and y0 <= y <= y1 (clipped to the map)."""
        m = np.zeros_like(self.blocked)
        x0, x1 = sorted((x0, x1))
        y0, y1 = sorted((y0, y1))
        x0, y0 = max(0, x0), max(0, y0)
        x1, y1 = min(self.n - 1, x1), min(self.n - 1, y1)
        if x0 <= x1 and y0 <= y1:
            m[y0: y1 + 1, x0: x1 + 1] = True
        return m

    def line_point(self, t: float) -> tuple[float, float]:
        (sx, sy), (gx, gy) = self.spec["start"], self.spec["goal"]
        return sx + t * (gx - sx), sy + t * (gy - sy)

    def trap(self, t: float, towards_start: bool) -> bool:
        """A U-shaped cup centred near the start-goal line at fraction ``t``, open towards the start
        (left or down, since the start is at the bottom-left) or towards the goal (right or up)."""
        lo, hi = self.trap_size
        rng = self.rng
        w, h = rng.randint(lo, hi), rng.randint(lo, hi)
        cx, cy = self.line_point(t)
        cx += rng.uniform(-1.5, 1.5)
        cy += rng.uniform(-1.5, 1.5)
        x0, y0 = int(round(cx - w / 2)), int(round(cy - h / 2))
        x1, y1 = x0 + w, y0 + h
        if towards_start:
            mouth = rng.choice(("left", "down"))
        else:
            mouth = rng.choice(("right", "up"))
        walls = {
            "top": self.rect(x0, y0, x1, y0),
            "bottom": self.rect(x0, y1, x1, y1),
            "left": self.rect(x0, y0, x0, y1),
            "right": self.rect(x1, y0, x1, y1),
        }
        # the mouth is the side that is left out ("down" = towards high y, i.e. the bottom side)
        missing = {"left": "left", "right": "right", "up": "top", "down": "bottom"}[mouth]
        cup = np.zeros_like(self.blocked)
        for side, m in walls.items():
            if side != missing:
                cup |= m
        # some cups get an inner lip: a short stub on the mouth side that narrows the entrance
        if rng.randint(0, 2) == 0:
            if missing in ("left", "right"):
                xs = x0 if missing == "left" else x1
                cup |= self.rect(xs, y0, xs, y0 + max(1, h // 3))
            else:
                ys = y0 if missing == "top" else y1
                cup |= self.rect(x1 - max(1, w // 3), ys, x1, ys)
        return self.place(cup)

    def wall(self) -> bool:
        """A 1-cell thick horizontal or vertical wall crossing the start-goal line, with one or two
        doorways of width 1-2."""
        rng = self.rng
        n = self.n
        length = int(round(n * rng.uniform(*self.spec["wall_len"])))
        t = rng.uniform(0.15, 0.85)
        cx, cy = self.line_point(t)
        horizontal = rng.randint(0, 1) == 0
        offset = rng.randint(-length * 2 // 3, -length // 3)
        if horizontal:
            y = int(round(cy))
            x0 = int(round(cx)) + offset
            cells = [(x, y) for x in range(x0, x0 + length)]
        else:
            x = int(round(cx))
            y0 = int(round(cy)) + offset
            cells = [(x, y) for y in range(y0, y0 + length)]
        cells = [(x, y) for x, y in cells if 0 <= x < n and 0 <= y < n]
        if len(cells) < 5:
            return False
        doors = rng.randint(1, 2)
        holes: set[int] = set()
        for _ in range(doors):
            width = rng.randint(1, 2)
            at = rng.randint(1, len(cells) - 1 - width)
            holes.update(range(at, at + width))
        m = np.zeros_like(self.blocked)
        for i, (x, y) in enumerate(cells):
            if i not in holes:
                m[y, x] = True
        return self.place(m)

    def block(self) -> bool:
        lo, hi = self.spec["block_size"]
        rng = self.rng
        w, h = rng.randint(lo, hi), rng.randint(lo, hi)
        if rng.randint(0, 3) == 0:  # an elongated shelf / partition
            if rng.randint(0, 1):
                w = rng.randint(hi, 2 * hi)
                h = rng.randint(1, 2)
            else:
                h = rng.randint(hi, 2 * hi)
                w = rng.randint(1, 2)
        x0, y0 = rng.randint(0, self.n - w), rng.randint(0, self.n - h)
        cells = self.rect(x0, y0, x0 + w - 1, y0 + h - 1)
        # most blocks keep a free ring around them, so the map reads as separate rectangles with
        # corridors between them; the rest may touch and form L / T compounds
        if rng.randint(0, 3) != 0 and (self.rect(x0 - 1, y0 - 1, x0 + w, y0 + h) & self.blocked).any():
            return False
        return self.place(cells)

    @property
    def trap_size(self):
        return self.spec["trap_size"]

    def build(self) -> np.ndarray:
        spec = self.spec
        k = spec["traps"]
        for i in range(k):
            t = (i + 1) / (k + 1)
            for _ in range(20):
                if self.trap(t + self.rng.uniform(-0.04, 0.04), towards_start=True):
                    break
        for i in range(spec["goal_traps"]):
            t = (i + 1.5) / (spec["goal_traps"] + 1.5)
            for _ in range(20):
                if self.trap(t, towards_start=False):
                    break
        placed = tries = 0
        while placed < spec["walls"] and tries < 50 * spec["walls"]:
            tries += 1
            placed += self.wall()
        tries = 0
        while self.blocked.mean() < spec["target"] and tries < 100 * self.n:
            tries += 1
            self.block()
        return self.blocked


def generate(name: str) -> np.ndarray:
    """The ``(H, W)`` bool obstacle array of bundled map ``name``."""
    return _Builder(name, SPECS[name]).build()


def describe(name: str) -> str:
    spec = SPECS[name]
    n = spec["size"]
    return (f"{n}x{n} complex environment in the style of the paper's {spec['figure']}: dense rectangular "
            f"obstacles, walls with 1-2 cell doorways, U-shaped traps opening towards the start (a few "
            f"towards the target); start bottom-left, target top-right")


# --------------------------------------------------------------------------- serialisation
def render_map(blocked: np.ndarray) -> str:
    """MovingAI ``.map`` text: ``@`` obstacle, ``.`` free."""
    h, w = blocked.shape
    rows = ["".join("@" if b else "." for b in row) for row in blocked]
    return "type octile\nheight {}\nwidth {}\nmap\n{}\n".format(h, w, "\n".join(rows))


def render_index() -> str:
    maps = []
    for name, spec in SPECS.items():
        maps.append({
            "name": name,
            "file": f"{name}.map",
            "width": spec["size"],
            "height": spec["size"],
            "resolution": 1.0,
            "start": list(spec["start"]),
            "goal": list(spec["goal"]),
            "paper_figure": spec["figure"],
            "description": describe(name),
        })
    doc = {
        "format": 1,
        "comment": ("Bundled maps of ibjps; regenerate with make_bundled.py. Cells are [x, y] = "
                    "[column, row], row 0 at the top; resolution in metres per cell."),
        "maps": maps,
    }
    return json.dumps(doc, indent=2) + "\n"


def build_all() -> dict[str, str]:
    """``{file name: text}`` for every shipped file."""
    files = {f"{name}.map": render_map(generate(name)) for name in SPECS}
    files[INDEX_FILE] = render_index()
    return files


def stats(name: str, blocked: np.ndarray | None = None) -> dict:
    spec = SPECS[name]
    if blocked is None:
        blocked = generate(name)
    s, g = spec["start"], spec["goal"]
    return {
        "name": name,
        "size": f"{blocked.shape[1]}x{blocked.shape[0]}",
        "blocked_pct": round(100 * float(blocked.mean()), 1),
        "components": n_components(blocked),
        "bfs_steps": bfs_steps(blocked, s, g),
        "octile_length": round(octile_length(blocked, s, g), 2),
        "octile_distance": round(max(abs(g[0] - s[0]), abs(g[1] - s[1]))
                                 + (2**0.5 - 1) * min(abs(g[0] - s[0]), abs(g[1] - s[1])), 2),
        "crossings": crossings(blocked, s, g),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Regenerate the bundled ibjps maps.")
    parser.add_argument("--out", type=Path, default=DATA_DIR, help="directory to write (default: next to me)")
    parser.add_argument("--check", action="store_true", help="only compare with the files in --out")
    parser.add_argument("--stats", action="store_true", help="print statistics of each map")
    args = parser.parse_args(argv)
    files = build_all()
    if args.stats:
        for name in SPECS:
            print(stats(name))
        return 0
    if args.check:
        stale = [f for f, text in files.items()
                 if not (args.out / f).is_file() or (args.out / f).read_text(encoding="utf-8") != text]
        for f in stale:
            print(f"differs: {args.out / f}", file=sys.stderr)
        return 1 if stale else 0
    args.out.mkdir(parents=True, exist_ok=True)
    for f, text in files.items():
        (args.out / f).write_text(text, encoding="utf-8", newline="\n")
        print(f"wrote {args.out / f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
