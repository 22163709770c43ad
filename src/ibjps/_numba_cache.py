"""Where numba caches the compiled kernels.

numba's ``cache=True`` checks only the source file of the cached function itself, so a change in a kernel it
calls from another module (state.py -> engine.py, say) would leave a stale, incompatible machine-code cache
(wrong results or a crash). The cache directory is therefore keyed by the content of every module of the
package that defines kernels or mentions ``njit`` (so also the compile-flag helper :mod:`ibjps.search.nrt`):
any edit of one, or an upgrade, starts a fresh cache. Older caches are removed once unused for an hour
(not at once: another process, of the previous version, may still be writing there).
A user's own ``NUMBA_CACHE_DIR`` wins.
Must run before any ``@njit(cache=True)`` function is defined, so ``ibjps/__init__.py`` imports it first.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
from pathlib import Path


def _last_used(cache_dir: Path) -> float:
    """Newest modification time in ``cache_dir`` (numba writes a file per kernel as it compiles)."""
    try:
        return max([cache_dir.stat().st_mtime] + [f.stat().st_mtime for f in cache_dir.rglob("*")])
    except OSError:
        return 0.0


def configure() -> None:
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha1()
    for f in sorted(pkg.rglob("*.py")):
        data = f.read_bytes()
        if b"njit" in data:  # the kernels' modules, and ibjps.search.nrt whose flags some are compiled with
            h.update(str(f.relative_to(pkg)).encode() + b"\0" + data)
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "ibjps"
    target = base / f"numba-{h.hexdigest()[:16]}"
    try:
        if not target.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            now = time.time()
            for old in base.glob("numba-*"):
                if old != target and now - _last_used(old) > 3600:
                    shutil.rmtree(old, ignore_errors=True)
    except OSError:
        return  # unwritable home: numba falls back to its own locations
    import numba

    numba.config.CACHE_DIR = str(target)


configure()
