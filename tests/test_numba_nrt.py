"""numba's private ``_nrt=False`` (reference counting off) still exists and still does what the search
kernels rely on; if a numba upgrade drops, renames or changes it, these fail and say what to do.

It is used only through :func:`ibjps.search.nrt.njit_no_nrt`, for the numba range pinned in
``pyproject.toml``. To move to a newer numba: run these tests and the search tests on it, check the
speed (``benchmarks/bench_search.py``), then widen the pin.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numba
import numpy as np
from packaging.requirements import Requirement

from ibjps.search import engine, state
from ibjps.search.nrt import njit_no_nrt

ROOT = Path(__file__).resolve().parents[1]
HINT = ("numba's private _nrt option changed: ibjps.search.nrt relies on it for a 7x faster search; "
        "re-verify it on this numba or keep numba in the range pinned in pyproject.toml")


def _views(S):
    # takes arrays out of a tuple and slices one: with reference counting, each costs an incref/decref
    a = S[0]
    b = S[1]
    v = a[1:]
    return v[0] + b[0]


def _refcount_calls(dispatcher) -> int:
    ir = "".join(dispatcher.inspect_llvm().values())
    return len(re.findall(r"NRT_(?:incref|decref)", ir))


def test_nrt_false_compiles_without_reference_counting():
    S = (np.arange(4.0), np.arange(3.0))
    counted = numba.njit(_views)
    uncounted = njit_no_nrt()(_views)
    assert counted(S) == uncounted(S) == 1.0
    # the probe is meaningful: the ordinary compile does count references here
    assert _refcount_calls(counted) > 0
    assert _refcount_calls(uncounted) == 0, HINT


def test_the_search_kernels_use_the_helper():
    for kernel in (engine.search, engine.count_jump_points, state.begin_query):
        assert kernel.targetoptions.get("_nrt") is False, f"{kernel.__name__}: compiled with reference counting"


def test_private_option_only_behind_the_helper():
    option = re.compile(r"\b_nrt\b")  # the option itself, not names such as njit_no_nrt
    users = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "src").rglob("*.py") if option.search(p.read_text()))
    assert users == ["src/ibjps/search/nrt.py"]


def test_installed_numba_is_in_the_pinned_range():
    deps = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    req = next(Requirement(d) for d in deps if Requirement(d).name == "numba")
    assert req.specifier, "pin the numba range _nrt=False was verified on"
    assert req.specifier.contains(numba.__version__), (
        f"numba {numba.__version__} is outside the verified range {req.specifier}: {HINT}")
