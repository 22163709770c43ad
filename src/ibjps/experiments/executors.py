"""Where the benchmark's chunks run: this process, local processes, or a Dask distributed cluster.

All three run the same function (:func:`ibjps.experiments.bench_chunks.run_chunk`) on the same chunks, so they
return the same rows (timings aside). Each worker process keeps one Planner per map it has seen, and is warmed
(kernels loaded from numba's disk cache, or compiled) before it gets work. Big chunks are handed out first.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed

from ibjps.experiments._deps import require
from ibjps.experiments.bench_chunks import Chunk, ChunkResult, run_chunk, warm_process


def describe(workers: int = 0, scheduler: str | None = None) -> str:
    if scheduler:
        return f"dask distributed cluster at {scheduler}"
    if workers:
        return f"{workers} local process{'es' if workers > 1 else ''} (spawned)"
    return "in-process"


def _algorithms(chunks: Sequence[Chunk]) -> tuple[str, ...]:
    return tuple(dict.fromkeys(a for c in chunks for a in c.algorithms))


def _by_cost(chunks: Sequence[Chunk]) -> list[Chunk]:
    return sorted(chunks, key=lambda c: (-c.cost, c.index))


def run_inline(chunks: Sequence[Chunk], on_queries: Callable[[int], None] | None = None) -> list[ChunkResult]:
    """Every chunk in this process, in order (progress per query)."""
    warm_process(_algorithms(chunks))
    return [run_chunk(c, on_queries) for c in chunks]


def run_processes(chunks: Sequence[Chunk], workers: int,
                  on_queries: Callable[[int], None] | None = None) -> list[ChunkResult]:
    """The chunks on ``workers`` spawned local processes (progress per chunk)."""
    ctx = multiprocessing.get_context("spawn")
    out = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=warm_process,
                             initargs=(_algorithms(chunks),)) as pool:
        futures = {pool.submit(run_chunk, c): c for c in _by_cost(chunks)}
        for fut in as_completed(futures):
            res = fut.result()
            out.append(res)
            if on_queries is not None:
                on_queries(len(futures[fut].queries))
    return out


def run_dask(chunks: Sequence[Chunk], scheduler: str, on_queries: Callable[[int], None] | None = None,
             timeout_s: float = 20.0) -> list[ChunkResult]:
    """The chunks on the Dask distributed cluster whose scheduler is at ``scheduler`` (``tcp://HOST:PORT``).
    The workers must be able to import this version of ibjps and read the map files at the same paths."""
    distributed = require("distributed", "--scheduler (running on a Dask cluster)",
                          "install it with: pip install 'ibjps[distributed]'")
    try:
        client = distributed.Client(scheduler, timeout=timeout_s, set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise ConnectionError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        if not client.scheduler_info().get("workers"):
            client.wait_for_workers(1, timeout=timeout_s)
        client.run(warm_process, _algorithms(chunks))
        ordered = _by_cost(chunks)
        # a higher priority starts first: the big chunks; pure=False: every chunk is a fresh task
        futures = [client.submit(run_chunk, c, pure=False, priority=len(ordered) - i) for i, c in enumerate(ordered)]
        sizes = {f.key: len(c.queries) for f, c in zip(futures, ordered, strict=True)}
        out = []
        for fut in distributed.as_completed(futures, loop=client.loop):
            out.append(fut.result())
            if on_queries is not None:
                on_queries(sizes[fut.key])
            fut.release()
        return out
    finally:
        client.close()


def execute(chunks: Sequence[Chunk], workers: int = 0, scheduler: str | None = None,
            on_queries: Callable[[int], None] | None = None) -> list[ChunkResult]:
    """Run ``chunks`` on the executor the arguments select (see :func:`describe`)."""
    if scheduler:
        return run_dask(chunks, scheduler, on_queries)
    if workers:
        return run_processes(chunks, workers, on_queries)
    return run_inline(chunks, on_queries)
