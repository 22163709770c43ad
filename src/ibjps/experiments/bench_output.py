"""A benchmark's result files: ``bench.csv``, ``bench.json``, ``summary.md`` and the two plots."""

from __future__ import annotations

import csv
import errno
import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ibjps.experiments.bench_chunks import ROW_FIELDS
from ibjps.experiments.bench_stats import describe_problem, markdown, speedup_pairs, speedups
from ibjps.viz.bench import save_speedup_png, save_time_vs_length_png  # (imports matplotlib on first draw only)

__all__ = ["OUTPUT_FILES", "check_outputs_free", "output_paths", "write_outputs"]

OUTPUT_FILES = ("bench.csv", "bench.json", "summary.md", "time_vs_length.png", "speedup.png")


def output_paths(out_dir) -> list[Path]:
    return [Path(out_dir) / name for name in OUTPUT_FILES]


def check_outputs_free(out_dir, overwrite: bool = False) -> None:
    """Raise ``FileExistsError`` if a result file is already in ``out_dir`` (unless ``overwrite``)."""
    if overwrite:
        return
    for p in output_paths(out_dir):
        if p.exists():
            raise FileExistsError(errno.EEXIST, "already exists (pass --overwrite to replace the results)", str(p))


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _json_value(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_json_value(x) for x in v]
    if isinstance(v, np.integer | np.floating | np.bool_):
        return _json_value(v.item())
    return v


def _csv_value(v):
    if v is None:
        return ""
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(v)
    return v


def write_outputs(result, out_dir, overwrite: bool = False, plots: bool = True) -> list[Path]:
    """Write ``bench.csv``, ``bench.json``, ``summary.md`` and (``plots``) the two PNGs of ``result`` (a
    :class:`~ibjps.experiments.bench.BenchResult`); returns the paths."""
    out_dir = Path(out_dir)
    check_outputs_free(out_dir, overwrite)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = output_paths(out_dir)
    with open(paths[0], "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(ROW_FIELDS)
        for r in result.rows:
            w.writerow([_csv_value(getattr(r, k)) for k in ROW_FIELDS])
    baseline, sp = speedups(result.rows)
    doc = {"meta": result.meta, "spec": asdict(result.spec), "summary": result.summary(),
           "speedup_baseline": baseline, "speedups": sp,
           "problems": [describe_problem(r) for r in result.problems],
           "rows": [asdict(r) for r in result.rows]}
    paths[1].write_text(json.dumps(_json_value(doc), indent=1, allow_nan=False) + "\n")
    paths[2].write_text(markdown(result))
    written = paths[:3]
    if plots and result.rows:
        series = {}
        for r in result.rows:
            series.setdefault(r.algorithm, ([], []))
            series[r.algorithm][0].append(r.optimal_length)
            series[r.algorithm][1].append(r.time_s)
        title = ("time vs optimal length (ours: compiled search; peers: whole call)"
                 if any(r.kind == "peer" for r in result.rows) else None)
        written.append(save_time_vs_length_png({a: (np.array(x), np.array(t)) for a, (x, t) in series.items()},
                                               paths[3], title=title))
        _, pairs = speedup_pairs(result.rows, baseline)
        if pairs:
            ratios = {a: (np.array([p[1] for p in ps]), np.array([p[2] / p[3] if p[3] > 0 else np.nan for p in ps]))
                      for a, ps in pairs.items()}
            written.append(save_speedup_png(ratios, baseline, paths[4]))
        elif overwrite and paths[4].exists():
            paths[4].unlink()  # a stale plot of an earlier run must not pass for this one's
    return written
