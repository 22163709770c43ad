"""``ibjps bench``: the MovingAI benchmark runner (:mod:`ibjps.experiments.bench`); this module only parses
and prints."""

from __future__ import annotations

import argparse
import sys

from ibjps.cli._core import EXIT_OK, command
from ibjps.experiments.peers import PEER_NAMES
from ibjps.search.presets import algorithm_names

EXIT_PROBLEMS = 1

_DESCRIPTION = """\
Plan MovingAI scenarios (.map.scen files, or directories searched recursively;
the .map beside each file) with one or more planners, check every answer and
write the results.

Every path is checked cell by cell (free cells, 8-neighbour steps, no corner
cutting); for the planners that guarantee optimality (dijkstra, astar, jps,
bjps, JPS, BJPS) the length must equal the scenario's optimal length (to the
precision the file prints, at least 1e-6 relative). Weighted planners (ibjps,
IHF-BJPS, I-A*) are reported with their length / optimal ratio.

Writes to --out: bench.csv and bench.json (one row per query and planner),
summary.md (per map and planner), time_vs_length.png and speedup.png (over
astar if it ran, else over the first planner).

Exit codes:
  0  every path valid, every optimal planner's length right
  1  some path invalid or some optimal length wrong (listed on stdout, with
     map, scenario file and line, both lengths)
  2  a user error (no .scen found, unknown algorithm, bad bucket range, missing
     map file, existing results without --overwrite, ...)"""


def _int_at_least(minimum: int):
    """An argparse type: an integer >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
        if v < minimum:
            raise argparse.ArgumentTypeError(f"must be at least {minimum}, got {v}")
        return v

    return parse


_positive_int = _int_at_least(1)
_non_negative_int = _int_at_least(0)


def _bench_args(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.add_argument("inputs", nargs="+", metavar="SCEN",
                   help=".map.scen files or directories holding them (searched recursively)")
    p.add_argument("--algorithms", "-a", default="jps", metavar="A,B,...",
                   help=f"planners, comma separated (default: jps); any of: {', '.join(algorithm_names())}")
    p.add_argument("--buckets", metavar="RANGES",
                   help="only these difficulty buckets, e.g. 0-10,15,40- (default: all)")
    p.add_argument("--limit", type=_positive_int, metavar="N",
                   help="at most N scenarios per map, spread evenly over its buckets (default: all)")
    p.add_argument("--seed", type=int, metavar="S",
                   help="with --limit: a random sample of N per map, seeded (reproducible) instead")
    p.add_argument("--repeats", type=_positive_int, default=1, metavar="R",
                   help="run each query R times in a row and keep the fastest (default: 1)")
    p.add_argument("--peers", default="", metavar="P,Q,...",
                   help=f"also run these Python peer libraries on the same queries: {', '.join(PEER_NAMES)} "
                        "(the 'bench' extra; pmp is not in it)")
    p.add_argument("--peer-limit", type=_non_negative_int, metavar="N",
                   help="run the peers on at most N of each map's queries, spread evenly (slow peers)")
    ex = p.add_mutually_exclusive_group()
    ex.add_argument("--workers", type=_non_negative_int, default=0, metavar="N",
                    help="run on N local worker processes (default: 0 = in this process)")
    ex.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                    help="run on the Dask distributed cluster with this scheduler (the 'distributed' extra)")
    p.add_argument("--chunk-size", type=_positive_int, metavar="N",
                   help="queries per unit of work (default: about 16 chunks per worker; a chunk never spans two maps)")
    p.add_argument("--out", default="ibjps-bench", metavar="DIR", help="output directory (default: ./ibjps-bench)")
    p.add_argument("--overwrite", action="store_true", help="replace existing result files in --out")
    p.add_argument("--no-plots", action="store_true", help="do not draw the PNG plots")
    p.add_argument("--quiet", "-q", action="store_true",
                   help="no progress bar and no summary table: only problems and the files written")


def _split(text: str) -> tuple[str, ...]:
    return tuple(s.strip() for s in (text or "").split(",") if s.strip())


@command("bench", help="run MovingAI benchmark scenarios, check every path, write CSV/JSON/Markdown/plots",
         args=_bench_args, description=_DESCRIPTION)
def cmd_bench(args) -> int:
    from ibjps.experiments import bench  # lazy: its executors load multiprocessing (~8 % of ibjps --help)

    spec = bench.BenchSpec(
        inputs=tuple(args.inputs), algorithms=bench.check_algorithms(_split(args.algorithms)),
        buckets=bench.parse_buckets(args.buckets), limit=args.limit, seed=args.seed, repeats=args.repeats,
        peers=_split(args.peers), peer_limit=args.peer_limit, workers=args.workers, scheduler=args.scheduler,
        chunk_size=args.chunk_size)
    bench.check_outputs_free(args.out, args.overwrite)  # before the work, not after
    result = bench.run(spec, progress=not args.quiet)
    paths = bench.write_outputs(result, args.out, overwrite=args.overwrite, plots=not args.no_plots)
    m = result.meta
    if not args.quiet:
        print(bench.markdown(result, max_problems=0).split("## Problems")[0].rstrip())
        print()
    for r in result.problems:
        print(f"problem: {bench.describe_problem(r)}")
    n_peer = len(result.peer_problems)
    verdict = (f"{len(result.problems)} problems" if result.problems
               else "all paths valid, all optimal lengths right")
    print(f"{m['queries']} queries x {len(spec.algorithms)} planners"
          + (f" + peers {', '.join(spec.peers)}" if spec.peers else "")
          + f" in {m['elapsed_s']:.1f} s ({m['queries_per_s']:.0f} queries/s, {m['executor']}): {verdict}"
          + (f"; peers: {n_peer} rows invalid or off the optimum (see summary.md)" if n_peer else ""))
    print(f"wrote {', '.join(str(p) for p in paths)}", file=sys.stdout)
    return EXIT_PROBLEMS if result.problems else EXIT_OK
