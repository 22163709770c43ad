"""Figures of a simulated run in the style of the paper's Fig. 12, and an animated GIF.

(a) the first global path: the planner's waypoints in red, the Bezier-smoothed path in black;
(b) the re-planned paths with the unknown obstacles: static ones grey, moving ones yellow with their A-B
    track; (c) the driven trajectory (blue) against the first global path (dashed);
(d) linear and angular velocity over time; (e) the attitude (yaw) over time.

Everything is drawn in cell coordinates on top of :func:`~ibjps.viz.draw_map` (world points are converted
with the map's own transform), off-screen with the Agg canvas; matplotlib is imported inside the functions,
like :mod:`ibjps.viz.maps` (lazy: it is slow to import and only drawing needs it).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from PIL import Image

from ibjps.viz import style
from ibjps.viz.maps import draw_map, new_figure

__all__ = ["draw_sim_map", "save_sim_figure", "save_sim_gif"]


def _to_cells(world, xy) -> np.ndarray:
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return world.truth.to_grid(xy) if len(xy) else xy


def _square(ax, world, centre_xy, half_m, **kw):
    from matplotlib.patches import Rectangle

    c = _to_cells(world, [centre_xy])[0]
    h = half_m / world.known.resolution
    ax.add_patch(Rectangle((c[0] - h, c[1] - h), 2 * h, 2 * h, **kw))


def _unknown(ax, world, result):
    from matplotlib.patches import Rectangle

    for x, y in np.asarray(result.unknown_cells).reshape(-1, 2):
        ax.add_patch(Rectangle((x - 0.5, y - 0.5), 1, 1, facecolor="#8c8c8c", edgecolor="#555555", zorder=2))


def _disc(ax, world, centre_xy, radius_m, **kw):
    from matplotlib.patches import Circle

    c = _to_cells(world, [centre_xy])[0]
    ax.add_patch(Circle((c[0], c[1]), radius_m / world.known.resolution, **kw))


def _moving(ax, world, result, k_time: int | None):
    for m, ob in enumerate(world.moving):
        disc = getattr(ob, "shape", "square") == "disc"
        if disc:  # an agent: its route
            r = _to_cells(world, ob.route)
            ax.plot(r[:, 0], r[:, 1], ls=":", color="darkgoldenrod", lw=0.8, zorder=2)
        else:
            a, b = _to_cells(world, [ob.a, ob.b])
            ax.plot([a[0], b[0]], [a[1], b[1]], ls=":", color="darkgoldenrod", lw=1, zorder=2)
            ax.annotate("A", a, fontsize=7, color="darkgoldenrod")
            ax.annotate("B", b, fontsize=7, color="darkgoldenrod")
        if k_time is not None and len(result.moving_xy[m]):
            pos = result.moving_xy[m][min(k_time, len(result.moving_xy[m]) - 1)]
            draw = _disc if disc else _square
            draw(ax, world, pos, ob.size_m, facecolor=style.DYNAMIC_OBSTACLE, edgecolor="darkgoldenrod", zorder=4)


def draw_sim_map(world, result, panel: str, ax=None, start=None, goal=None, k_time: int | None = None):
    """One of the map panels ``"a"``, ``"b"``, ``"c"`` (see the module doc) on ``ax``."""
    start_c = tuple(np.round(_to_cells(world, [start])[0]).astype(int)) if start is not None else None
    goal_c = tuple(np.round(_to_cells(world, [goal])[0]).astype(int)) if goal is not None else None
    titles = {"a": "(a) global path and Bezier curves", "b": "(b) re-planning with unknown obstacles",
              "c": "(c) driven trajectory vs first global path"}
    ax = draw_map(world.known, ax=ax, start=start_c, goal=goal_c, title=titles[panel])
    first = _to_cells(world, result.paths[0]) if result.paths else np.empty((0, 2))
    if panel == "a" and result.paths:
        wp = np.asarray(result.waypoints[0], dtype=float)
        ax.plot(wp[:, 0], wp[:, 1], color=style.PATH, lw=1.4, zorder=3, label="I-BJPS path")
        ax.plot(first[:, 0], first[:, 1], color=style.SMOOTH_PATH, lw=1.2, zorder=3, label="Bezier-smoothed")
    if panel == "b":
        _unknown(ax, world, result)
        _moving(ax, world, result, k_time if k_time is not None else len(result.t) // 2)
        ax.plot(first[:, 0], first[:, 1], color=style.SMOOTH_PATH, lw=1.0, ls="--", zorder=3, label="first path")
        for k, pts in enumerate(result.paths[1:]):
            c = _to_cells(world, pts)
            ax.plot(c[:, 0], c[:, 1], color="darkorange", lw=1.0, alpha=0.8, zorder=3,
                    label="re-planned" if k == 0 else None)
    if panel == "c":
        _unknown(ax, world, result)
        _moving(ax, world, result, None)
        ax.plot(first[:, 0], first[:, 1], color=style.SMOOTH_PATH, lw=1.0, ls="--", zorder=3, label="first path")
        tr = _to_cells(world, np.stack([result.x, result.y], axis=1))
        ax.plot(tr[:, 0], tr[:, 1], color=style.TRAJECTORY, lw=1.6, zorder=4, label="driven")
    ax.legend(loc="lower right", fontsize=6, framealpha=0.8)
    return ax


def save_sim_figure(world, result, path: str | os.PathLike, start=None, goal=None, title: str | None = None) -> Path:
    """Write the five panels of Fig. 12 (a)-(e) of one run as a PNG; returns the path."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 8.5), dpi=style.DPI)
    axes = [fig.add_subplot(2, 3, k + 1) for k in range(5)]
    for ax, panel in zip(axes[:3], "abc", strict=True):
        draw_sim_map(world, result, panel, ax=ax, start=start, goal=goal)
    ax = axes[3]
    ax.plot(result.t, result.v, color="tab:blue", label="v (m/s)")
    ax.plot(result.t, result.w, color="tab:red", label="w (rad/s)")
    ax.set_xlabel("time (s)")
    ax.set_title("(d) linear and angular velocity")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    ax = axes[4]
    ax.plot(result.t, np.degrees(result.yaw), color="tab:green")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("yaw (deg)")
    ax.set_title("(e) attitude angle")
    ax.grid(alpha=0.3)
    s = result.summary()
    text = (f"outcome: {s['outcome']}\nreplans: {s['replans']}\ntime to goal: {s['time_to_goal_s']} s\n"
            f"travelled: {s['travelled_m']} m\nmin clearance: {s['min_clearance_m']} m")
    if s["reason"]:
        text += f"\n{s['reason']}"
    fig.text(0.70, 0.25, text, fontsize=10, family="monospace", va="center")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    return path


def save_sim_gif(world, result, path: str | os.PathLike, start=None, goal=None, fps: int = 10,
                 max_frames: int = 200, robot_radius_m: float = 0.25) -> Path:
    """Write an animated GIF of the run (Pillow): the map, the unknown obstacles, the moving obstacles where
    they were, the current global path, and the robot with its heading. At most ``max_frames`` frames."""
    from matplotlib.patches import Circle

    n = len(result.t)
    if n == 0:
        raise ValueError("the run has no steps to animate")
    ks = np.unique(np.linspace(0, n - 1, min(n, int(max_frames))).round().astype(int))
    replan_t = np.array([0.0, *result.replan_times])
    tr = _to_cells(world, np.stack([result.x, result.y], axis=1))
    res = world.known.resolution
    frames = []
    for k in ks:
        fig = new_figure(world.known, inches=5.0, dpi=80)
        ax = fig.add_subplot()
        start_c = tuple(np.round(_to_cells(world, [start])[0]).astype(int)) if start is not None else None
        goal_c = tuple(np.round(_to_cells(world, [goal])[0]).astype(int)) if goal is not None else None
        draw_map(world.known, ax=ax, start=start_c, goal=goal_c, title=f"t = {result.t[k]:.1f} s")
        _unknown(ax, world, result)
        _moving(ax, world, result, int(k))
        j = int(np.searchsorted(replan_t, result.t[k], side="right")) - 1
        if result.paths:
            c = _to_cells(world, result.paths[max(0, min(j, len(result.paths) - 1))])
            ax.plot(c[:, 0], c[:, 1], color=style.SMOOTH_PATH, lw=0.8, ls="--")
        ax.plot(tr[:k + 1, 0], tr[:k + 1, 1], color=style.TRAJECTORY, lw=1.4)
        ax.add_patch(Circle(tr[k], robot_radius_m / res, facecolor="royalblue", edgecolor="navy", zorder=5))
        yaw = result.yaw[k]
        ahead = _to_cells(world, [[result.x[k] + 1.5 * robot_radius_m * np.cos(yaw),
                                   result.y[k] + 1.5 * robot_radius_m * np.sin(yaw)]])[0]
        ax.plot([tr[k, 0], ahead[0]], [tr[k, 1], ahead[1]], color="white", lw=1.2, zorder=6)
        fig.canvas.draw()
        buf = np.asarray(fig.canvas.buffer_rgba())[..., :3]
        frames.append(Image.fromarray(buf.copy()).convert("P", palette=Image.ADAPTIVE, colors=64))
    path = Path(path)
    frames[0].save(path, save_all=True, append_images=frames[1:], duration=int(1000 / fps), loop=0, optimize=False)
    return path
