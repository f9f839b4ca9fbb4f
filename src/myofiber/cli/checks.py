"""The checks a command makes before it runs anything: finite and positive
values, the frequency, replicate and job bounds of docs/reliability.md, the
run's size, and no NaN reported as a result.  A failed check raises
UsageError (exit 2, one line).  The Python API makes the same checks."""

from __future__ import annotations

import argparse
import math
import os

from .. import limits
from .common import UsageError


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return v


def _positive(name: str, value: float) -> float:
    if not value > 0:
        raise UsageError(f"{name} must be > 0, got {value!r}")
    return value


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def _frequency(f: float, ps, allow_zero: bool = False) -> float:
    if allow_zero and f <= 0:
        return f
    if not f > 0:
        raise UsageError(f"--frequency must be > 0 Hz for this protocol (it needs stimulation), got {f!r}")
    try:
        return limits.check_frequency(f, ps["h_ap"])
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _replicates(n: int) -> int:
    try:
        return limits.check_replicates(n)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _run_size(kind: str, ps, compiled=None, **kw) -> float:
    """Refuse a run whose estimated excitation steps or records exceed the
    documented limits (docs/reliability.md); returns its records.  `compiled`:
    the protocol file `simulate` runs (else the paper protocol `kind`)."""
    from .. import protocols
    from ..protocols import schedule

    if compiled is not None:
        steps, records = schedule.run_size(compiled, ps)
    else:
        steps, records = protocols.run_size(kind, ps, **kw)
    try:
        limits.check_run_size(steps, records)
    except ValueError as exc:
        raise UsageError(f"{exc}; nothing run") from None
    return records


def _jobs(jobs: int, work_items: int) -> int:
    top = min(work_items, _cpus())
    if not 1 <= jobs <= top:
        raise UsageError(f"--jobs must be in [1, {top}] (min of the {work_items} replicate run(s) and "
                         f"{_cpus()} CPU(s)), got {jobs}")
    return jobs


def _check_finite_results(ds, names, what):
    """A run whose observables are NaN without having slipped is a failure of
    the model or its parameters, not a result (docs/reliability.md)."""
    import numpy as np

    for name in names:
        if name not in ds:
            continue
        v = ds[name]
        bad = ~np.isfinite(v.values)
        if "slipped" in ds and ds["slipped"].dims == v.dims:
            bad &= ds["slipped"].values == 0
        if bad.any():
            idx = np.argwhere(bad)[0]
            where = ", ".join(f"{d} {v[d].values[i] if d in v.coords else i}" for d, i in zip(v.dims, idx))
            raise UsageError(f"{what}: {name} is not finite at {where} without a slip "
                             f"({int(bad.sum())} value(s)); nothing written")
