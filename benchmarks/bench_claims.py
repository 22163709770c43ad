"""The paper's claims (a)-(e) over the shared MovingAI maps: share of queries where each holds.

    python3 benchmarks/bench_claims.py [--per-map 100] [--data ../shared/data/movingai] [--out FILE.md]
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

from ibjps.experiments.claims import check_map, markdown


def main() -> None:
    here = Path(__file__).resolve()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--per-map", type=int, default=100)
    ap.add_argument("--data", type=Path, default=here.parents[2] / "shared" / "data" / "movingai")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    t0 = time.time()
    results = []
    for scen in sorted(args.data.glob("*/*.map.scen")):
        results.append(check_map(scen, args.per_map))
        print(f"  {results[-1]['map']}: {results[-1]['queries']} queries", flush=True)
    md = (f"Claims over the shared MovingAI maps, {args.per_map} scenarios per map spread over each file; "
          f"{platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
          f"{time.time() - t0:.0f} s. Medians of per-query ratios; 'holds' = share of queries where the claim "
          "holds strictly. (d) on every 4th query.\n\n" + markdown(results))
    print(md)
    if args.out:
        args.out.write_text(md + "\n")


if __name__ == "__main__":
    main()
