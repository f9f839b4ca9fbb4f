"""The validation report (docs/model/targets.md; issue 9 §2): one row per target of
a targets file (config/validation_targets.yaml) — paper value, model mean
± bootstrap sem, the band, the status — one column per parameter set.

This module holds the generic statistics only.  It knows no condition,
study or frequency: a target names its statistic, the *role* it reads
(e.g. `base`, `phosphate`) and its frequencies; `columns` maps, per report
column, each role to a condition name; input files are matched to
(column, role) by their `condition` attribute and the `kind` of their
`protocol` attribute.

Bootstrap: our own resampling of replicates (not scipy.stats.bootstrap):
one index vector per resample is shared by every array with the same
replicate count, which keeps replicate r of every file together — under
common random numbers (same seeds in every condition) that makes the sem
of a difference between conditions a *paired* bootstrap (attribution.py).
Undefined draws (NaN) are left out and counted."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from . import observables as obs
from .protocols import registry

N_BOOT = 400
COVERAGE = 0.95
# the protocol kinds the validation reads and their variables: the registry's
NEEDS = registry.VALIDATION_NEEDS
ISOTONIC_VARS = NEEDS["isotonic"]


class NotRun(Exception):
    """The inputs a target needs are not among the files (reported 'not run')."""


@dataclass
class Row:
    id: str
    target: str
    paper: str
    where: str
    band: str
    unit: str = ""
    value: float = math.nan
    sem: float = math.nan
    interval: tuple = (math.nan, math.nan)
    n: int = 0
    bound: str = ""          # "lower" / "upper": the value is a bound, not bracketed
    status: str = "not run"
    note: str = ""
    extra: dict = field(default_factory=dict)


# ---- targets and columns ---------------------------------------------------------
def _schema(name: str) -> dict:
    import yaml

    text = resources.files("myofiber").joinpath("schemas", name).read_text()
    return yaml.safe_load(text)


def load_targets(path) -> dict:
    """The targets file, checked against its schema (ValueError naming the
    file and the offending entry)."""
    import jsonschema

    from .yamlio import YAMLInputError, load_strict

    path = Path(path)
    try:
        doc = load_strict(path)  # a duplicate key is an error, not the last one winning
    except (OSError, YAMLInputError) as exc:
        raise ValueError(f"targets file {path}: {exc}") from None
    try:
        jsonschema.validate(doc, _schema("validation_targets.schema.yaml"))
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path)
        raise ValueError(f"targets file {path}: {where or 'top level'}: {exc.message}") from None
    ids = [t["id"] for t in doc["targets"]]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"targets file {path}: duplicate target ids {dup}")
    return doc


def check_columns(columns) -> dict:
    """{column: {role: condition}}, each a non-empty string."""
    if not isinstance(columns, dict) or not columns:
        raise ValueError("--columns must be a JSON object {column: {role: condition}}")
    for col, roles in columns.items():
        if not isinstance(roles, dict) or not roles or not all(
                isinstance(k, str) and isinstance(v, str) and v for k, v in roles.items()):
            raise ValueError(f"--columns: column {col!r} must map roles to condition names, got {roles!r}")
    return columns


# ---- indexing the inputs -------------------------------------------------------------
def _kind(proto: dict) -> str:
    kind = proto.get("kind", "")
    if kind == "twitch" and proto.get("stimulated", True) is False:
        return "twitch_control"
    return kind


def _freq(f):
    return None if f is None else float(f)


def _read(path):
    """The variables the statistics read, loaded; the rest left on disk (a
    twitch file of 1000 replicates holds ~150 MB of traces, most unused)."""
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as ds:
        try:
            kind = _kind(json.loads(ds.attrs.get("protocol", "{}")))
        except json.JSONDecodeError:
            kind = ""
        keep = [v for v in NEEDS.get(kind, ()) if v in ds.data_vars]
        return ds[keep].load() if kind in NEEDS else ds.isel({d: slice(0, 0) for d in ds.dims})[[]].load()


def index(paths, columns):
    """({column: {role: {(kind, frequency or None): Dataset}}}, ignored),
    ignored = [{"file", "reason"}] for inputs no target of any column reads."""
    by_condition: dict = {}
    for col, roles in columns.items():
        for role, cond in roles.items():
            by_condition.setdefault(cond, []).append((col, role))
    out = {col: {role: {} for role in roles} for col, roles in columns.items()}
    ignored = []
    for p in paths:
        try:
            ds = _read(p)
        except (OSError, ValueError) as exc:  # missing, truncated, not NetCDF
            raise ValueError(f"{p}: cannot read it as NetCDF ({exc.__class__.__name__}: {exc})") from None
        if "protocol" not in ds.attrs:
            ignored.append({"file": str(p), "reason": "no protocol attribute (not an ensemble file)"})
            continue
        try:
            proto = json.loads(ds.attrs["protocol"])
        except json.JSONDecodeError:
            raise ValueError(f"{p}: the protocol attribute is not valid JSON") from None
        kind = _kind(proto)
        if kind not in NEEDS:
            ignored.append({"file": str(p), "reason": f"protocol kind {kind!r} is not read by the validation"})
            continue
        cond = ds.attrs.get("condition")
        if not cond:
            ignored.append({"file": str(p), "reason": "no condition attribute"})
            continue
        if cond not in by_condition:
            ignored.append({"file": str(p), "reason": f"condition {cond!r} is not in any column"})
            continue
        missing = [v for v in NEEDS[kind] if v not in ds.variables]
        if missing:
            raise ValueError(f"{p}: a {kind} file without {', '.join(missing)}")
        ds.attrs["_path"] = str(p)
        key = (kind, _freq(proto.get("frequency_hz")))
        for col, role in by_condition[cond]:
            group = out[col][role]
            if key in group:
                raise ValueError(f"two inputs for {col}/{role} {key[0]}"
                                 f"{'' if key[1] is None else f' {key[1]:g} Hz'}: {group[key].attrs['_path']} and {p}")
            group[key] = ds
    for col, roles in out.items():
        for role, group in roles.items():
            if not group:
                raise ValueError(f"--columns: {col}/{role} (condition {columns[col][role]!r}) matches no input "
                                 "file; give its files or leave the role out")
            hashes = {}
            for ds in group.values():
                hashes.setdefault(ds.attrs.get("parameters_hash", "?"), []).append(ds.attrs["_path"])
            if len(hashes) > 1:
                detail = "; ".join(f"{h}: {', '.join(v)}" for h, v in sorted(hashes.items()))
                raise ValueError(f"{col}/{role}: the inputs carry different parameter hashes ({detail})")
    return out, ignored


def target_roles(targets: dict) -> set[str]:
    """The roles the targets read: each target's `role` (default base), its
    `control_role`, the role of a nested spec (motor_unit's t1), and
    twitch_control (read when a column maps it)."""
    roles = {"base", "twitch_control"}

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("role", "control_role") and isinstance(v, str):
                    roles.add(v)
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(targets.get("targets", []))
    return roles


def check_roles(columns: dict, targets: dict) -> None:
    """Every role of --columns is one the targets read (a typo would only
    turn rows into 'not run')."""
    known = target_roles(targets)
    for col, roles in columns.items():
        unknown = sorted(r for r in roles if r not in known)
        if unknown:
            raise ValueError(f"--columns: column {col!r} maps unknown role(s) {', '.join(map(repr, unknown))}; "
                             f"the targets read {', '.join(sorted(known))}")


def _need(roles, role, kind, freq=None):
    if role not in roles:
        raise NotRun(f"role {role!r} is not mapped to a condition in this column")
    ds = roles[role].get((kind, _freq(freq)))
    if ds is None:
        raise NotRun(f"no {kind} input" + ("" if freq is None else f" at {float(freq):g} Hz") + f" for role {role!r}")
    return ds


def _iso_all(roles, role):
    if role not in roles:
        raise NotRun(f"role {role!r} is not mapped to a condition in this column")
    iso = {k[1]: ds for k, ds in roles[role].items() if k[0] == "isotonic"}
    if not iso:
        raise NotRun(f"no isotonic inputs for role {role!r}")
    return dict(sorted(iso.items()))


# ---- bootstrap -------------------------------------------------------------------------
def _nanmean(a, axis=-1):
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
    lo, hi = np.percentile(draws[ok], [q, 100 - q])
    return float(draws[ok].std(ddof=1)), (float(lo), float(hi)), undefined


# ---- generic statistics on force-velocity curves ------------------------------------------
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


def _peak_of(ds):
    """stat(v, eta) -> the refined peak dict of one F-V file."""
    def stat(v, eta):
        return obs.efficiency_peak(_nanmean(v), _nanmean(eta))
    return stat


# ---- the statistics (one function each: target spec, roles -> Prepared) -----------------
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


def _resting_force(t, roles):
    ds = _need(roles, t.get("role", "base"), "twitch")
    time, force = _twitch_window(ds)

    def stat(f):
        return {"value": obs.twitch_metrics(time, _nanmean(f), TWITCH_BASELINE_MS)["baseline"]}
    return Prepared(stat, [force], [ds.attrs["_path"]])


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


def _clamp_force(t, roles):
    ds = _need(roles, t.get("role", "base"), "isometric", t["frequency"])
    return Prepared(lambda f: {"value": float(_nanmean(f))}, [ds["isometric_force"].values], [ds.attrs["_path"]])


def _load_index(ds, tb):
    TB = ds["TB"].values
    if TB.ndim > 1:  # per replicate (files written before TB became a coordinate on load)
        TB = _nanmean(TB)
    i = int(np.nanargmin(np.abs(TB - tb)))
    return i if abs(TB[i] - tb) < 1e-6 * max(1.0, tb) else None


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


def _hill(t, roles):
    """A parameter of the Hill fit of the mean F-V curve at `frequency`."""
    ds = _need(roles, t.get("role", "base"), "isotonic", t["frequency"])
    loads, par = ds["load"].values, t["parameter"]

    def stat(v):
        h = hill_fit(loads, _nanmean(v))
        return {"value": h[par], "hill": h, "frequency": float(t["frequency"])}
    return Prepared(stat, [ds["velocity"].values], [ds.attrs["_path"]])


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


STATISTICS = {
    "twitch": _twitch,
    "resting_force": _resting_force,
    "tetanus_half_time": _tetanus_half_time,
    "zero_velocity_load": _zero_velocity_load,
    "clamp_force": _clamp_force,
    "power_ratio": _power_ratio,
    "eta_peak": lambda t, r: _peak_stat(t, r, "eta"),
    "vb_peak": lambda t, r: _peak_stat(t, r, "vb"),
    "vvmax_peak": lambda t, r: _peak_stat(t, r, "vvmax"),
    "hill": _hill,
    "efficiency_vs_frequency": _efficiency_vs_frequency,
    "rf_above": _rf_above,
    "motor_unit": _motor_unit,
    "efficiency_gap": _efficiency_gap,
    "fenn": _fenn,
}

# ids of the attribution targets: <prefix>_f<frequency> -> (statistic, options)
_ID_PREFIX = {"vb_peak": ("vb_peak", {}), "eta_peak": ("eta_peak", {}), "vvmax_peak": ("vvmax_peak", {}),
              "zero_velocity_load": ("zero_velocity_load", {}), "clamp_force": ("clamp_force", {}),
              "hill_vmax": ("hill", {"parameter": "Vmax"}), "hill_a_over_t0": ("hill", {"parameter": "a_over_T0"}),
              "hill_b": ("hill", {"parameter": "b"})}
_ID_PLAIN = {"twitch_time_to_peak": ("twitch", {"metric": "time_to_peak"}, "ms"),
             "twitch_t50": ("twitch", {"metric": "t50"}, "ms"),
             "twitch_return": ("twitch", {"metric": "return_time"}, "ms"),
             "resting_force": ("resting_force", {}, "pN")}
_UNIT = {"vb_peak": "1", "eta_peak": "1", "vvmax_peak": "1", "zero_velocity_load": "pN", "clamp_force": "pN",
         "hill_vmax": "nm/s", "hill_a_over_t0": "1", "hill_b": "nm/s"}


def spec_from_id(target_id: str, role: str = "base") -> dict:
    """A target spec from an id such as `vb_peak_f40` or `twitch_t50` (the
    attribution study's targets, computed by the same statistics)."""
    if target_id in _ID_PLAIN:
        stat, opts, unit = _ID_PLAIN[target_id]
        return dict(id=target_id, statistic=stat, role=role, unit=unit, **opts)
    prefix, sep, f = target_id.rpartition("_f")
    if sep and prefix in _ID_PREFIX:
        try:
            freq = float(f)
        except ValueError:
            freq = math.nan
        if math.isfinite(freq) and freq > 0:
            stat, opts = _ID_PREFIX[prefix]
            return dict(id=target_id, statistic=stat, role=role, unit=_UNIT[prefix], frequency=freq, **opts)
    raise ValueError(f"unknown target id {target_id!r}")


# ---- estimating and scoring ----------------------------------------------------------------
def prepare(target: dict, roles: dict) -> Prepared:
    return STATISTICS[target["statistic"]](target, roles)


def _nrep(arrays):
    return int(min(a.shape[-1] for a in arrays))


def estimate(prep: Prepared, rng, n_boot=N_BOOT, coverage=COVERAGE) -> dict:
    """The point statistic (full dict) plus sem, interval, n, undefined fraction."""
    point = prep.stat(*prep.arrays)
    tags = prep.tags
    value, draws = boot_draws(lambda *a: prep.stat(*a)["value"], prep.arrays, rng, n_boot,
                              None if tags is None else [f"{t}:{a.shape[-1]}" for t, a in zip(tags, prep.arrays)])
    n = _nrep(prep.arrays)
    sem, interval, undefined = summarize_draws(value, draws, n, coverage)
    return dict(point, value=value, sem=sem, interval=interval, n=n, undefined=undefined, draws=draws)


def band_limits(band: dict | None):
    if not band:
        return None
    if "center" in band:
        c = float(band["center"])
        h = abs(c) * float(band["rel"]) if "rel" in band else float(band["abs"])
        return c - h, c + h
    return float(band.get("lo", -math.inf)), float(band.get("hi", math.inf))


def band_text(band: dict | None, check: str | None = None) -> str:
    if band and band.get("text"):
        return band["text"]
    if band and "center" in band:
        return f"{band['center']:g} ± {band['rel']:.0%}" if "rel" in band else f"{band['center']:g} ± {band['abs']:g}"
    if band:
        lo, hi = band_limits(band)
        return f"≥ {lo:g}" if math.isinf(hi) else (f"≤ {hi:g}" if math.isinf(lo) else f"{lo:g}–{hi:g}")
    return f"check: {check}" if check else "—"


def score(target: dict, est: dict) -> str:
    """pass / miss / 'not decided ...' / 'reported' for an estimate."""
    v = est["value"]
    lim = band_limits(target.get("band"))
    if lim is None:
        if target.get("check"):
            if "check" not in est or not math.isfinite(v):
                return "miss (undefined)"
            return "pass" if est["check"] else "miss"
        return "reported"
    if not math.isfinite(v):
        return "miss (undefined)"
    lo, hi = lim
    bound = est.get("bound", "")
    if bound == "lower":
        if v > hi:
            return "miss"
        return "pass" if math.isinf(hi) and v >= lo else "not decided (lower bound)"
    if bound == "upper":
        if v < lo:
            return "miss"
        return "pass" if math.isinf(lo) and v <= hi else "not decided (upper bound)"
    if bound:
        return "not decided (not bracketed)"
    if target.get("decide") == "interval":
        a, b = est["interval"]
        if not (math.isfinite(a) and math.isfinite(b)) or est["undefined"] > (1 - COVERAGE) / 2:
            return f"not decided at n = {est['n']}"
        if lo <= a and b <= hi:
            return "pass"
        if b < lo or a > hi:
            return "miss"
        return f"not decided at n = {est['n']}"
    return "pass" if lo <= v <= hi else "miss"


def evaluate(target: dict, roles: dict, rng, n_boot=N_BOOT, coverage=COVERAGE) -> Row:
    row = Row(target["id"], target.get("label", target["id"]), target.get("paper", ""), target.get("where", ""),
              band_text(target.get("band"), target.get("check")), target.get("unit", ""))
    try:
        prep = prepare(target, roles)
    except NotRun as exc:
        row.note = str(exc)
        return row
    est = estimate(prep, rng, n_boot, coverage)
    row.value, row.sem, row.interval, row.n = est["value"], est["sem"], est["interval"], est["n"]
    row.bound = est.get("bound", "")
    row.status = score(target, est)
    notes = [x for x in (prep.note, est.get("note", "")) if x]
    if est["undefined"] > 0:
        notes.append(f"undefined in {est['undefined']:.0%} of the bootstrap resamples")
    if target.get("decide") == "interval" and math.isfinite(est["interval"][0]):
        notes.append(f"{coverage:.0%} interval [{est['interval'][0]:.1f}, {est['interval'][1]:.1f}] at n = {est['n']}")
    if "hill" in est:
        h = est["hill"]
        notes.append(f"Hill fit at {est['frequency']:g} Hz: a/T0 = {h['a_over_T0']:.3f}, b = {h['b']:.0f} nm/s, "
                     f"Vmax = {h['Vmax']:.0f} nm/s, T0 = {h['T0']:.0f} pN")
    if "baseline_force" in est:
        notes.append(f"baseline {est['baseline_force']:.1f} pN, peak amplitude {est['peak_amplitude']:.1f} pN "
                     f"(mean trace of {est['n']} replicates)")
    if row.status.startswith("miss") and target.get("known_miss"):
        row.status = "miss (known)"
        notes.append(f"known miss: see {target['known_miss']}")
    row.note = "; ".join(notes)
    row.extra = {k: v for k, v in est.items() if k not in ("value", "sem", "interval", "n", "bound", "note", "draws")}
    row.extra["inputs"] = prep.files
    return row


def build(paths, targets: dict, columns: dict, seed: int = 0) -> dict:
    """The report: {"columns": {column: {"rows", "inputs", "roles",
    "parameters_hash"}}, "ignored": [...]}.  Every column starts its
    bootstrap from the same seed."""
    columns = check_columns(columns)
    check_roles(columns, targets)
    idx, ignored = index(paths, columns)
    boot = targets.get("bootstrap", {})
    n_boot, coverage = int(boot.get("resamples", N_BOOT)), float(boot.get("interval", COVERAGE))
    report = {"columns": {}, "ignored": ignored, "seed": seed, "bootstrap": {"resamples": n_boot, "interval": coverage}}
    for col, roles in idx.items():
        rng = np.random.default_rng(seed)
        rows = [evaluate(t, roles, rng, n_boot, coverage) for t in targets["targets"]]
        files = {ds.attrs["_path"]: ds for g in roles.values() for ds in g.values()}
        report["columns"][col] = {
            "rows": rows, "roles": dict(columns[col]), "inputs": sorted(files),
            "parameters_hash": sorted({ds.attrs.get("parameters_hash", "?") for ds in files.values()})}
    return report


# ---- output ---------------------------------------------------------------------------------
def fmt_value(v, se, bound="", unit=""):
    if not math.isfinite(v):
        return "—"
    digits = 3 if abs(v) < 10 else 1
    if bound in ("lower", "upper", "unbracketed"):
        sign = {"lower": "≥", "upper": "≤", "unbracketed": "≈"}[bound]
        u = f" {unit}" if unit and unit != "1" else ""
        return f"{sign} {v:.{digits}f}{u}, not bracketed"
    return f"{v:.{digits}f} ± " + (f"{se:.{digits}f}" if math.isfinite(se) else "n/a")


def _readings(report) -> list[str]:
    """Both readings of 'peak at VB ≈ 0.25': VB and v/Vmax per frequency."""
    lines = []
    for col, c in report["columns"].items():
        vb = [r for r in c["rows"] if r.id.startswith("vb_peak_f") and r.status != "not run"]
        vv = [r for r in c["rows"] if r.id.startswith("vvmax_peak_f") and r.status != "not run"]
        if not vb and not vv:
            continue
        def desc(rows):
            return ", ".join(f"{r.target.rsplit(', ', 1)[-1]} {fmt_value(r.value, r.sem, r.bound)} ({r.status})"
                             for r in rows)
        match = [name for name, rows in (("VB", vb), ("v/Vmax", vv)) if rows and all(r.status == "pass" for r in rows)]
        lines.append(f"* **{col}**: VB: {desc(vb) or 'not run'}; v/Vmax: {desc(vv) or 'not run'}. "
                     + (f"Matches the paper in the {' and the '.join(match)} reading."
                        if match else "Matches neither reading at every frequency."))
    if lines:
        lines = ["## Peak efficiency at “VB ≈ 0.25”: both readings", "",
                 "The paper's Fig. 3e axis is VB = v / 1000 nm/s; the Discussion compares the peak with the",
                 "experimental ≈ 0.2, which experiments report as v/Vmax (Vmax: zero-load velocity of a Hill fit",
                 "of each F-V curve). The peak is the vertex of the parabola through the three highest points of",
                 "the mean efficiency against the mean velocity (not refined at the end of the load grid:",
                 "then it is a bound).", ""] + lines + [""]
    return lines


def to_markdown(report: dict, command: str = "") -> str:
    cols = list(report["columns"])
    lines = ["# Validation report", "",
             "Model against the paper's reported values (docs/model/targets.md; targets in "
             "`config/validation_targets.yaml`).",
             "Values are the model's mean ± sem (bootstrap over replicates, "
             f"{report['bootstrap']['resamples']} resamples); slipped runs are excluded",
             "and counted. “≥ x, not bracketed”: no load of the grid brackets the quantity, x is a bound.",
             "“n/a”: fewer than 2 replicates. Twitch timings are scored only when their "
             f"{report['bootstrap']['interval']:.0%} interval lies",
             "wholly inside or outside the band.", ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    lines += ["Columns: " + "; ".join(f"**{c}** = " + ", ".join(f"{r}: `{k}`" for r, k in
                                                               report["columns"][c]["roles"].items()) for c in cols), ""]
    head = "| target | paper | where | band | " + " | ".join(f"{c} | {c} status" for c in cols) + " |"
    lines += [head, "|" + "---|" * (4 + 2 * len(cols))]
    rows0 = report["columns"][cols[0]]["rows"]
    for i, r0 in enumerate(rows0):
        cells = [r0.target, r0.paper, r0.where, r0.band]
        for c in cols:
            r = report["columns"][c]["rows"][i]
            cells += [fmt_value(r.value, r.sem, r.bound, r.unit), r.status]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [""] + _readings(report)
    for c in cols:
        lines += [f"## Notes: {c}", ""]
        lines += [f"* **{r.target}**: {r.note}" for r in report["columns"][c]["rows"] if r.note]
        lines += ["", f"Parameter hashes: {', '.join(report['columns'][c]['parameters_hash'])}", "",
                  "Inputs: " + ", ".join(f"`{p}`" for p in report["columns"][c]["inputs"]), ""]
    lines += ["## Ignored inputs", ""]
    lines += [f"* `{x['file']}`: {x['reason']}" for x in report["ignored"]] or ["None."]
    lines.append("")
    return "\n".join(lines)


def _clean(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return _clean(x.item())
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    return x


def to_json(report: dict, provenance: dict | None = None) -> str:
    """Strict JSON (NaN -> null)."""
    doc = {"columns": {c: dict(v, rows=[r.__dict__ for r in v["rows"]]) for c, v in report["columns"].items()},
           "ignored": report["ignored"], "seed": report["seed"], "bootstrap": report["bootstrap"]}
    if provenance:
        doc["provenance"] = provenance
    return json.dumps(_clean(doc), indent=2, allow_nan=False)
