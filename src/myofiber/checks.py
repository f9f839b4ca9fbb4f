"""The checks of a run's arguments before it runs, shared by the command line
and the Python API.  Each raises ValueError with one line naming the
argument: the CLI passes its option (`--replicates`), the API its keyword
(`replicates`).  The CLI turns the error into exit 2; the API lets it
propagate.  The bounds themselves live in `limits`."""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Iterable

from . import limits

__all__ = ["integer", "number", "positive", "frequency", "replicates", "jobs", "cpus", "loads", "seed",
           "records", "run_size", "finite_results"]


def _type(value) -> str:
    return f"{value!r} ({type(value).__name__})"


def integer(value, name: str) -> int:
    """An int (numpy integers too); a bool, a float or a string is refused
    rather than converted, so `replicates='2'` names the argument."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{name} must be an integer, got {_type(value)}")
    return int(value)


def number(value, name: str) -> float:
    """A finite real number (not a bool, not a string)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a number, got {_type(value)}")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def positive(value, name: str) -> float:
    v = number(value, name)
    if not v > 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def frequency(f, ps, name: str = "--frequency", allow_zero: bool = False) -> float:
    """A stimulation frequency: > 0 (or 0 for no stimulation where the run
    allows it), and resolved by the fine step h_ap (limits.check_frequency).
    A negative frequency is no stimulation the model knows: refused."""
    f = number(f, name)
    if allow_zero and f == 0:
        return f
    if allow_zero and f < 0:
        raise ValueError(f"{name} must be >= 0 Hz (0: no stimulation), got {f!r}")
    if not f > 0:
        raise ValueError(f"{name} must be > 0 Hz for this protocol (it needs stimulation), got {f!r}")
    try:
        return limits.check_frequency(f, ps["h_ap"])
    except ValueError as exc:
        raise ValueError(str(exc).replace("--frequency", name, 1)) from None


def replicates(n, name: str = "--replicates") -> int:
    n = integer(n, name)
    try:
        return limits.check_replicates(n)
    except ValueError as exc:
        raise ValueError(str(exc).replace("--replicates", name, 1)) from None


def seed(value, name: str = "--seed") -> int:
    v = integer(value, name)
    if v < 0:
        raise ValueError(f"{name} must be >= 0, got {v}")
    return v


def cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def jobs(n, work_items: int, name: str = "--jobs") -> int:
    """Worker processes: 1 to min(replicate runs, CPUs)."""
    n = integer(n, name)
    top = min(work_items, cpus())
    if not 1 <= n <= top:
        raise ValueError(f"{name} must be in [1, {top}] (min of the {work_items} replicate run(s) and "
                         f"{cpus()} CPU(s)), got {n}")
    return n


def loads(values, name: str = "--load-pN") -> list[float]:
    """Loads (pN): a sequence of finite numbers > 0, at least one, none twice.
    A string or a single number is refused, not iterated or wrapped."""
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise ValueError(f"{name} must be a sequence of loads in pN, got {_type(values)}")
    out = [number(x, f"{name} values") for x in values]
    if not out:
        raise ValueError(f"{name} must list at least one load")
    for x in out:
        if not x > 0:
            raise ValueError(f"{name} values must be > 0, got {x!r}")
    if len(set(out)) != len(out):
        raise ValueError(f"{name} lists a load twice: {out}")
    return out


def records(duration_ms, sample_ms, names=("--duration-ms", "--sample-ms")) -> None:
    """An excitation run's sampling: both > 0, sample <= duration, at most
    limits.MAX_SAMPLES records."""
    positive(duration_ms, names[0])
    positive(sample_ms, names[1])
    try:
        limits.check_records(duration_ms, sample_ms)
    except ValueError as exc:
        raise ValueError(str(exc).replace("--duration-ms", names[0]).replace("--sample-ms", names[1])) from None


def run_size(kind: str, ps, compiled=None, **kw) -> float:
    """Refuse a run whose estimated excitation steps or records exceed the
    documented limits; returns its records.  `compiled`: a compiled protocol
    file (else the paper protocol `kind`, with its keyword values)."""
    from . import protocols
    from .protocols import schedule

    if compiled is not None:
        steps, n = schedule.run_size(compiled, ps)
    else:
        steps, n = protocols.run_size(kind, ps, **kw)
    try:
        limits.check_run_size(steps, n)
    except ValueError as exc:
        raise ValueError(f"{exc}; nothing run") from None
    return n


def finite_results(ds, names, what: str) -> None:
    """A run whose observables are NaN without having slipped is a failure of
    the model or its parameters, not a result.  The slip flag is broadcast
    over the variable's other dimensions (a replicate's trace after its slip
    is NaN by design)."""
    import numpy as np

    def arrays(name):  # dims and values, of a Dataset's or a Record's variable
        v = ds[name]
        return tuple(v.dims), np.asarray(v.data)

    def coord(dim):
        return arrays(dim)[1] if dim in ds.coords and tuple(ds.coords[dim].dims) == (dim,) else None

    slipped = arrays("slipped") if "slipped" in ds else None
    for name in names:
        if name not in ds:
            continue
        dims, values = arrays(name)
        bad = ~np.isfinite(values)
        if slipped is not None and set(slipped[0]) <= set(dims):
            # the slip flag in the variable's order of dimensions, broadcast over the others
            sd, sv = slipped
            flag = np.transpose(sv, [sd.index(d) for d in dims if d in sd])
            bad = bad & (flag.reshape([n if d in sd else 1 for d, n in zip(dims, values.shape)]) == 0)
        if bad.any():
            idx = np.argwhere(bad)[0]
            where = ", ".join(f"{d} {coord(d)[i] if coord(d) is not None else i}" for d, i in zip(dims, idx))
            raise ValueError(f"{what}: {name} is not finite at {where} without a slip "
                             f"({int(bad.sum())} value(s)); nothing written")
