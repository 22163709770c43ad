"""``ibjps demo`` and ``ibjps paper``: the paper's tables and figures."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ibjps import maps
from ibjps.cli._core import (
    EXIT_OK,
    command,
)
from ibjps.viz import save_map_png


# --------------------------------------------------------------------------- demo
def run_demo(out_dir: str | os.PathLike, repeats: int = 10) -> list[Path]:
    """Write the demo into ``out_dir`` (created if needed) and return the paths written.

    Per bundled map a PNG of the map with its default start and goal; then the paper's reproduction
    (:mod:`ibjps.experiments.paper`): Tables 1-3 printed and written as Markdown/CSV/JSON, and Figs. 8-11
    and 13; then the DWA run of Fig. 12 (:mod:`ibjps.experiments.fig12`: panels a-e, a GIF, its figures)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for name in maps.names():
        grid = maps.bundled(name)
        start, goal = maps.default_query(name)
        info = maps.describe(name)
        title = f"{name}: {grid.width}x{grid.height} complex environment ({info['paper_figure']})"
        written.append(save_map_png(grid, out_dir / f"{name}.png", start=start, goal=goal, title=title))
    written += run_paper_outputs(out_dir, maps.names(), repeats)
    from ibjps.experiments.fig12 import run_fig12  # lazy: the simulator loads scipy; ibjps --help need not

    res, paths = run_fig12(out_dir)
    s = res.summary()
    print(f"\nFig. 12 (DWA, paper30): {s['outcome']} in {s['time_to_goal_s']} s, {s['replans']} replans, "
          f"{s['travelled_m']} m driven, smallest clearance {s['min_clearance_m']} m")
    return written + paths


def run_paper_outputs(out_dir, map_names, repeats: int) -> list[Path]:
    """Run the paper's tables on ``map_names``, print them, write tables and figures; returns the paths."""
    from ibjps.experiments import paper  # lazy: its any-angle bound loads scipy.sparse; ibjps --help need not

    rows = paper.run_paper(map_names, repeats=repeats)
    print(paper.markdown(rows, repeats))
    return paper.write_outputs(rows, out_dir, repeats) + paper.write_figures(out_dir, map_names)


def _demo_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="ibjps-demo", metavar="DIR",
                   help="directory for the figures (default: ./ibjps-demo)")


@command("demo", help="the paper's tables and figures on the bundled maps (the main job)", args=_demo_args)
def cmd_demo(args) -> int:
    paths = run_demo(args.out)
    print(f"wrote {len(paths)} files to {Path(args.out).resolve()}:")
    for p in paths:
        print(f"  {p}")
    return EXIT_OK


def _paper_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="ibjps-paper", metavar="DIR", help="output directory (default: ./ibjps-paper)")
    p.add_argument("--maps", default=",".join(maps.names()),
                   help="comma-separated bundled maps (default: %(default)s)")
    p.add_argument("--repeats", type=int, default=20,
                   help="timed runs per row after a warm-up; the median is reported (default: %(default)s)")


@command("paper", help="reproduce the paper's Tables 1-3 and Figs. 8-11, 13 on the bundled maps",
         args=_paper_args)
def cmd_paper(args) -> int:
    names = [n.strip() for n in args.maps.split(",") if n.strip()]
    for n in names:
        maps.bundled(n)  # a clear error for an unknown name before any work
    if args.repeats < 1:
        raise ValueError("--repeats must be at least 1")
    paths = run_paper_outputs(args.out, names, args.repeats)
    print(f"wrote {len(paths)} files to {Path(args.out).resolve()}")
    return EXIT_OK


