"""How the kernels are compiled: Numba's `njit`, with its on-disk cache
placed in a directory keyed by the package's source.

Every kernel module imports `njit` from here, so the cache directory is set
before the first kernel is decorated and `import myofiber` itself loads no
Numba (a command that only reads files or plots starts without it)."""

from __future__ import annotations

import hashlib
import os
import sys
from pathlib import Path

from numba import njit
from numba.core import config

__all__ = ["njit", "compile_notice"]

KERNEL_IMPORT = b"from .jit import njit"  # how a kernel module takes its compiler
# a module without kernels whose constants the kernels compile in (layout.py)
KERNEL_LAYOUT = b"# kernel layout: the compiled kernels read the constants of this file"


def _numba_cache_dir() -> str:
    """A Numba cache directory keyed by the hash of the kernels' source.

    Numba invalidates a cached function when its own file changes, not when
    a function it calls from another module does (e.g. the engine's kernel
    keeps a stale copy of an edited excitation step).  Keying the cache on
    the source of every module that compiles kernels (those that take
    `njit` from here, this one, and those marked with KERNEL_LAYOUT) makes compiled code always match the
    source, while an edit of the Python layers above them keeps the cache.
    Below NUMBA_CACHE_DIR if set, else the package's __pycache__ (or the
    user's cache directory when the package is not writable)."""
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(pkg.glob("*.py")):
        src = f.read_bytes()
        if f.name == "jit.py" or KERNEL_IMPORT in src or KERNEL_LAYOUT in src:
            h.update(f.name.encode())
            h.update(src)
    base = os.environ.get("NUMBA_CACHE_DIR")
    if not base:
        base = str(pkg / "__pycache__") if os.access(pkg, os.W_OK) else str(
            Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "myofiber")
    return os.path.join(base, f"numba-{h.hexdigest()[:16]}")


def _cache_writable(path: str) -> bool:
    """Can compiled kernels be saved in `path`?  (A probe file: os.access
    says yes to root on a read-only file system.)"""
    try:
        os.makedirs(path, exist_ok=True)
        probe = os.path.join(path, f".probe-{os.getpid()}")
        with open(probe, "w"):
            pass
        os.unlink(probe)
        return True
    except OSError:
        return False


KEEP_CACHES = 3           # other source versions' caches kept (a switch of branch back and forth)
STALE_CACHE_S = 86400.0   # and none touched within this time is removed (a run of another version)


def _prune_caches(current: str, keep: int = KEEP_CACHES, stale_s: float = STALE_CACHE_S) -> list[str]:
    """Remove the caches of other source versions beside `current` (each
    edit of the package makes a new one, ~5 MB), except the `keep` most
    recently used and any used within `stale_s` seconds.  Best effort: a
    cache another process removes or still holds is left to it."""
    import shutil
    import time

    base, mine = os.path.split(current)
    try:
        others = [e for e in os.scandir(base) if e.name.startswith("numba-") and e.name != mine and e.is_dir()]
        others.sort(key=lambda e: e.stat().st_mtime, reverse=True)
    except OSError:
        return []
    now, removed = time.time(), []
    for e in others[keep:]:
        try:
            if now - e.stat().st_mtime > stale_s:
                shutil.rmtree(e.path)
                removed.append(e.path)
        except OSError:
            pass
    return removed


def _set_numba_cache() -> None:
    config.CACHE_DIR = _numba_cache_dir()
    if not os.path.isdir(config.CACHE_DIR):  # a new source version: the time to drop old ones
        _prune_caches(config.CACHE_DIR)
    if not _cache_writable(config.CACHE_DIR):
        # Numba then tries its other locations and, failing those, silently
        # compiles every kernel again in each run (about 90 s)
        print(f"myofiber: warning: the Numba cache {config.CACHE_DIR} cannot be written; the kernels may be "
              "compiled again in every run (about 90 s). Set NUMBA_CACHE_DIR to a writable directory.",
              file=sys.stderr)


_set_numba_cache()


BLAS_PROBE = "scipy.linalg.cython_blas"


def _blas_probe_alone() -> None:
    """Numba's first load of a cached kernel imports `numba.np.arraymath`,
    which imports `scipy.linalg.cython_blas` only to learn that a BLAS exists
    (`_check_blas`).  That import runs the whole `scipy.linalg` package
    first: 0.12 s of each job's start-up, for kernels that call no BLAS.  So
    the one extension module is loaded under its full name, arraymath is
    imported (its probe finds the module in `sys.modules`), and the entry is
    removed again: a later `import scipy.linalg` runs the package as usual,
    and the extension's import returns this same module.  Best effort:
    without the file, the probe makes its own import."""
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    import importlib.machinery
    import importlib.util

    try:
        import scipy
    except ImportError:
        return
    folder = Path(scipy.__file__).parent / "linalg"
    path = next((folder / f"cython_blas{x}" for x in importlib.machinery.EXTENSION_SUFFIXES
                 if (folder / f"cython_blas{x}").is_file()), None)
    if path is None:
        return
    spec = importlib.util.spec_from_file_location(BLAS_PROBE, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[BLAS_PROBE] = module
    try:
        spec.loader.exec_module(module)
        import numba.np.arraymath  # noqa: F401  (its BLAS probe runs now)
    finally:
        del sys.modules[BLAS_PROBE]


_blas_probe_alone()


def compile_notice() -> None:
    """Say once (per process tree, on stderr) that the engine is being
    compiled when its Numba cache for this source does not exist yet, so a
    first call's minute of silence is not taken for a hang."""
    if os.environ.get("MYOFIBER_COMPILE_NOTICE"):
        return
    os.environ["MYOFIBER_COMPILE_NOTICE"] = "1"  # inherited by worker processes
    if not any(Path(config.CACHE_DIR).rglob("engine.run_kernel-*.nbi")):
        print("myofiber: compiling the engine, about a minute, once per version", file=sys.stderr, flush=True)
