"""The statistics of the validation targets.  Each is one function
(target spec, roles) -> Prepared, registered under its name with
`@statistic(name)`: the targets schema's `statistic` enum and the global
sensitivity's outputs derive from this registry, so a new statistic is one
function here and a new target using an existing one is one entry of the
targets file.  Generic statistics of force-velocity curves (the
zero-velocity load's bracket, the peak efficiency, the Hill fit) come first."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass
from functools import partial

import numpy as np

from .. import observables as obs
from .bootstrap import _nanmean
from .inputs import NotRun, _freq, _iso_all, _need

# name -> prepare(target, roles) -> Prepared, in the order of registration
STATISTICS: dict = {}
# the statistics a point of the global sensitivity can give: they read only
# F-V curves and length clamps (no twitch or tetanus)
POINT_STATISTICS: list = []


def statistic(name: str, *, point: bool = False):
    """Register the decorated function as the statistic `name`; `point`: a
    global-sensitivity point's files (F-V curves, clamps) suffice for it."""
    def register(fn):
        if name in STATISTICS:
            raise ValueError(f"statistic {name!r} registered twice")
        STATISTICS[name] = fn
        if point:
            POINT_STATISTICS.append(name)
        return fn
    return register


def _hill_linear(loads, v, a):
    """For fixed a, v = (c - b T) / (T + a) is linear in (c = b T0, b):
    least-squares (c, b) and the residual sum of squares, for each a."""
    a = np.atleast_1d(a)[:, None]
    x1, x2 = 1.0 / (loads + a), -loads / (loads + a)
    s11, s12, s22 = (x1 * x1).sum(1), (x1 * x2).sum(1), (x2 * x2).sum(1)
    y1, y2 = (x1 * v).sum(1), (x2 * v).sum(1)
    det = s11 * s22 - s12 * s12
    with np.errstate(divide="ignore", invalid="ignore"):
        c, b = (s22 * y1 - s12 * y2) / det, (s11 * y2 - s12 * y1) / det
    rss = ((v - c[:, None] * x1 - b[:, None] * x2) ** 2).sum(1)
    return c, b, rss


def hill_fit(loads, v) -> dict:
    """Least-squares fit of Hill's (T + a)(v + b) = (T0 + a) b, i.e.
    v = b (T0 - T) / (T + a), to a mean force-velocity curve; Vmax = b T0 / a,
    the zero-load velocity.  Variable projection: for fixed a the model is
    linear in (b T0, b); a is found on a log grid and refined with
    scipy.optimize.minimize_scalar (exact least squares, ~100x faster than
    a general curve_fit, which matters inside the bootstrap)."""
    from scipy.optimize import minimize_scalar

    loads, v = np.asarray(loads, float), np.asarray(v, float)
    ok = np.isfinite(v)
    loads, v = loads[ok], v[ok]
    nan = {"T0": math.nan, "a": math.nan, "b": math.nan, "a_over_T0": math.nan, "Vmax": math.nan}
    if loads.size < 3 or not np.any(v > 0) or np.ptp(loads) <= 0:
        return nan
    scale = float(loads.max())
    grid = scale * np.logspace(-3, 2, 120)
    _, _, rss = _hill_linear(loads, v, grid)
    i = int(np.nanargmin(rss)) if np.isfinite(rss).any() else -1
    if i < 0:
        return nan
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(lambda a: float(_hill_linear(loads, v, a)[2][0]), bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-6 * scale})
    a = float(res.x)
    c, b, _ = _hill_linear(loads, v, a)
    c, b = float(c[0]), float(b[0])
    if not (b > 0 and c > 0):
        return nan
    T0 = c / b
    return {"T0": T0, "a": a, "b": b, "a_over_T0": a / T0, "Vmax": b * T0 / a}


def _fv_arrays(ds):
    return [ds["velocity"].values, ds["efficiency"].values]


def _vref(ds):
    """V_ref of the file (VB = v / V_ref, docs/model/observables.md), from its own data."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return float(np.nanmedian(ds["velocity"].values / ds["VB"].values))


@dataclass
class Prepared:
    """stat(*arrays) -> dict with 'value' (and, on the full data, 'bound',
    'check', 'note', extras); arrays have replicates on their last axis."""
    stat: object
    arrays: list
    files: list
    tags: list | None = None  # bootstrap index groups (default: by replicate count)
    note: str = ""


TWITCH_BASELINE_MS = 50.0  # docs/model/protocols.md: the baseline is the mean force over the 50 ms before the spike


def _twitch_window(ds):
    """(time, force (time, replicate)) from the start of the baseline window
    on: the earlier pre-stimulation samples enter no twitch metric, and the
    bootstrap resamples every kept sample."""
    time = ds["time"].values
    keep = time >= -TWITCH_BASELINE_MS - 1e-9
    return time[keep], ds["force"].values.T[keep]


@statistic("twitch")
def _twitch(t, roles):
    ds = _need(roles, t.get("role", "base"), "twitch")
    time, force = _twitch_window(ds)
    arrays = [force]
    files = [ds.attrs["_path"]]
    if t.get("paired_control"):
        crole = t.get("control_role") or ("twitch_control" if "twitch_control" in roles else t.get("role", "base"))
        ctrl = _need(roles, crole, "twitch_control")
        _check_paired(ds, ctrl)
        ctime, cforce = _twitch_window(ctrl)
        if ctime.shape != time.shape or not np.allclose(ctime, time):
            raise ValueError(f"paired control {ctrl.attrs['_path']} is not on the time grid of {ds.attrs['_path']}")
        arrays.append(cforce)
        files.append(ctrl.attrs["_path"])
    metric = t["metric"]

    def stat(f, c=None):
        trace = _nanmean(f) if c is None else _nanmean(f - c)  # replicate by replicate
        m = obs.twitch_metrics(time, trace, TWITCH_BASELINE_MS)
        return {"value": m[metric], "baseline_force": m["baseline"], "peak_amplitude": m["peak_amplitude"]}
    return Prepared(stat, arrays, files)


def _check_paired(a, b):
    """A paired control must have the same replicates and base seed."""
    if a.sizes["replicate"] != b.sizes["replicate"]:
        raise ValueError(f"paired control {b.attrs['_path']} has {b.sizes['replicate']} replicates, "
                         f"{a.attrs['_path']} {a.sizes['replicate']}")
    sa, sb = (json.loads(x.attrs.get("seeds", "{}")) for x in (a, b))
    if isinstance(sa, dict) and isinstance(sb, dict) and sa.get("base_seed") != sb.get("base_seed"):
        raise ValueError(f"paired control {b.attrs['_path']} has base seed {sb.get('base_seed')}, "
                         f"{a.attrs['_path']} {sa.get('base_seed')}: not the same seeds")


@statistic("resting_force")
def _resting_force(t, roles):
    ds = _need(roles, t.get("role", "base"), "twitch")
    time, force = _twitch_window(ds)

    def stat(f):
        return {"value": obs.twitch_metrics(time, _nanmean(f), TWITCH_BASELINE_MS)["baseline"]}
    return Prepared(stat, [force], [ds.attrs["_path"]])


@statistic("tetanus_half_time")
def _tetanus_half_time(t, roles):
    ds = _need(roles, t.get("role", "base"), "tetanus")
    t_end = float(json.loads(ds.attrs["protocol"])["t_off_ms"])
    time = ds["time"].values

    def stat(f):
        mean = _nanmean(f)
        out = {"value": obs.relaxation_half_time(time, mean, t_end)}
        i = min(int(np.searchsorted(time, t_end)), time.size - 1)
        base = float(mean[(time < 0) & (time >= -50.0)].mean())
        half = obs.relaxation_half_time(time, mean - base, t_end)  # half-way to the pre-stimulation level
        out.update(force_at_train_end=float(mean[i]), baseline=base, half_way_to_baseline_ms=half)
        if not math.isfinite(out["value"]):
            out["note"] = (f"force at train end {mean[i]:.1f} pN, pre-stimulation baseline {base:.1f} pN: "
                           f"the force never falls to half its end-of-train value; half-way down to the "
                           f"baseline after {half:.1f} ms")
        return out
    return Prepared(stat, [ds["force"].values.T], [ds.attrs["_path"]])


def _failure_fraction(ds):
    """Per load: fraction of runs that slip or do not shorten (v <= 0)."""
    v = ds["velocity"].values
    slipped = ds["slipped"].values.astype(bool)
    return (slipped | ~(v > 0)).sum(axis=-1) / v.shape[-1]


def _half_failure_load(ds):
    """Load at which half of the runs slip or lengthen (linear interpolation)."""
    loads, frac = ds["load"].values, _failure_fraction(ds)
    for i in range(loads.size - 1):
        if frac[i] < 0.5 <= frac[i + 1]:
            return float(loads[i] + (0.5 - frac[i]) * (loads[i + 1] - loads[i]) / (frac[i + 1] - frac[i]))
    return math.nan


@statistic("zero_velocity_load", point=True)
def _zero_velocity_load(t, roles):
    role = t.get("role", "base")
    ds = _need(roles, role, "isotonic", t["frequency"])
    loads = ds["load"].values
    profile = ", ".join(f"{x:g} pN {f:.0%}" for x, f in zip(loads, _failure_fraction(ds)) if f > 0)
    half = _half_failure_load(ds)
    clamp = roles[role].get(("isometric", _freq(t["frequency"])))

    def stat(v):
        m = _nanmean(v)
        out = {"value": obs.zero_velocity_load(loads, m), "bound": obs.zero_velocity_bound(loads, m),
               "slipped": int(ds["slipped"].values.sum()), "half_failure_load": half}
        notes = []
        if clamp is not None:
            out["length_clamp_force"] = float(np.nanmean(clamp["isometric_force"].values))
            notes.append(f"length-clamp force {out['length_clamp_force']:.1f} pN")
        if profile:
            notes.append(f"runs that slip or lengthen: {profile}")
        if math.isfinite(half):
            notes.append(f"half of the runs fail at {half:.0f} pN")
        out["note"] = "; ".join(notes)
        return out
    return Prepared(stat, [ds["velocity"].values], [ds.attrs["_path"]])


@statistic("clamp_force", point=True)
def _clamp_force(t, roles):
    ds = _need(roles, t.get("role", "base"), "isometric", t["frequency"])
    return Prepared(lambda f: {"value": float(_nanmean(f))}, [ds["isometric_force"].values], [ds.attrs["_path"]])


def _load_index(ds, tb):
    TB = ds["TB"].values
    if TB.ndim > 1:  # per replicate (files written before TB became a coordinate on load)
        TB = _nanmean(TB)
    i = int(np.nanargmin(np.abs(TB - tb)))
    return i if abs(TB[i] - tb) < 1e-6 * max(1.0, tb) else None


@statistic("power_ratio", point=True)
def _power_ratio(t, roles):
    role = t.get("role", "base")
    fa, fb = t["frequencies"]
    a, b = _need(roles, role, "isotonic", fa), _need(roles, role, "isotonic", fb)
    ia, ib = _load_index(a, t["tb"]), _load_index(b, t["tb"])
    if ia is None or ib is None:
        raise NotRun(f"TB = {t['tb']:g} is not on the load grid")
    return Prepared(lambda x, y: {"value": float(_nanmean(x) / _nanmean(y))},
                    [a["P_out"].values[ia], b["P_out"].values[ib]], [a.attrs["_path"], b.attrs["_path"]])


def _peak_stat(t, roles, what):
    """eta_peak / vb_peak / vvmax_peak at `frequency`, or (no frequency) at
    the frequency whose peak efficiency is largest."""
    role = t.get("role", "base")
    if t.get("frequency") is not None:
        iso = {float(t["frequency"]): _need(roles, role, "isotonic", t["frequency"])}
    else:
        iso = _iso_all(roles, role)
    peaks = {f: obs.efficiency_peak(_nanmean(ds["velocity"].values), _nanmean(ds["efficiency"].values))
             for f, ds in iso.items()}
    best = max(peaks, key=lambda f: peaks[f]["eta"] if math.isfinite(peaks[f]["eta"]) else -math.inf)
    ds = iso[best]
    loads = ds["load"].values
    vref = _vref(ds)

    def stat(v, eta):
        mv = _nanmean(v)
        p = obs.efficiency_peak(mv, _nanmean(eta))
        out = {"frequency": best}
        if what == "eta":
            out.update(value=p["eta"], bound="lower" if p["edge"] else "")
        elif what == "vb":
            out.update(value=p["v"] / vref, bound=p["edge"])
        else:
            h = hill_fit(loads, mv)
            out.update(value=p["v"] / h["Vmax"], bound=p["edge"], hill=h)
        return out
    prep = Prepared(stat, _fv_arrays(ds), [ds.attrs["_path"]])
    if len(iso) > 1:
        per = {f: (p["eta"], p["v"] / _vref(iso[f])) for f, p in peaks.items()}
        vbs = [x[1] for x in per.values() if math.isfinite(x[1])]
        prep.note = (f"at {best:g} Hz, the frequency of the largest peak; per frequency (peak efficiency, VB): "
                     + ", ".join(f"{f:g} Hz {e:.3f}, {vb:.2f}" for f, (e, vb) in per.items())
                     + (f"; VB spread {max(vbs) - min(vbs):.2f}" if vbs else ""))
    return prep


@statistic("hill", point=True)
def _hill(t, roles):
    """A parameter of the Hill fit of the mean F-V curve at `frequency`."""
    ds = _need(roles, t.get("role", "base"), "isotonic", t["frequency"])
    loads, par = ds["load"].values, t["parameter"]

    def stat(v):
        h = hill_fit(loads, _nanmean(v))
        return {"value": h[par], "hill": h, "frequency": float(t["frequency"])}
    return Prepared(stat, [ds["velocity"].values], [ds.attrs["_path"]])


@statistic("efficiency_vs_frequency", point=True)
def _efficiency_vs_frequency(t, roles):
    iso = _iso_all(roles, t.get("role", "base"))
    if len(iso) < 3:
        raise NotRun("needs at least three frequencies")
    fs = list(iso)
    arrays = [a for f in fs for a in _fv_arrays(iso[f])]
    plateau_from, tol = float(t["plateau_from"]), float(t["tolerance"])

    def stat(*arrs):
        peaks = {f: obs.efficiency_peak(_nanmean(arrs[2 * i]), _nanmean(arrs[2 * i + 1]))["eta"]
                 for i, f in enumerate(fs)}
        low = [f for f in fs if f <= plateau_from]
        high = [peaks[f] for f in fs if f >= plateau_from]
        rises = len(low) >= 2 and peaks[low[-1]] > peaks[low[0]]
        plateau = len(high) >= 2 and (max(high) - min(high)) <= tol
        return {"value": peaks[fs[-1]] - peaks[fs[0]], "check": bool(rises and plateau),
                "note": ", ".join(f"{f:g} Hz {peaks[f]:.3f}" for f in fs) + f" (rises: {rises}, plateau: {plateau})"}
    return Prepared(stat, arrays, [iso[f].attrs["_path"] for f in fs])


@statistic("rf_above", point=True)
def _rf_above(t, roles):
    iso = _iso_all(roles, t.get("role", "base"))
    fs = list(iso)
    arrays = [a for f in fs for a in (iso[f]["velocity"].values, iso[f]["R_f"].values)]
    vmin = float(t["velocity"])

    def stat(*arrs):
        vals = []
        for i in range(len(fs)):
            v, rf = _nanmean(arrs[2 * i]), _nanmean(arrs[2 * i + 1])
            vals += [r for vv, r in zip(v, rf) if np.isfinite(vv) and vv > vmin and np.isfinite(r)]
        if not vals:
            return {"value": math.nan, "note": f"no load with mean velocity above {vmin:g} nm/s"}
        return {"value": float(min(vals)),
                "note": f"minimum R_f over {len(vals)} (frequency, load) points above {vmin:g} nm/s"}
    return Prepared(stat, arrays, [iso[f].attrs["_path"] for f in fs])


def _ratio_bound(num: str, den: str) -> str:
    """Bound of num/den from the bounds of a positive numerator and denominator."""
    if not num and not den:
        return ""
    if num in ("", "lower") and den in ("", "upper"):
        return "lower"
    if num in ("", "upper") and den in ("", "lower"):
        return "upper"
    return "unbracketed"


@statistic("motor_unit", point=True)
def _motor_unit(t, roles):
    role = t.get("role", "base")
    t1 = t["t1"]
    a = _need(roles, role, "isotonic", t["frequency"])
    b = _need(roles, t1.get("role", role), "isotonic", t1["frequency"])
    la, lb = a["load"].values, b["load"].values
    k = float(t["fibres"]) / float(t1["scale"])

    def stat(va, vb):
        ma, mb = _nanmean(va), _nanmean(vb)
        return {"value": k * obs.zero_velocity_load(la, ma) / obs.zero_velocity_load(lb, mb),
                "bound": _ratio_bound(obs.zero_velocity_bound(la, ma), obs.zero_velocity_bound(lb, mb))}
    # the two files are different protocols (independent replicates): tag them apart
    return Prepared(stat, [a["velocity"].values, b["velocity"].values], [a.attrs["_path"], b.attrs["_path"]],
                    tags=["a", "b"])


@statistic("efficiency_gap", point=True)
def _efficiency_gap(t, roles):
    role = t.get("role", "base")
    fa, fb = t["frequencies"]
    a, b = _need(roles, role, "isotonic", fa), _need(roles, role, "isotonic", fb)

    def stat(va, ea, vb, eb):
        pa = obs.efficiency_peak(_nanmean(va), _nanmean(ea))["eta"]
        pb = obs.efficiency_peak(_nanmean(vb), _nanmean(eb))["eta"]
        return {"value": abs(pa - pb), "signed_gap": pa - pb}
    return Prepared(stat, _fv_arrays(a) + _fv_arrays(b), [a.attrs["_path"], b.attrs["_path"]],
                    tags=["a", "a", "b", "b"])


@statistic("fenn", point=True)
def _fenn(t, roles):
    iso = _iso_all(roles, t.get("role", "base"))
    if len(iso) < 2:
        raise NotRun("needs at least two frequencies")
    fs = list(iso)

    def stat(*arrs):
        rel = {}
        for f, a in zip(fs, arrs):
            pin = _nanmean(a)
            fin = np.isfinite(pin)
            if fin.sum() >= 2:
                rel[f] = float((np.nanmax(pin) - pin[fin][-1]) / np.nanmax(pin))
        if len(rel) < 2:
            return {"value": math.nan}
        lo, hi = min(rel), max(rel)
        return {"value": rel[hi] - rel[lo], "check": rel[hi] > rel[lo],
                "note": ", ".join(f"{f:g} Hz {v:.2f}" for f, v in sorted(rel.items()))}
    return Prepared(stat, [iso[f]["P_in"].values for f in fs], [iso[f].attrs["_path"] for f in fs])


for _what in ("eta", "vb", "vvmax"):
    statistic(f"{_what}_peak", point=True)(partial(_peak_stat, what=_what))
