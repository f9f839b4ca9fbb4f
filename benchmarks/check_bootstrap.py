"""Are the validation report's bootstrap sems right?  One force-velocity job
run with many base seeds: the spread of a statistic between the seeds
against its bootstrap sem within each (the report's bootstrap: 400 draws,
replicates resampled together across loads).  With --old, the same job from
another engine: do the two engines' means differ by more than the seeds'
spread allows?

    for s in $(seq 7001 7032); do
        myofiber isotonic --set reference --frequency 20 \\
            --load-pN 20 30 40 50 75 100 125 150 175 200 225 250 275 \\
            --replicates 64 --seed $s --condition authors-code --out /tmp/bs/s$s.nc
    done
    python benchmarks/check_bootstrap.py /tmp/bs/s*.nc [--old /tmp/bs/old_s*.nc]

Per statistic (the Hill fit's Vmax, a/T0 and b of the mean curve, by the
report's own statistic and estimate, and the mean velocity at each --load): the mean over
the seeds, the sd between seeds, the rms bootstrap sem, their ratio with a
95% interval (chi-square, seeds - 1 degrees of freedom; 1 if the sems are
right), and with --old the difference of the two engines' means in units of
its standard error (Welch).
"""

from __future__ import annotations

import argparse
import math
import sys

import numpy as np

HILL = ("Vmax", "a_over_T0", "b")


def _read(path: str):
    """An isotonic file, checked as a pipeline step checks its inputs."""
    from myofiber import io

    try:
        ds = io.read_checked(path, kinds="isotonic", variables=("load", "velocity"))
    except io.InputError as exc:
        raise SystemExit(f"check_bootstrap: {exc}") from None
    ds.attrs["_path"] = str(path)  # what the report's statistics name their inputs by
    return ds


def statistics_of(ds, at_loads, n_boot: int, seed: int) -> dict:
    """{name: (value, bootstrap sem)} of one file: the Hill parameters by
    the report's own statistic and estimate, and the mean velocity at each
    load by its bootstrap."""
    import json

    from myofiber import validation as val
    from myofiber.validation.bootstrap import _nanmean

    freq = float(json.loads(ds.attrs["protocol"])["frequency_hz"])
    roles = {"base": {("isotonic", freq): ds}}
    rng = np.random.default_rng(seed)
    out = {}
    for par in HILL:
        est = val.estimate(val.prepare({"statistic": "hill", "parameter": par, "frequency": freq}, roles),
                           rng, n_boot)
        out[par] = (est["value"], est["sem"])
    loads, v = ds["load"].values, ds["velocity"].transpose("load", "replicate").values
    for load in at_loads:
        hit = np.flatnonzero(np.isclose(loads, load))
        if hit.size == 0:
            raise SystemExit(f"check_bootstrap: no load {load:g} pN in the file (loads {loads.tolist()})")
        i = int(hit[0])
        value, draws = val.boot_draws(lambda x, i=i: _nanmean(x[i]), [v], rng, n_boot)
        out[f"mean velocity at {load:g} pN"] = (value, val.summarize_draws(value, draws, v.shape[-1])[0])
    return out


def calibration(values: np.ndarray, sems: np.ndarray) -> dict:
    """Between-seed sd over rms sem, with its 95% interval."""
    from scipy import stats

    n = values.size
    sd, rms = float(values.std(ddof=1)), float(np.sqrt(np.mean(sems ** 2)))
    lo, hi = np.sqrt((n - 1) / stats.chi2.ppf([0.975, 0.025], n - 1))
    r = sd / rms
    return {"n": n, "mean": float(values.mean()), "sd": sd, "rms_sem": rms, "ratio": r,
            "ratio_lo": float(r * lo), "ratio_hi": float(r * hi)}


def welch_z(a: np.ndarray, b: np.ndarray) -> float:
    """(mean b - mean a) over its standard error from the seeds' spreads."""
    return float((b.mean() - a.mean()) / math.sqrt(a.var(ddof=1) / a.size + b.var(ddof=1) / b.size))


def _table(files, loads_at, n_boot, seed):
    rows = [statistics_of(_read(f), loads_at, n_boot, seed) for f in files]
    return {k: np.array([r[k] for r in rows], float) for k in rows[0]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("files", nargs="+", help="one force-velocity file per base seed")
    ap.add_argument("--old", nargs="+", default=[], help="the same job from another engine, one file per seed")
    ap.add_argument("--load", type=float, nargs="*", default=[100.0], help="loads whose mean velocity to check")
    ap.add_argument("--n-boot", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    a = ap.parse_args(argv)
    if len(a.files) < 3 or (a.old and len(a.old) < 3):
        ap.error("give at least three files per engine (the sd between seeds needs them)")
    if a.n_boot < 3:
        ap.error("--n-boot must be at least 3")
    new = _table(a.files, a.load, a.n_boot, a.seed)
    old = _table(a.old, a.load, a.n_boot, a.seed) if a.old else None
    print(f"{len(a.files)} seeds" + (f"; --old: {len(a.old)} seeds" if old else ""))
    for k, x in new.items():
        ok = np.isfinite(x).all(axis=1)
        c = calibration(x[ok, 0], x[ok, 1])
        line = (f"{k:28s} mean {c['mean']:10.4g}  sd between seeds {c['sd']:9.4g}  rms sem {c['rms_sem']:9.4g}"
                f"  sd/sem {c['ratio']:.2f} ({c['ratio_lo']:.2f}-{c['ratio_hi']:.2f})")
        if old is not None:
            y = old[k][np.isfinite(old[k]).all(axis=1), 0]
            line += f"  old mean {y.mean():10.4g}  z {welch_z(y, x[ok, 0]):+.2f}"
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
