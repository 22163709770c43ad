"""Helpers shared by the benchmark scripts: machine info, the independent path check, statistics, Markdown.

The path check is :func:`ibjps.path.validity.check_cells`, which imports none of the planners' code: it is
written from the movement rule (8-connected, cardinal 1, diagonal sqrt(2), a diagonal step needs both cardinal
cells it passes between to be free), so a planner bug cannot hide behind a shared helper.
"""

from __future__ import annotations

import datetime as _dt
import math
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from ibjps.path.validity import check_cells

REPO = Path(__file__).resolve().parents[1]
SQRT2 = math.sqrt(2.0)


# --------------------------------------------------------------------------- machine and run info
def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def _version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def _git(*args) -> str:
    try:
        out = subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True, timeout=20)
        return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def machine_info(extra_packages=()) -> dict:
    """Platform, CPU, versions, git state and load average: what a reader needs to judge the numbers."""
    import numba

    import ibjps

    versions = {"python": platform.python_version(), "numpy": np.__version__, "numba": numba.__version__,
                "ibjps": ibjps.__version__}
    for dist in extra_packages:
        versions[dist] = _version(dist) or "not installed"
    dirty_src = _git("status", "--porcelain", "--", "src")
    return {
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "platform": platform.platform(),
        "cpu": _cpu_model(),
        "cpu_count": os.cpu_count(),
        "versions": versions,
        "git_head": _git("rev-parse", "--short", "HEAD"),
        "src_uncommitted": bool(dirty_src),
        "loadavg_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
        "command": " ".join([Path(sys.executable).name, *sys.argv]),
    }


def machine_lines(info: dict) -> list[str]:
    v = info["versions"]
    vs = ", ".join(f"{k} {val}" for k, val in v.items())
    lines = [
        f"- date: {info['date']}",
        f"- command: `{info['command']}`",
        f"- machine: {info['platform']}; CPU {info['cpu']}; {info['cpu_count']} logical CPUs",
        f"- versions: {vs}",
        f"- code: git {info['git_head']}" + (" **plus uncommitted changes under src/** (the search kernel was being "
                                              "edited while this ran)" if info["src_uncommitted"] else ""),
    ]
    if info.get("loadavg_start") is not None:
        la = info["loadavg_start"]
        end = info.get("loadavg_end")
        lines.append(f"- load average (1/5/15 min) at start: {la[0]:.2f}/{la[1]:.2f}/{la[2]:.2f}"
                     + (f", at end: {end[0]:.2f}/{end[1]:.2f}/{end[2]:.2f}" if end else ""))
    return lines


NOISE_NOTE = ("Absolute times are noisy: this is a shared 2-core box and other work ran beside the benchmark. "
              "Ratios measured side by side in one process (same queries, interleaved) are the meaningful part; "
              "expansion counts and validity are exact.")


# --------------------------------------------------------------------------- path check
def check_path(blocked: np.ndarray, cells, start, goal, corner_cutting: bool = False) -> tuple[bool, str, float]:
    """``(valid, reason, length)`` of a dense cell path ``cells`` ((N, 2) of (x, y)) on ``blocked[y, x]``: see
    :func:`ibjps.path.validity.check_cells` (the check ``ibjps bench`` uses; plain numpy, written from the
    movement rule, not from the planners)."""
    c = check_cells(blocked, cells, start, goal, corner_cutting=corner_cutting)
    return c.valid, c.reason, c.length


def polyline_length(points) -> float:
    """Euclidean length along (x, y) points."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(p) < 2:
        return 0.0
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def length_tolerance(optimal: float, two_decimals: bool) -> float:
    """Allowed |length - optimal|: 1e-4 relative, or +-0.005 where the scenario file rounds to 2 decimals."""
    if two_decimals:
        return 0.005 + 1e-9
    return 1e-4 * max(1.0, abs(optimal))


# --------------------------------------------------------------------------- statistics and formatting
def pct(values, q) -> float:
    v = np.asarray(values, dtype=float)
    return float(np.percentile(v, q)) if v.size else math.nan


def mean(values) -> float:
    v = np.asarray(values, dtype=float)
    return float(v.mean()) if v.size else math.nan


def fmt_us(seconds: float) -> str:
    """Microseconds with 3 significant digits (seconds in)."""
    if seconds is None or not math.isfinite(seconds):
        return "-"
    return fmt_num(seconds * 1e6)


def fmt_num(x: float, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if x == 0:
        return "0"
    mag = math.floor(math.log10(abs(x)))
    dec = max(0, digits - 1 - mag)
    s = f"{x:,.{dec}f}"
    return s


def fmt_ratio(x: float) -> str:
    if x is None or not math.isfinite(x):
        return "-"
    return f"{x:.2f}" if x < 100 else f"{x:.0f}"


def md_table(header: list[str], rows: list[list], align: str | None = None) -> list[str]:
    """A GitHub Markdown table; ``align`` is one character per column (l/r)."""
    align = align or ("l" + "r" * (len(header) - 1))
    sep = ["---:" if a == "r" else "---" for a in align]
    out = ["| " + " | ".join(header) + " |", "|" + "|".join(sep) + "|"]
    for r in rows:
        out.append("| " + " | ".join(str(c) for c in r) + " |")
    return out
