"""The one place that uses numba's private ``_nrt=False`` option: :func:`njit_no_nrt`.

The search kernels allocate nothing, so they are compiled without numba's reference counting (NRT): with
it, every array taken from the state tuple ``S`` inside the inlined helpers costs an atomic incref/decref
pair, which made an expansion about 7x slower (measured: 760 vs 107 ns per A* expansion on maze512-1-0).
``_nrt`` is not a public numba option, so it is used only here, for the numba range pinned in
``pyproject.toml`` (verified on 0.68.1); ``tests/test_numba_nrt.py`` fails if numba drops the option,
renames it, or starts emitting reference counting anyway. A kernel compiled this way must not allocate
(no new arrays, lists or tuples of arrays that outlive a call): nothing would free them.
"""

from __future__ import annotations

from numba import njit

__all__ = ["njit_no_nrt"]


def njit_no_nrt(**options):
    """``numba.njit(**options)`` with reference counting off, as a decorator: ``@njit_no_nrt(cache=True)``."""
    return njit(_nrt=False, **options)
