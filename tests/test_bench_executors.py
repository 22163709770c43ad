"""The benchmark's executors give the same rows (timings aside): in this process, on 2 local processes and on a
real Dask ``LocalCluster`` (scheduler and 2 worker processes on loopback)."""

from __future__ import annotations

import os

import pytest

from ibjps.experiments import bench


@pytest.fixture(scope="module")
def spec(movingai_dir):
    # two maps, several chunks per map (chunk_size), so chunks of one map land on different workers
    return bench.BenchSpec(inputs=(str(movingai_dir / "dao"), str(movingai_dir / "street" / "Berlin_0_256.map.scen")),
                           algorithms=("jps", "bjps", "ibjps"), limit=40, chunk_size=15)


@pytest.fixture(scope="module")
def inline_rows(spec):
    result = bench.run(spec)
    assert result.meta["chunks"] == 9 and result.problems == []
    return [r.without_timings() for r in result.rows]


def _same(result, inline_rows):
    rows = [r.without_timings() for r in result.rows]
    assert len(rows) == len(inline_rows) == 120 * 3
    assert rows == inline_rows
    assert all(r.time_s > 0 for r in result.rows)


def _in_workers(result):
    """The chunks ran in (one or both of) the worker processes, not here. (Which worker gets how many chunks
    is the executor's business: a worker that starts late may get none.)"""
    pids = result.meta["worker_pids"]
    assert 1 <= len(pids) <= 2 and os.getpid() not in pids


def test_local_processes_equal_inline(spec, inline_rows):
    result = bench.run(bench.BenchSpec(**{**spec.__dict__, "workers": 2}))
    _in_workers(result)
    _same(result, inline_rows)


def test_dask_local_cluster_equals_inline(spec, inline_rows):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        result = bench.run(bench.BenchSpec(**{**spec.__dict__, "scheduler": cluster.scheduler_address}))
    _in_workers(result)
    assert result.meta["executor"].startswith("dask")
    _same(result, inline_rows)
