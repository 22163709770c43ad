"""Which scenarios a benchmark runs: :class:`BenchSpec`, the filters, the length tolerances, and cutting the
selected queries into :class:`~ibjps.experiments.bench_chunks.Chunk` s (:func:`prepare`)."""

from __future__ import annotations

import errno
import math
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ibjps.experiments.bench_chunks import Chunk, Query
from ibjps.experiments.peers import check_peers
from ibjps.grid.formats import load_map
from ibjps.grid.formats.scenarios import load_scenarios, validate_scenarios
from ibjps.search.presets import resolve

__all__ = ["REL_TOL", "BenchError", "BenchSpec", "MapJob", "check_algorithms", "find_scenario_files",
           "length_tolerances", "make_chunks", "parse_buckets", "prepare", "select"]

SQRT2 = math.sqrt(2.0)
#: the relative tolerance every length comparison allows at least
REL_TOL = 1e-6
#: the error of the sqrt(2) the MovingAI generators summed with (float32), per diagonal move
_GEN_SQRT2_ERR = abs(float(np.float32(SQRT2)) - SQRT2)


class BenchError(ValueError):
    """Bad benchmark input (no scenario file, bad filter, ...): a user error."""


@dataclass(frozen=True)
class MapJob:
    """The selected queries of one ``.scen`` file and the map they are on."""

    map_name: str
    map_path: str
    scen_file: str
    queries: tuple[Query, ...]


@dataclass(frozen=True)
class BenchSpec:
    """What to run. ``workers=0`` and no ``scheduler``: in this process."""

    inputs: tuple[str, ...]
    algorithms: tuple[str, ...] = ("jps",)
    buckets: tuple[tuple[int, int], ...] | None = None
    limit: int | None = None
    seed: int | None = None
    repeats: int = 1
    peers: tuple[str, ...] = ()
    peer_limit: int | None = None
    workers: int = 0
    scheduler: str | None = None
    chunk_size: int | None = None


# =========================================================================== input and filters
def find_scenario_files(inputs: Iterable) -> list[Path]:
    """The ``.scen`` files named by ``inputs`` (files, or directories searched recursively), sorted per
    input, without duplicates."""
    out, seen = [], set()
    inputs = list(inputs)
    if not inputs:
        raise BenchError("no input: give .map.scen files or directories holding them")
    for item in inputs:
        p = Path(item)
        if not p.exists():
            raise FileNotFoundError(errno.ENOENT, "no such file or directory", str(p))
        found = sorted(q for q in p.rglob("*.scen") if q.is_file()) if p.is_dir() else [p]
        if p.is_dir() and not found:
            raise BenchError(f"{p}: no .scen file in this directory or below")
        for q in found:
            key = q.resolve()
            if key not in seen:
                seen.add(key)
                out.append(q)
    return out


def parse_buckets(text: str | None) -> tuple[tuple[int, int], ...] | None:
    """``"0-10,15,20-"`` -> ((0, 10), (15, 15), (20, inf-ish)); ``None``/empty -> no filter."""
    if text is None or not text.strip():
        return None
    ranges = []
    for part in text.split(","):
        part = part.strip()
        try:
            if "-" in part:
                lo, _, hi = part.partition("-")
                a = int(lo) if lo.strip() else 0
                b = int(hi) if hi.strip() else 2**62
            else:
                a = b = int(part)
        except ValueError:
            raise BenchError(f"bad bucket range {part!r} in {text!r}: use N, A-B, A- or -B "
                             "(comma separated, integers)") from None
        if a < 0 or b < a:
            raise BenchError(f"bad bucket range {part!r} in {text!r}: need 0 <= A <= B")
        ranges.append((a, b))
    return tuple(ranges)


def length_tolerances(scen_path) -> dict[int, float]:
    """Line -> allowed |length - optimal| for a ``.scen`` file, from how its lengths are printed.

    The MovingAI files print ``%g`` (6 significant digits; most families), ``%.8f`` (street) or ``%.2f``
    (bg512), from lengths summed with an inexact sqrt(2) (``float32`` in most generators). So a length may be
    off by half a unit of the last printed digit plus that constant's error on every possible diagonal move
    (``length / sqrt 2``), plus 1e-9 for our own sums; never less than :data:`REL_TOL` relative. A file whose
    lengths all have the same number of decimals is read as fixed-point with that many, otherwise as ``%g``.
    """
    texts = {}
    lines = Path(scen_path).read_text().splitlines()
    for i, line in enumerate(lines[1:], start=2):
        words = line.split()
        if len(words) >= 9:
            texts[i] = words[8]
    decimals = {len(t.partition(".")[2]) if "e" not in t.lower() else -1 for t in texts.values()}
    fixed = len(decimals) == 1 and min(decimals) > 0
    out = {}
    for i, t in texts.items():
        v = abs(float(t))
        if fixed:
            half = 0.5 * 10.0 ** -min(decimals)
        else:
            half = 0.5 * 10.0 ** (math.floor(math.log10(v)) - 5) if v > 0 else 0.0
        out[i] = max(half + v / SQRT2 * _GEN_SQRT2_ERR + 1e-9, REL_TOL * v)
    return out


def _rng_for(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


def _pick(items: list, limit: int | None, seed: int | None, name: str) -> list:
    """At most ``limit`` of ``items`` (ordered by bucket, line): spread evenly over them, or a seeded random
    sample; returned in file order."""
    if limit is None or limit >= len(items):
        return items
    if limit <= 0:
        return []
    if seed is None:
        idx = np.unique(np.linspace(0, len(items) - 1, limit).round().astype(int))
    else:
        idx = np.sort(_rng_for(seed, name).choice(len(items), size=limit, replace=False))
    return [items[int(i)] for i in idx]


def _map_file(scen) -> Path:
    path = scen.map_path()
    if not path.exists():
        raise FileNotFoundError(errno.ENOENT, f"map file not found (referenced by the scenario file {scen.path})",
                                str(path))
    return path


def select(spec: BenchSpec) -> list[MapJob]:
    """Read, filter and check the scenarios of ``spec`` (one :class:`MapJob` per ``.scen`` file)."""
    if spec.limit is not None and spec.limit < 1:
        raise BenchError(f"--limit must be at least 1, got {spec.limit}")
    if spec.seed is not None and spec.limit is None:
        raise BenchError("--seed draws a random sample of --limit queries per map: give --limit too")
    if spec.peer_limit is not None and spec.peer_limit < 0:
        raise BenchError(f"--peer-limit must be >= 0, got {spec.peer_limit}")
    jobs = []
    for scen_path in find_scenario_files(spec.inputs):
        scen = load_scenarios(scen_path)
        map_path = _map_file(scen)
        grid = load_map(map_path)
        validate_scenarios(scen, grid)
        items = sorted(scen, key=lambda sc: (sc.bucket, sc.line))
        if spec.buckets is not None:
            items = [sc for sc in items if any(a <= sc.bucket <= b for a, b in spec.buckets)]
        items = _pick(items, spec.limit, spec.seed, map_path.stem)
        items.sort(key=lambda sc: sc.line)
        peer_lines = {sc.line for sc in _pick(sorted(items, key=lambda sc: (sc.bucket, sc.line)),
                                             spec.peer_limit, None, map_path.stem)}
        tol = length_tolerances(scen_path)
        name = map_path.name.removesuffix(".map")
        queries = tuple(
            Query(map_name=name, scen_file=str(scen_path), line=sc.line, bucket=sc.bucket, start=tuple(sc.start),
                  goal=tuple(sc.goal), optimal_length=float(sc.optimal_length),
                  tolerance=tol.get(sc.line, REL_TOL * sc.optimal_length + 1e-9), with_peers=sc.line in peer_lines)
            for sc in items)
        if queries:
            jobs.append(MapJob(name, str(map_path), str(scen_path), queries))
    if not jobs:
        raise BenchError("no scenario is left after the filters (check --buckets and --limit)")
    return jobs


def check_algorithms(names: Sequence[str]) -> tuple[str, ...]:
    """The algorithm names, each checked with :func:`ibjps.search.presets.resolve` (``ValueError`` if
    unknown), duplicates dropped."""
    out = []
    for name in names:
        name = name.strip()
        if not name:
            continue
        resolve(name)
        if name not in out:
            out.append(name)
    if not out:
        raise BenchError("no algorithm given")
    return tuple(out)


def make_chunks(jobs: Sequence[MapJob], spec: BenchSpec) -> list[Chunk]:
    """Cut the jobs into chunks of one map each: a map's queries are split into equal parts of at most
    ``chunk_size`` (default: about 16 chunks per worker over the whole run, at least 25 queries each)."""
    total = sum(len(j.queries) for j in jobs)
    size = spec.chunk_size
    if size is None:
        parallel = max(1, spec.workers) if spec.scheduler is None else max(2, spec.workers)
        size = total if (spec.workers == 0 and spec.scheduler is None) else max(25, math.ceil(total / (16 * parallel)))
    if size < 1:
        raise BenchError(f"chunk size must be at least 1, got {size}")
    chunks = []
    for job in jobs:
        n = len(job.queries)
        parts = max(1, math.ceil(n / size))
        for k in range(parts):
            qs = job.queries[k * n // parts:(k + 1) * n // parts]
            if qs:
                chunks.append(Chunk(len(chunks), job.map_name, job.map_path, qs, spec.algorithms, spec.peers,
                                    spec.repeats))
    return chunks


def prepare(spec: BenchSpec) -> list[Chunk]:
    """Check ``spec`` and everything it names, and return the chunks of work (no planning yet)."""
    check_algorithms(spec.algorithms)
    check_peers(spec.peers)
    if spec.repeats < 1:
        raise BenchError(f"--repeats must be at least 1, got {spec.repeats}")
    if spec.workers < 0:
        raise BenchError(f"--workers must be >= 0, got {spec.workers}")
    if spec.workers and spec.scheduler:
        raise BenchError("give either --workers (local processes) or --scheduler (a Dask cluster), not both")
    return make_chunks(select(spec), spec)
