"""``ibjps simulate``: drive the robot through a scenario (I-BJPS + Bezier global path, DWA local planner,
unknown static and moving obstacles), or run the scenario suite beside the baseline DWA."""

from __future__ import annotations

import argparse
import errno
import json
import sys
from dataclasses import asdict
from pathlib import Path

from ibjps.cli._core import EXIT_OK, MAP_HELP, command, resolve_map
from ibjps.viz.sim import save_sim_figure, save_sim_gif

# The local planner and the simulator (ibjps.local, ibjps.sim: scipy's optimize, sparse and spatial) and IR-SIM
# (optional) are imported lazily, when the command runs: other commands and ibjps --help need not load them.

EXIT_NOT_REACHED = 1

_DESCRIPTION = """\
Simulate the paper's Sec. 4.3 experiment: the robot follows the I-BJPS + Bezier
global path with the DWA (Eq. 8), senses obstacles that were not on the map with
a simulated laser and re-plans when they block the path.

Without MAP it runs the bundled 'paper30' scenario (the paper's Fig. 12), or
--scenario FAMILY-SEED (e.g. crowd-7; random-SEED is shuttles-SEED). With MAP
(a bundled name or a file) it runs scenario --seed of --family on it (shuttles,
wanderers or static: the other families make their own maps). Writes the
Fig. 12 panels as a PNG (and --gif an animation) and prints the outcome; exit
code 0 when the goal was reached, 1 when not.

Families: shuttles (squares crossing the path), wanderers (people on random
waypoints), crowd (people avoiding each other and the robot), corridor
(head-on and overtaken people), doorway (people stopping in doorways), static
(unknown static obstacles only). Every scenario is solvable by an omniscient
robot. The laser has range noise, angular jitter and missing returns.

--suite N runs N seeded scenarios of --family with our DWA and with the
baseline DWA without the Path term (gamma = 0), and prints and writes the
comparison (success, collisions, timeouts, time to goal, clearance).
--irsim WORLD.yaml runs the IR-SIM world instead (ibjps.integrations.irsim).
Parameters (robot and DWA): --params FILE, a YAML file with any of the names of
ibjps/local/default_params.yaml (--print-params shows them all).
"""


def _args(p: argparse.ArgumentParser) -> None:
    p.add_argument("map", nargs="?", help=MAP_HELP + " (default: the paper30 scenario)")
    p.add_argument("--scenario", help="'paper30' or 'FAMILY-SEED', e.g. crowd-7 or random-7 (default: paper30 "
                                      "without MAP, else --family on MAP)")
    p.add_argument("--family", default="shuttles", help="scenario family of --suite or of a run on MAP: "
                                                        "shuttles, wanderers, crowd, corridor, doorway, static "
                                                        "(default shuttles)")
    p.add_argument("--irsim", metavar="WORLD.yaml", help="run an IR-SIM world instead (needs ir-sim)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random scenario or of the suite (default 0)")
    p.add_argument("--params", metavar="FILE", help="YAML file of robot and DWA parameters")
    p.add_argument("--print-params", action="store_true", help="print every parameter with its default and exit")
    p.add_argument("--out", default="ibjps-sim", metavar="DIR", help="output directory (default: ./ibjps-sim)")
    p.add_argument("--gif", metavar="FILE", help="also write an animated GIF of the run")
    p.add_argument("--overwrite", action="store_true", help="replace an existing --gif file")
    p.add_argument("--max-time", type=float, default=None, metavar="S", help="time limit of a run, seconds")
    p.add_argument("--suite", type=int, metavar="N", help="run N random scenarios, ours beside the baseline")
    p.add_argument("--workers", type=int, default=1, help="processes for --suite (default 1)")
    p.add_argument("--static-only", action="store_true",
                   help="--suite without the moving obstacles (the unknown static ones stay)")
    p.add_argument("--oracle", action="store_true",
                   help="--suite: also ask whether an omniscient holonomic robot could have reached each goal "
                        "in time (a bound: a scenario it cannot solve, nothing can)")
    p.add_argument("--json", action="store_true", help="print the result as JSON (--suite: the runs and summary)")


@command("simulate", help="drive the robot with the DWA among unknown static and moving obstacles", args=_args,
         description=_DESCRIPTION)
def cmd_simulate(args) -> int:
    from ibjps.local.params import default_params_yaml, load_config  # lazy (see the top)

    if args.print_params:
        print(default_params_yaml(), end="")
        return EXIT_OK
    if args.irsim:
        from ibjps.integrations.irsim import main_simulate  # lazy (see the top)

        return main_simulate(args)
    from ibjps.sim.scenarios import FAMILIES  # lazy (see the top)

    if args.family not in FAMILIES:
        raise ValueError(f"unknown scenario family {args.family!r}; valid: {', '.join(FAMILIES)}")
    robot, params = load_config(args.params)
    if args.oracle and args.suite is None:
        raise ValueError("--oracle only applies to --suite")
    if args.suite is not None:
        return _suite(args, robot, params)
    return _single(args, robot, params)


def _single(args, robot, params) -> int:
    from ibjps.sim.runner import simulate  # lazy (see the top)
    from ibjps.sim.scenarios import OWN_MAP, scenario

    gif = Path(args.gif) if args.gif else None
    if gif is not None and gif.exists() and not args.overwrite:
        raise FileExistsError(errno.EEXIST, "already exists (pass --overwrite to replace it)", str(gif))
    if args.map is None:
        sc = scenario(args.scenario or "paper30", v_max=robot.max_vel_x)
    else:
        grid = resolve_map(args.map)
        name = args.scenario or f"{args.family}-{args.seed}"
        if name == "paper30" or name.rpartition("-")[0] in OWN_MAP:
            raise ValueError(f"--scenario {name} brings its own map; with MAP use --family and --seed")
        sc = scenario(name, grid, v_max=robot.max_vel_x)
    world = sc.world()
    res = simulate(world, sc.start_pose, sc.goal_xy, robot=robot, params=params,
                   max_time_s=args.max_time or sc.max_time_s)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    title = (f"{sc.name} on {sc.grid.name}: {len(sc.unknown_cells)} unknown static, {len(sc.moving)} moving "
             f"obstacle(s)")
    written = [save_sim_figure(world, res, out / f"{sc.name}.png", start=sc.start_pose[:2], goal=sc.goal_xy,
                               title=title)]
    if gif is not None:
        written.append(save_sim_gif(world, res, gif, start=sc.start_pose[:2], goal=sc.goal_xy,
                                    robot_radius_m=robot.outer_radius_m))
    doc = {"scenario": sc.name, "map": sc.grid.name, **res.summary(), "files": [str(p) for p in written]}
    (out / f"{sc.name}.json").write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        print(title)
        for key, value in res.summary().items():
            if key in ("collision_with", "robot_at_fault", "success") and res.outcome != "collision":
                continue
            if value not in ("", None) or key == "time_to_goal_s":
                print(f"  {key + ':':<17} {value}")
        for p in written:
            print(f"  wrote {p}")
    return EXIT_OK if res.success else EXIT_NOT_REACHED


def _suite(args, robot, params) -> int:
    from ibjps.sim.suite import markdown, run_suite, summarise  # lazy (see the top)

    if args.suite < 1:
        raise ValueError("--suite needs at least 1 scenario")
    if args.workers < 1:
        raise ValueError("--workers must be at least 1")

    def progress(done, total):
        if sys.stderr.isatty():
            print(f"\r  {done}/{total} runs", end="" if done < total else "\n", file=sys.stderr, flush=True)

    rows = run_suite(args.suite, args.seed, workers=args.workers, robot=robot, params=params, progress=progress,
                     moving=not args.static_only, oracle=args.oracle, family=args.family)
    table = markdown(rows)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = (f"suite-{args.suite}-seed{args.seed}" + ("" if args.family == "shuttles" else f"-{args.family}")
            + ("-static" if args.static_only else ""))
    (out / f"{stem}.json").write_text(json.dumps({"summary": summarise(rows), "runs": [asdict(r) for r in rows]},
                                                 indent=2) + "\n", encoding="utf-8")
    flags = ((f" --family {args.family}" if args.family != "shuttles" else "")
             + (" --static-only" if args.static_only else "") + (" --oracle" if args.oracle else ""))
    (out / f"{stem}.md").write_text(f"# ibjps simulate --suite {args.suite} --seed {args.seed}{flags}\n\n{table}\n",
                                    encoding="utf-8")
    if args.json:
        print(json.dumps({"summary": summarise(rows), "runs": [asdict(r) for r in rows]}, indent=2))
    else:
        print(table)
        print(f"wrote {out / (stem + '.json')} and {out / (stem + '.md')}")
    return EXIT_OK
