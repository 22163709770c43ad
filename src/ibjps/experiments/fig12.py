"""The paper's Fig. 12 (Sec. 4.3): I-BJPS + Bezier global path, DWA local planning, unknown static and
moving obstacles on the bundled 30x30 map -- the ``paper30`` scenario, its five panels and an animation."""

from __future__ import annotations

import json
from pathlib import Path

from ibjps.sim.runner import simulate
from ibjps.sim.scenarios import paper30
from ibjps.viz.sim import save_sim_figure, save_sim_gif


def run_fig12(out_dir, gif: bool = True, robot=None, params=None) -> tuple[object, list[Path]]:
    """Simulate ``paper30`` and write ``fig12_dwa.png`` (panels a-e), ``fig12_dwa.json`` and, with ``gif``,
    ``fig12_dwa.gif`` into ``out_dir``; returns the :class:`~ibjps.sim.runner.SimResult` and the paths."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sc = paper30()
    world = sc.world()
    res = simulate(world, sc.start_pose, sc.goal_xy, robot=robot, params=params, max_time_s=sc.max_time_s)
    title = (f"Fig. 12: I-BJPS + DWA on complex30, {len(sc.unknown_cells)} unknown static and "
             f"{len(sc.moving)} moving obstacle(s) -- {res.outcome}")
    paths = [save_sim_figure(world, res, out / "fig12_dwa.png", start=sc.start_pose[:2], goal=sc.goal_xy,
                             title=title)]
    if gif:
        paths.append(save_sim_gif(world, res, out / "fig12_dwa.gif", start=sc.start_pose[:2], goal=sc.goal_xy,
                                  max_frames=120))
    doc = {"scenario": sc.name, **res.summary()}
    p = out / "fig12_dwa.json"
    p.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return res, paths + [p]
