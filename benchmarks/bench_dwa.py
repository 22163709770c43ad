"""Speed of one DWA control step: ours (compiled, all trajectories in one loop) against a plain per-trajectory
Python DWA written the way PythonRobotics' ``dwa_control`` is (predict each trajectory in a Python loop, then
score it with numpy against the obstacle points), side by side in one run, on the same robot states.

    python3 benchmarks/bench_dwa.py [--rounds 10] [--baseline OLD_dwa.py]

The scene is the issue's: the cluttered complex30 map, 10 tracked moving obstacles predicted over the horizon
(discs at 0.3-1.5 m/s, each step's capsule a point, a = b, its radius growing with time as a constant-velocity
Kalman predictor's position uncertainty does), the default parameters (25 x 41 window samples plus the ramp
samples, 30 steps), and 24 robot states (poses along the I-BJPS path, four starting twists each); every state
has its own seeded obstacles. Each round runs every state once with each of ours (interleaved, so load spikes
hit all) and the reference on a few of them. Reported: median and p90 ms per ``compute`` call after a warm-up
round, per trajectory, and the ratio to the reference per trajectory.

The target (issue 5): with 10 moving obstacles, one step with >= 1000 trajectories x 30 steps in at most 3 ms
on this machine. The reference figure quoted there, PythonRobotics' own ``dwa_control``, is about 35 ms for
400 x 30 (89 us per trajectory); the per-trajectory reference here is our own code of the same structure (no
code was copied), which also checks the moving obstacles step by step.

``--baseline FILE``: another version of ``ibjps/local/dwa.py`` (say, the last commit's, from ``git show``)
timed in the same rounds on the same states, and its choices compared with ours (command, status, validity
flags with ``check_all``).
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import statistics
import sys
import time

import numpy as np

import ibjps
from ibjps.local import DWAParams, DWAPlanner, FourWheelDiffDrive, LocalMap
from ibjps.local.costmap import world_to_grid

N_MOVING = 10
TWISTS = ((0.0, 0.0), (0.5, 0.4), (1.0, -0.2), (1.4, 0.0))


def reference_dwa_step(pose, vel, goal, obstacles_xy, robot: FourWheelDiffDrive, params: DWAParams, vs, ws,
                       moving=None):
    """A straightforward DWA step: for each (v, w) predict the trajectory point by point in Python, then
    score heading, goal distance and obstacle distance with numpy (obstacles as cell-centre points; the
    moving ones as (K, steps, 6) predicted discs, compared step by step)."""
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
            if moving is not None and len(moving):
                dm = np.hypot(t[None, :, 0] - moving[:, :, 0], t[None, :, 1] - moving[:, :, 1]) - moving[:, :, 4]
                if float(dm.min()) <= robot.robot_radius:
                    continue
            heading = abs(math.atan2(goal[1] - t[-1, 1], goal[0] - t[-1, 0]) - t[-1, 2])
            cost = 0.3 * heading + 1.0 * math.hypot(goal[0] - t[-1, 0], goal[1] - t[-1, 1]) + 0.1 / m
            if cost < best:
                best, best_u = cost, (v, w)
    return best_u


def path_points(grid):
    """The I-BJPS path of the map's default query as world points about 0.25 m apart."""
    res = ibjps.plan(grid, *ibjps.maps.default_query(grid.name), algorithm="ibjps")
    c = np.asarray(res.cells())
    xy = np.stack(grid.cell_to_world(c[:, 0], c[:, 1]), axis=1)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    t = np.arange(0.0, s[-1], 0.25)
    return np.stack([np.interp(t, s, xy[:, 0]), np.interp(t, s, xy[:, 1])], axis=1)


def kalman_discs(rng, lm, centre, times, n):
    """(n, steps, 6) predicted discs around ``centre``: start 1.5-5 m away on a free cell, 0.3-1.5 m/s in a
    random direction (every third one aimed near the robot), radius 0.25-0.4 m plus the standard deviation
    of a constant-velocity Kalman prediction (position sd 0.05 m, velocity sd 10 % of the speed, white
    acceleration noise 0.02 m^2/s^3): sigma(t)^2 = p0 + 2 t c + t^2 pv + q t^3 / 3."""
    out = np.zeros((n, len(times), 6))
    blocked, _ = lm.arrays()
    k = 0
    while k < n:
        r, a = rng.uniform(1.5, 5.0), rng.uniform(-math.pi, math.pi)
        x, y = centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)
        gx, gy = world_to_grid(x, y, lm.tf)
        cx, cy = int(math.floor(gx + 0.5)), int(math.floor(gy + 0.5))
        if not (0 <= cx < blocked.shape[1] and 0 <= cy < blocked.shape[0]) or blocked[cy, cx]:
            continue
        speed = rng.uniform(0.3, 1.5)
        head = a + math.pi + rng.uniform(-0.5, 0.5) if k % 3 == 0 else rng.uniform(-math.pi, math.pi)
        vx, vy = speed * math.cos(head), speed * math.sin(head)
        p0, pv, c, q = 0.05**2, (0.1 * speed) ** 2, 0.0, 0.02
        sigma = np.sqrt(p0 + 2 * times * c + times**2 * pv + q * times**3 / 3)
        out[k, :, 0] = out[k, :, 2] = x + vx * times
        out[k, :, 1] = out[k, :, 3] = y + vy * times
        out[k, :, 4] = rng.uniform(0.25, 0.4) + sigma
        out[k, :, 5] = speed + math.sqrt(pv)
        k += 1
    return out


def states(grid, lm, planner, n_poses, seed):
    """(pose, twist, local goal, path piece, moving) robot states along the path."""
    pts = path_points(grid)
    rng = np.random.default_rng(seed)
    out = []
    for i in np.linspace(4, len(pts) - 14, n_poses).astype(int):
        d = pts[i + 3] - pts[i]
        pose = (*pts[i], math.atan2(d[1], d[0]))
        seg = pts[i:i + 12]
        for v, w in TWISTS:
            out.append((pose, (v, w), seg[-1], seg, kalman_discs(rng, lm, pose, planner.times(), N_MOVING)))
    return out


def load_baseline(path):
    spec = importlib.util.spec_from_file_location("dwa_baseline", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["dwa_baseline"] = mod
    spec.loader.exec_module(mod)
    return mod.DWAPlanner()


def pct(times, q):
    return float(np.percentile(np.asarray(times), q))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rounds", type=int, default=10, help="timed rounds over all states (after one warm-up)")
    ap.add_argument("--poses", type=int, default=6, help="poses along the path (x 4 twists = states)")
    ap.add_argument("--ref-per-round", type=int, default=2, help="reference steps per round")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--baseline", metavar="FILE", help="another dwa.py to time beside ours and compare")
    args = ap.parse_args(argv)

    grid = ibjps.maps.bundled("complex30")
    lm = LocalMap(grid)
    planner = DWAPlanner()
    robot, params = planner.robot, planner.params
    cases = states(grid, lm, planner, args.poses, args.seed)
    impls = [("ours, 10 moving obstacles, lazy exact test (default)", planner, {}, True),
             ("ours, 10 moving obstacles, exact test of every sample", planner, {"check_all": True}, True),
             ("ours, static obstacles only", planner, {}, False)]
    if args.baseline:
        base = load_baseline(args.baseline)
        impls += [("baseline, 10 moving obstacles, lazy (default)", base, {}, True),
                  ("baseline, 10 moving obstacles, every sample", base, {"check_all": True}, True)]
    times = {label: [] for label, *_ in impls}
    ntraj = {}
    statuses = {}
    mismatches = []
    obstacles = np.stack(grid.cell_to_world(*np.nonzero(grid.blocked)[::-1]), axis=1)
    vs = np.linspace(0.9, 1.1, 20)
    ws = np.linspace(-0.1, 0.3, 20)
    ref_times = []
    for rnd in range(args.rounds + 1):  # round 0: compile and warm up, not timed
        for j, (pose, twist, goal, seg, moving) in enumerate(cases):
            results = {}
            for label, pl, kw, with_moving in impls:
                m = moving if with_moving else None
                t0 = time.perf_counter()
                res = pl.compute(lm, pose, twist, goal, seg, moving=m, **kw)
                dt = time.perf_counter() - t0
                results[label] = res
                if rnd > 0:
                    times[label].append(dt)
                ntraj[label] = len(res.samples_v)
                if rnd == 1 and with_moving and not kw:
                    statuses.setdefault(label, []).append(res.status)
            if rnd == 1 and args.baseline:
                for a, b in ((impls[0][0], impls[3][0]), (impls[1][0], impls[4][0])):
                    ra, rb = results[a], results[b]
                    if (ra.v, ra.w, ra.status, ra.chosen) != (rb.v, rb.w, rb.status, rb.chosen) or (
                            "every" in a and not np.array_equal(ra.valid, rb.valid)):
                        mismatches.append((j, a))
        if rnd > 0:
            for j in range(args.ref_per_round):
                pose, twist, goal, seg, moving = cases[(rnd * args.ref_per_round + j) % len(cases)]
                t0 = time.perf_counter()
                reference_dwa_step(pose, twist, goal, obstacles, robot, params, vs, ws, moving)
                ref_times.append(time.perf_counter() - t0)

    ref_label = "per-trajectory Python reference (PythonRobotics-style, with the moving discs)"
    rows = [(label, ntraj[label], times[label]) for label, *_ in impls] + [(ref_label, len(vs) * len(ws), ref_times)]
    ref_per_traj = statistics.median(ref_times) / (len(vs) * len(ws))
    print(f"# One DWA step, {params.sim_steps} steps per trajectory, complex30, {N_MOVING} moving obstacles, "
          f"{len(cases)} robot states, {args.rounds} rounds\n")
    print("| implementation | trajectories | median step (ms) | p90 (ms) | per trajectory (us) | "
          "speed-up per trajectory |")
    print("|---|---|---|---|---|---|")
    for label, n, ts in rows:
        med = statistics.median(ts)
        print(f"| {label} | {n} | {med * 1e3:.2f} | {pct(ts, 90) * 1e3:.2f} | {med / n * 1e6:.2f} | "
              f"{ref_per_traj / (med / n):.0f}x |")
    for label, st in statuses.items():
        counts = {s: st.count(s) for s in sorted(set(st))}
        print(f"\nstatuses ({label}): {counts}")
    if args.baseline:
        a, b = statistics.median(times[impls[3][0]]), statistics.median(times[impls[0][0]])
        print(f"baseline / ours, default: {a / b:.2f}x; every sample: "
              f"{statistics.median(times[impls[4][0]]) / statistics.median(times[impls[1][0]]):.2f}x; "
              f"choices that differ: {len(mismatches)} of {2 * len(cases)} {mismatches[:5]}")
    label, n, ts = rows[0]
    med = statistics.median(ts)
    print(f"\ntarget: 10 moving obstacles, >= 1000 trajectories in <= 3 ms: "
          f"{'met' if n >= 1000 and med <= 3e-3 else 'MISSED'} ({n} in {med * 1e3:.2f} ms median, "
          f"{pct(ts, 90) * 1e3:.2f} ms p90); against the quoted PythonRobotics figure (89 us per trajectory): "
          f"{89e-6 / (med / n):.0f}x")


if __name__ == "__main__":
    main()
