"""The bootstrap over replicates.  Our own resampling (not
scipy.stats.bootstrap): one index vector per resample is shared by every
array with the same replicate count (or tag), which keeps replicate r of
every file together; under common random numbers that makes the sem of a
difference between conditions a paired bootstrap.  Undefined draws (NaN)
are left out and counted."""

from __future__ import annotations

import math
import warnings

import numpy as np

# the defaults; a targets file's `bootstrap` entry overrides both
N_BOOT = 400
COVERAGE = 0.95


def _nanmean(a, axis=-1):
    """np.nanmean over `axis`, all-NaN giving NaN without a warning.  A float
    array without NaN (nearly every draw) takes nanmean's own sum and division
    directly, the same numbers without its copy, mask and warning filter: the
    bootstrap calls this some 10^5 times per report.  (nanmean sums a copy
    that keeps a contiguous array's layout; a strided one takes nanmean.)"""
    a = np.asarray(a)
    if (a.dtype == np.float64 and a.size and (a.flags.c_contiguous or a.flags.f_contiguous)
            and not np.isnan(a).any()):
        return np.add.reduce(a, axis=axis) / a.shape[axis]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN (all slipped) -> NaN
        return np.nanmean(a, axis=axis)


def boot_draws(fn, arrays, rng, n_boot=N_BOOT, tags=None):
    """fn(*arrays) and n_boot bootstrap draws of it.  The last axis of each
    array is its replicates; arrays with the same tag (default: their
    replicate count) are resampled with the same indices (paired)."""
    tags = [a.shape[-1] for a in arrays] if tags is None else list(tags)
    sizes = {}
    for a, t in zip(arrays, tags):
        if sizes.setdefault(t, a.shape[-1]) != a.shape[-1]:
            raise ValueError(f"arrays paired under tag {t!r} have different replicate counts")
    value = float(fn(*arrays))
    draws = np.empty(n_boot)
    for i in range(n_boot):
        idx = {t: rng.integers(0, n, n) for t, n in sizes.items()}
        draws[i] = fn(*[a[..., idx[t]] for a, t in zip(arrays, tags)])
    return value, draws


def summarize_draws(value, draws, n, coverage=COVERAGE):
    """(sem, (lo, hi), undefined fraction); sem and interval NaN ('n/a') with
    fewer than 2 replicates or 3 defined draws."""
    ok = np.isfinite(draws)
    undefined = float(1.0 - ok.mean()) if draws.size else 1.0
    if n < 2 or ok.sum() < 3:
        return math.nan, (math.nan, math.nan), undefined
    q = 100 * (1 - coverage) / 2
    d = draws[ok]
    lo, hi = np.percentile(d, [q, 100 - q])
    # draws that are all equal (a statistic on a grid, e.g. a crossing load)
    # have no spread: std's mean would leave a round-off sem of ~1e-17
    sem = 0.0 if d.min() == d.max() else float(d.std(ddof=1))
    return sem, (float(lo), float(hi)), undefined


def _nrep(arrays):
    return int(min(a.shape[-1] for a in arrays))
