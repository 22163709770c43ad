"""Run the navigator through every bundled IR-SIM world over several seeds and print a Markdown table.

    python benchmarks/bench_irsim.py [--seeds N] [--first-seed S] [--workers W] [--worlds a,b] [--json FILE]

Per world: runs, reached, collisions (the robot's fault / not), timeouts, aborted, mean time to goal over the
runs that reached it. The seed is IR-SIM's (wandering goals, random obstacles); worlds without randomness
give the same run for every seed. Needs ``pip install 'ibjps[irsim]'``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path


def _one(job):
    from ibjps.integrations.irsim import run_world

    world, seed = job
    t0 = time.perf_counter()
    try:
        doc = run_world(world, seed=seed).summary()
    except Exception as exc:  # a crash is a result too: count it, keep the other runs
        doc = {"world": world, "seed": seed, "outcome": "error", "reason": f"{type(exc).__name__}: {exc}"}
    doc["wall_s"] = round(time.perf_counter() - t0, 2)
    return doc


def table(rows: list[dict], worlds: list[str]) -> str:
    lines = ["| world | runs | reached | collisions (at fault / not) | timeouts | aborted | errors | "
             "mean time to goal (s) |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for world in worlds:
        rs = [r for r in rows if r["world"] == world]
        got = [r for r in rs if r["outcome"] == "reached"]
        hits = [r for r in rs if r["outcome"] == "collision"]
        fault = sum(1 for r in hits if r.get("robot_at_fault"))
        mean = f"{sum(r['time_to_goal_s'] for r in got) / len(got):.1f}" if got else "-"
        count = lambda name, rs=rs: sum(1 for r in rs if r["outcome"] == name)  # noqa: E731
        lines.append(f"| {world} | {len(rs)} | {len(got)} | {len(hits)} ({fault} / {len(hits) - fault}) | "
                     f"{count('timeout')} | {count('aborted')} | {count('error')} | {mean} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    from ibjps.integrations.irsim import worlds as bundled

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, default=10, help="runs per world (default 10)")
    p.add_argument("--first-seed", type=int, default=0, help="the first seed; the others follow it")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    p.add_argument("--worlds", help="comma-separated world names or YAML files (default: every bundled world)")
    p.add_argument("--json", metavar="FILE", help="also write every run's summary here")
    args = p.parse_args(argv)
    names = args.worlds.split(",") if args.worlds else list(bundled())
    jobs = [(w, args.first_seed + k) for w in names for k in range(args.seeds)]
    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=max(1, args.workers)) as pool:
        rows = []
        for doc in pool.map(_one, jobs):
            rows.append(doc)
            print(f"  {doc['world']} seed {doc['seed']}: {doc['outcome']} ({doc['wall_s']} s) {doc.get('reason', '')}",
                  file=sys.stderr, flush=True)
    labels = [Path(w).stem for w in names]
    print(table(rows, labels))
    print(f"\n{len(rows)} runs in {time.perf_counter() - t0:.0f} s "
          f"(seeds {args.first_seed}..{args.first_seed + args.seeds - 1})")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
