"""Planners as compositions: (expansion policy x heuristic x weight x one or both ends x pruning).

The names users pass as ``algorithm=``. The lower-case names are the optimal planners with the octile
heuristic; the upper-case names are the paper's Table 1 columns, configured as the paper describes them
(Euclidean heuristic, Sec. 3.1):

======================  ==========  ======  =========  ==========  =====  ========
name                    policy      ends    heuristic  weight      prune  optimal?
======================  ==========  ======  =========  ==========  =====  ========
``dijkstra``            neighbours  one     (none)     0           no     yes
``astar``               neighbours  one     octile     1           no     yes
``jps``                 jumps       one     octile     1           no     yes
``bjps``                jumps       both    octile     1           no     yes
``JPS``                 jumps       one     euclidean  1           no     yes
``BJPS``                jumps       both    euclidean  1           no     yes
``IHF-BJPS``            jumps       both    euclidean  dynamic     no     no
``IHFNO-BJPS``/``ibjps``jumps       both    euclidean  dynamic     yes    no
``I-A*``                neighbours  one     euclidean  dynamic     yes    no
======================  ==========  ======  =========  ==========  =====  ========

``I-A*`` is the "improved A*" this project compares against in the paper's Table 3: A* with the same
dynamic weight and pruning (smoothing is applied afterwards by the caller, as for I-BJPS).

Every option can be overridden per call (``heuristic``, ``weight``, ``prune``, ``corner_cutting``,
``meet``, ``bidirectional``). "Optimal" means: the length equals the optimal 8-connected length under the
movement model; pruned paths may be shorter than that (they leave the 8 directions), and weighted ones are
never guaranteed.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

from ibjps.search.heuristics import ADMISSIBLE, HEURISTICS, W_CONSTANT, WEIGHTS

POLICIES = ("neighbours", "jumps")
MEET_RULES = ("optimal", "first")


@dataclass(frozen=True)
class SearchConfig:
    """One fully specified planner."""

    name: str
    policy: str = "jumps"
    bidirectional: bool = False
    heuristic: str = "octile"
    weight: float | str = 1.0
    prune: bool = False
    corner_cutting: bool = False
    meet: str = "optimal"

    @property
    def guaranteed_optimal(self) -> bool:
        """Whether the search's length is guaranteed to be the optimal 8-connected length."""
        if isinstance(self.weight, str):
            return False
        w_ok = self.weight <= 1.0 and (self.weight == 0.0 or self.heuristic in ADMISSIBLE)
        meet_ok = not self.bidirectional or self.meet == "optimal"
        return w_ok and meet_ok

    def options(self) -> dict:
        return {
            "policy": self.policy,
            "bidirectional": self.bidirectional,
            "heuristic": self.heuristic,
            "weight": self.weight,
            "prune": self.prune,
            "corner_cutting": self.corner_cutting,
            "meet": self.meet,
        }

    def kernel_args(self) -> tuple[int, int, float]:
        """(heuristic code, weight mode, constant weight) for the compiled search."""
        if isinstance(self.weight, str):
            return HEURISTICS[self.heuristic], WEIGHTS[self.weight], 1.0
        return HEURISTICS[self.heuristic], W_CONSTANT, float(self.weight)


PRESETS: dict[str, SearchConfig] = {
    "dijkstra": SearchConfig("dijkstra", policy="neighbours", weight=0.0),
    "astar": SearchConfig("astar", policy="neighbours"),
    "jps": SearchConfig("jps"),
    "bjps": SearchConfig("bjps", bidirectional=True),
    "JPS": SearchConfig("JPS", heuristic="euclidean"),
    "BJPS": SearchConfig("BJPS", bidirectional=True, heuristic="euclidean"),
    "IHF-BJPS": SearchConfig("IHF-BJPS", bidirectional=True, heuristic="euclidean", weight="dynamic"),
    "IHFNO-BJPS": SearchConfig("IHFNO-BJPS", bidirectional=True, heuristic="euclidean", weight="dynamic",
                               prune=True),
    "I-A*": SearchConfig("I-A*", policy="neighbours", heuristic="euclidean", weight="dynamic", prune=True),
}
ALIASES = {"ibjps": "IHFNO-BJPS", "i-bjps": "IHFNO-BJPS", "ia*": "I-A*", "i-astar": "I-A*", "a*": "astar"}


def algorithm_names() -> list[str]:
    return [*PRESETS, *ALIASES]


def resolve(algorithm: str = "ibjps", **overrides) -> SearchConfig:
    """The :class:`SearchConfig` for a preset name with per-call overrides; ``ValueError`` on bad values."""
    try:
        return _resolve_cached(algorithm, tuple(sorted(overrides.items())))
    except TypeError:  # an unhashable override value: resolve (and reject) it uncached
        return _resolve(algorithm, **overrides)


@functools.lru_cache(maxsize=256)
def _resolve_cached(algorithm, items):
    return _resolve(algorithm, **dict(items))


def _resolve(algorithm, **overrides) -> SearchConfig:
    if not isinstance(algorithm, str):
        raise ValueError(f"algorithm must be a name, got {algorithm!r}")
    key = ALIASES.get(algorithm, ALIASES.get(algorithm.lower(), algorithm))
    if key not in PRESETS:
        raise ValueError(f"unknown algorithm {algorithm!r}; choose one of: {', '.join(algorithm_names())}")
    cfg = PRESETS[key]
    changes = {k: v for k, v in overrides.items() if v is not None}
    unknown = set(changes) - {"heuristic", "weight", "prune", "corner_cutting", "meet", "bidirectional"}
    if unknown:
        raise ValueError(f"unknown planner option(s): {', '.join(sorted(unknown))}")
    if "heuristic" in changes and changes["heuristic"] not in HEURISTICS:
        raise ValueError(f"unknown heuristic {changes['heuristic']!r}; choose one of: {', '.join(HEURISTICS)}")
    if "weight" in changes:
        w = changes["weight"]
        if isinstance(w, str):
            if w not in WEIGHTS:
                try:
                    w = float(w)
                except ValueError:
                    raise ValueError(
                        f"unknown weight {w!r}; use a number or one of: {', '.join(WEIGHTS)}") from None
        if not isinstance(w, str):
            w = float(w)
            if not math.isfinite(w) or w < 0:
                raise ValueError(f"weight must be a finite number >= 0, got {w!r}")
        changes["weight"] = w
    if "meet" in changes and changes["meet"] not in MEET_RULES:
        raise ValueError(f"unknown meet rule {changes['meet']!r}; choose one of: {', '.join(MEET_RULES)}")
    for flag in ("prune", "corner_cutting", "bidirectional"):
        if flag in changes:
            changes[flag] = bool(changes[flag])
    return replace(cfg, **changes)
