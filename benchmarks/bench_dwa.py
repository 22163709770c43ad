"""Speed of one DWA control step: ours (compiled, all trajectories in one loop) against a plain per-trajectory
Python DWA written the way PythonRobotics' ``dwa_control`` is (predict each trajectory in a Python loop, then
score it with numpy against the obstacle points), side by side in one run, on the same poses.

    python3 benchmarks/bench_dwa.py [--repeat 200]

The target (issue 5): one step with >= 1000 trajectories x 30 steps in at most 3 ms on this machine. The
reference figure quoted there, PythonRobotics' own ``dwa_control``, is about 35 ms for 400 x 30 (89 us per
trajectory); the per-trajectory reference here is our own code of the same structure (no code was copied).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import ibjps
from ibjps.local import DWAParams, DWAPlanner, FourWheelDiffDrive, LocalMap


def reference_dwa_step(pose, vel, goal, obstacles_xy, robot: FourWheelDiffDrive, params: DWAParams, vs, ws):
    """A straightforward DWA step: for each (v, w) predict the trajectory point by point in Python, then
    score heading, goal distance and obstacle distance with numpy (obstacles as cell-centre points)."""
    best, best_u = math.inf, (0.0, 0.0)
    dt = params.sim_time / params.sim_steps
    for v in vs:
        for w in ws:
            x, y, th = pose
            traj = []
            for _ in range(params.sim_steps):
                th += w * dt
                x += v * math.cos(th) * dt
                y += v * math.sin(th) * dt
                traj.append((x, y, th))
            t = np.array(traj)
            d = np.hypot(t[:, None, 0] - obstacles_xy[None, :, 0], t[:, None, 1] - obstacles_xy[None, :, 1])
            m = float(d.min())
            if m <= robot.robot_radius + 0.5:
                continue
            heading = abs(math.atan2(goal[1] - t[-1, 1], goal[0] - t[-1, 0]) - t[-1, 2])
            cost = 0.3 * heading + 1.0 * math.hypot(goal[0] - t[-1, 0], goal[1] - t[-1, 1]) + 0.1 / m
            if cost < best:
                best, best_u = cost, (v, w)
    return best_u


def poses_on_path(grid, n):
    """Poses along the I-BJPS path of the map's default query (cluttered: obstacles all around)."""
    start, goal = ibjps.maps.default_query(grid.name)
    nav = ibjps.local.Navigator(grid)
    s = grid.cell_to_world(*start)
    nav.set_goal(grid.cell_to_world(*goal), (*s, 0.0))
    pts = nav.path.points
    idx = np.linspace(5, len(pts) - 10, n).astype(int)
    out = []
    for i in idx:
        d = pts[i + 3] - pts[i]
        out.append(((*pts[i], math.atan2(d[1], d[0])), pts[i:i + 12]))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=200, help="timed DWA steps of ours per configuration")
    ap.add_argument("--ref-steps", type=int, default=10, help="timed steps of the reference")
    args = ap.parse_args(argv)

    grid = ibjps.maps.bundled("complex30")
    lm = LocalMap(grid)
    planner = DWAPlanner()
    robot, params = planner.robot, planner.params
    cases = poses_on_path(grid, 20)
    planner.compute(lm, cases[0][0], (1.0, 0.0), cases[0][1][-1], cases[0][1])  # compile / warm
    rows = []
    configs = (("ours, lazy exact test (default)", {}), ("ours, exact test of every sample", {"check_all": True}))
    for label, kw in configs:
        times = []
        for k in range(args.repeat):
            pose, seg = cases[k % len(cases)]
            t0 = time.perf_counter()
            res = planner.compute(lm, pose, (1.0, 0.1), seg[-1], seg, **kw)
            times.append(time.perf_counter() - t0)
        n = len(res.samples_v)
        rows.append((label, n, statistics.median(times)))
    # the reference: 400 trajectories (20 x 20), as in the figure quoted for PythonRobotics
    obstacles = np.stack(grid.cell_to_world(*np.nonzero(grid.blocked)[::-1]), axis=1)
    vs = np.linspace(0.9, 1.1, 20)
    ws = np.linspace(-0.1, 0.3, 20)
    times = []
    for k in range(args.ref_steps):
        pose, seg = cases[k % len(cases)]
        t0 = time.perf_counter()
        reference_dwa_step(pose, (1.0, 0.1), seg[-1], obstacles, robot, params, vs, ws)
        times.append(time.perf_counter() - t0)
    rows.append(("per-trajectory Python reference (PythonRobotics-style)", len(vs) * len(ws),
                 statistics.median(times)))

    ref_per_traj = rows[-1][2] / rows[-1][1]
    print(f"# One DWA step, {params.sim_steps} steps per trajectory, complex30, 20 poses along the path\n")
    print("| implementation | trajectories | median step (ms) | per trajectory (us) | speed-up per trajectory |")
    print("|---|---|---|---|---|")
    for label, n, t in rows:
        print(f"| {label} | {n} | {t * 1e3:.2f} | {t / n * 1e6:.2f} | {ref_per_traj / (t / n):.0f}x |")
    ours = rows[0][2]
    print(f"\ntarget: >= 1000 trajectories in <= 3 ms: {'met' if rows[0][1] >= 1000 and ours <= 3e-3 else 'MISSED'} "
          f"({rows[0][1]} in {ours * 1e3:.2f} ms); against the quoted PythonRobotics figure (89 us per "
          f"trajectory): {89e-6 / (ours / rows[0][1]):.0f}x")


if __name__ == "__main__":
    main()
