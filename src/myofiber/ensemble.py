"""Replicate ensembles (docs/model/engine.md, docs/model/observables.md): per-replicate seeds from
`numpy.random.SeedSequence`, the parallel map (no state shared between
replicates), and the summaries over the `replicate` dimension (CF
`realization`: mean, sd, sem, n with `cell_methods`).  The protocols'
ensembles live in the `protocols` package."""

from __future__ import annotations

import hashlib
import json
import math
import os
import signal
import sys
import threading
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np

from . import observables as obs
from .jit import compile_notice


def condition_key(label: str) -> int:
    """A stable 32-bit integer for a condition label (seed derivation)."""
    return int(hashlib.sha256(label.encode()).hexdigest()[:8], 16)


def replicate_seed(base_seed: int, label: str, replicate: int) -> np.random.SeedSequence:
    """Seed of one replicate: (base seed, condition, replicate index)."""
    if base_seed < 0:
        raise ValueError(f"seed must be >= 0, got {base_seed}")
    return np.random.SeedSequence(int(base_seed), spawn_key=(condition_key(label), int(replicate)))


def _progress(n, desc):
    # a bar in a terminal, and a widget in a notebook (tqdm.auto picks it)
    if sys.stderr.isatty() or "ipykernel" in sys.modules:
        try:
            from tqdm.auto import tqdm
            return tqdm(total=n, desc=desc, file=sys.stderr, leave=False)
        except ImportError:  # pragma: no cover
            pass
    return None


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP during a run (a scheduler's cancel or time-out, a
    closed terminal): raised like Ctrl-C's KeyboardInterrupt, so the pool is
    stopped and nothing is written; the CLI exits with 128 + signum."""

    def __init__(self, signum):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)
_PARENT = None  # in a worker: the PID of the process that started it


def _raise_terminated(signum, frame):
    raise Terminated(signum)


def _timed(fn, item):
    if _PARENT is not None and os.getppid() != _PARENT:
        os._exit(1)  # the parent is gone (reparented): stop before the next replicate
    t0 = time.perf_counter()
    row = fn(item)
    return row, time.perf_counter() - t0


def _die_with_parent(parent: int) -> None:
    """Linux: the kernel sends SIGTERM when the parent dies, even by SIGKILL
    (prctl PR_SET_PDEATHSIG); elsewhere the check in _timed remains."""
    global _PARENT
    _PARENT = parent
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):  # pragma: no cover (no libc prctl)
            pass
    if os.getppid() != parent:  # died before prctl took effect
        os._exit(1)


def _worker_init(parent: int | None = None):
    # a Ctrl-C reaches the whole process group: workers leave quietly (no
    # traceback each) and the parent reports the interrupt once
    signal.signal(signal.SIGINT, lambda *_: os._exit(130))
    # the parent's handlers (inherited through fork) are for the parent: a
    # worker ends at once on SIGTERM/SIGHUP
    for s in STOP_SIGNALS:
        signal.signal(s, signal.SIG_DFL)
    if parent is not None:
        _die_with_parent(parent)


def _stop_workers(pool) -> None:
    # end the workers, so the broken pool fails the pending futures
    # (cancelling them instead races with that in CPython < 3.12, gh-107219,
    # and prints a thread traceback)
    for proc in list(getattr(pool, "_processes", {}).values()):
        proc.terminate()


def _map(fn, items, jobs: int, desc: str, progress=None):
    """Map in order (serial, or a process pool); results in input order.
    `progress(i, row, seconds)`, if given, is called as each result arrives
    (in order) instead of drawing the terminal bar.  SIGTERM and SIGHUP
    raise `Terminated` (in the main thread), which stops the pool; workers
    also end when the parent dies."""
    compile_notice()  # before the workers start: they inherit that it was said
    bar = _progress(len(items), desc) if progress is None else None
    out = []
    fn = partial(_timed, fn)
    main = threading.current_thread() is threading.main_thread()
    old = {s: signal.signal(s, _raise_terminated) for s in STOP_SIGNALS} if main else {}
    try:
        if jobs > 1 and len(items) > 1:
            with ProcessPoolExecutor(max_workers=jobs, initializer=_worker_init,
                                     initargs=(os.getpid(),)) as pool:
                try:
                    futures = [pool.submit(fn, it) for it in items]
                    for i, f in enumerate(futures):
                        r, dt = f.result()
                        out.append(r)
                        bar and bar.update()
                        progress and progress(i, r, dt)
                except KeyboardInterrupt:  # Ctrl-C, or Terminated
                    _stop_workers(pool)
                    raise
        else:
            for i, it in enumerate(items):
                r, dt = fn(it)
                out.append(r)
                bar and bar.update()
                progress and progress(i, r, dt)
    finally:
        for s, h in old.items():
            signal.signal(s, h)
    if bar:
        bar.close()
    return out


# ---- dataset helpers ------------------------------------------------------------
STATS = ("mean", "sd", "sem", "n")


def declared_units(names, extra=None) -> dict:
    """{variable: unit} of observables `names` and their summaries (units
    of observables.py; `_n` is a count), plus `extra`."""
    out = dict(extra or {})
    for name in names:
        unit = obs.UNITS.get(name, "1")
        out |= {name: unit, f"{name}_mean": unit, f"{name}_sd": unit, f"{name}_sem": unit, f"{name}_n": "1"}
    return out


def summary_attrs(name: str, stat: str, units: str, long_name: str | None = None) -> dict:
    """CF attributes of a summary over `replicate` (CF `realization`): the
    mean and sd carry cell_methods, the sem says what it is in its long_name
    (CF has no cell method for it), the mean points at its spread."""
    what = long_name or name
    if stat == "mean":
        return {"units": units, "long_name": f"mean over replicates of the {what} (slipped runs excluded)",
                "cell_methods": "realization: mean",
                "ancillary_variables": f"{name}_sd {name}_sem {name}_n"}
    if stat == "sd":
        return {"units": units, "long_name": f"standard deviation over replicates of the {what}",
                "cell_methods": "realization: standard_deviation"}
    if stat == "sem":
        return {"units": units, "long_name": f"standard error of the mean over replicates of the {what} "
                                             "(sd / sqrt(n))"}
    if stat == "n":
        return {"units": "1", "long_name": f"number of replicates with a finite {what}"}
    raise ValueError(f"unknown summary statistic {stat!r}")


def summary_arrays(values, axis: int) -> dict:
    """mean, sd, sem and n over `axis` (the replicates) of `values`; NaN
    entries (slipped runs) are left out, and sd and sem are NaN where n <= 1."""
    values = np.asarray(values)
    n = np.sum(~np.isnan(values), axis=axis).astype(np.int32)
    with warnings.catch_warnings():
        # n <= 1 (one replicate, or all slipped): NaN on purpose, masked below
        warnings.simplefilter("ignore", RuntimeWarning)
        sd = np.where(n > 1, np.nanstd(values, axis=axis, ddof=1), np.nan)
        mean = np.nanmean(values, axis=axis)
    return {"mean": mean, "sd": sd, "sem": sd / np.sqrt(n), "n": n}


def _summaries(name, dims, values, attrs) -> dict:
    """{name_stat: (dims, values, attrs)} of one per-replicate variable."""
    units = attrs.get("units", "1")
    ln = attrs.get("long_name", name)
    axis = dims.index("replicate")
    rest = tuple(d for d in dims if d != "replicate")
    # the summaries get their own attributes only, not the source's (e.g. a
    # per-replicate time mean's cell_methods)
    return {f"{name}_{stat}": (rest, v, summary_attrs(name, stat, units, ln))
            for stat, v in summary_arrays(values, axis).items()}


def summarize(ds, names):
    """Add mean/sd/sem/n over `replicate` (slipped runs are NaN: excluded)
    to a Dataset or a Record, in place; returns it."""
    out = {}  # added in one update: one merge instead of four a variable
    for name in names:
        v = ds[name]
        out |= _summaries(name, tuple(v.dims), np.asarray(v.data), v.attrs)
    ds.update(out)
    return ds


def verify_summaries(ds, names, where: str = "input") -> None:
    """The stored summaries of `names` (those present of mean, sd, sem, n)
    are those of the per-replicate data (docs/reliability.md): a file whose summaries
    disagree with its data is refused, not passed on.  ValueError naming
    the variable and the first coordinate where they differ."""
    fresh = summarize(ds[list(names)].copy(), names)
    for name in names:
        for stat in STATS:
            key = f"{name}_{stat}"
            if key not in ds:
                continue
            a, b = ds[key].values.astype(float), fresh[key].values.astype(float)
            bad = ~np.isclose(a, b, rtol=1e-9, atol=0.0, equal_nan=True)
            if bad.any():
                i = np.argwhere(bad)[0]
                at = ", ".join(f"{d} {ds[key][d].values[j] if d in ds[key].coords else j}"
                               for d, j in zip(ds[key].dims, i))
                raise ValueError(f"{where}: {key} does not match the per-replicate {name}"
                                 f"{' at ' + at if at else ''} (stored {a[tuple(i)]:.6g}, "
                                 f"recomputed {b[tuple(i)]:.6g})")


def _var(dims, values, name, **attrs):
    """A data variable with the units and long name of observables.py."""
    a = {"units": obs.UNITS.get(name, "1"), "long_name": obs.LONG_NAMES.get(name, name)}
    a.update(attrs)
    return (dims, values, a)


def _frequency_coord(ds, frequency_hz):
    # a scalar coordinate: per-frequency files combine with expand_dims / combine_by_coords
    return ds.assign_coords(frequency=((), float(frequency_hz), {"units": "Hz", "long_name": "stimulation frequency"}))


def _replicate_coord(n):
    return ("replicate", np.arange(n), {"standard_name": "realization", "long_name": "replicate index", "units": "1"})


def _attrs(kind, base_seed, labels, protocol):
    return {"protocol": json.dumps(dict(kind=kind, **protocol), sort_keys=True, default=float),
            "seeds": json.dumps({"base_seed": base_seed,
                                 "derivation": "SeedSequence(base_seed, spawn_key=(condition_key(label), replicate))",
                                 "conditions": {lab: condition_key(lab) for lab in labels}}, sort_keys=True)}


def _check_replicates(n):
    if not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"replicates must be a positive integer, got {n!r}")


def concat_loads(datasets):
    """One force-velocity dataset of a (condition, frequency) from isotonic
    files of single loads (the pipeline runs one job per load)."""
    import xarray as xr

    datasets = sorted(datasets, key=lambda d: float(d["load"].values[0]))
    first = datasets[0]
    for d in datasets[1:]:
        for key in ("parameters_hash", "condition"):
            if d.attrs.get(key) != first.attrs.get(key):
                raise ValueError(f"cannot combine loads with different {key}: "
                                 f"{first.attrs.get(key)!r} vs {d.attrs.get(key)!r}")
        if float(d["frequency"]) != float(first["frequency"]):
            raise ValueError("cannot combine loads of different frequencies")
        if d.sizes["replicate"] != first.sizes["replicate"]:
            raise ValueError("cannot combine loads with different replicate counts")
    loads = [float(v) for d in datasets for v in d["load"].values]
    if len(set(loads)) != len(loads):
        raise ValueError(f"duplicate loads: {loads}")
    # scalar coordinates are set again on the result, not left to concat
    per_load = [d.drop_vars(["frequency", "condition"], errors="ignore") for d in datasets]
    ds = xr.concat(per_load, dim="load", combine_attrs="drop_conflicts")
    ds = _frequency_coord(ds, float(first["frequency"]))
    proto = json.loads(first.attrs["protocol"])
    proto["loads_pN"] = loads
    ds.attrs.update({k: first.attrs[k] for k in first.attrs if k not in ds.attrs})
    ds.attrs["protocol"] = json.dumps(proto, sort_keys=True)
    ds.attrs["seeds"] = json.dumps([json.loads(d.attrs["seeds"]) for d in datasets])
    return ds
