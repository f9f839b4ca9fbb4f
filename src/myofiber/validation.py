"""The validation report (MODEL.md §12; issue 4): one row per target —
paper value, model mean ± sem (bootstrap over replicates), the band, pass
or miss — for each parameter set side by side.

Inputs are ensemble files; each says what it is (attributes `protocol`,
`parameter_recipe`).  A column is a parameter set (`paper`, `reference`);
within it, files whose recipe adds overlays or overrides form variants
(e.g. `pi20`).  A target whose inputs are missing is reported "not run"."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import io
from . import observables as obs

N_BOOT = 400


@dataclass
class Row:
    target: str
    paper: str
    where: str
    band: str
    value: float = math.nan
    sem: float = math.nan
    status: str = "not run"
    note: str = ""
    extra: dict = field(default_factory=dict)


# ---- indexing the inputs -------------------------------------------------------
BASE_CONDITIONS = ("baseline", "reference")


def _variant(ds, recipe: dict) -> str:
    """'base' for a column's own set; else the pipeline condition name (or,
    outside the pipeline, the recipe's overlays and overrides)."""
    cond = ds.attrs.get("condition")
    if cond:
        return "base" if cond in BASE_CONDITIONS else cond
    parts = list(recipe.get("overlays", [])) + list(recipe.get("overrides", []))
    return "+".join(parts) if parts else "base"


def index(paths) -> dict:
    """{column: {(kind, frequency or None, variant): Dataset}}."""
    out: dict = {}
    for p in paths:
        ds = io.read_netcdf(p)
        proto = json.loads(ds.attrs["protocol"])
        recipe = json.loads(ds.attrs.get("parameter_recipe", '{"set": "paper"}'))
        col = recipe.get("set", "paper")
        key = (proto["kind"], proto.get("frequency_hz"), _variant(ds, recipe))
        ds.attrs["_path"] = str(p)
        if key in out.setdefault(col, {}):
            raise ValueError(f"two inputs for {col} {key}: {out[col][key].attrs['_path']} and {p}")
        out[col][key] = ds
    return out


def _iso_files(group, variant="base"):
    """{frequency: isotonic dataset} of a variant."""
    return {k[1]: ds for k, ds in group.items() if k[0] == "isotonic" and k[2] == variant}


# ---- bootstrap -------------------------------------------------------------------
def _boot_draws(stat, arrays, rng, n=N_BOOT):
    """stat(*arrays) and its bootstrap draws, resampling the last axis
    (replicates) of each array independently."""
    value = stat(*arrays)
    draws = []
    for _ in range(n):
        res = [a[..., rng.integers(0, a.shape[-1], a.shape[-1])] for a in arrays]
        draws.append(stat(*res))
    return float(value), np.asarray(draws, float)


def _boot(stat, arrays, rng, n=N_BOOT):
    """(value, bootstrap sem) of stat(*arrays); undefined draws are left out."""
    value, draws = _boot_draws(stat, arrays, rng, n)
    draws = draws[np.isfinite(draws)]
    return value, float(draws.std(ddof=1)) if draws.size > 2 else math.nan


def _nanmean(a, axis=-1):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN (all slipped) -> NaN
        return np.nanmean(a, axis=axis)


def _zero_load(ds):
    loads = ds["load"].values
    v = ds["velocity"].values

    def stat(v):
        return obs.zero_velocity_load(loads, _nanmean(v))
    return stat, [v]


def _peak_eff(ds):
    eff = ds["efficiency"].values

    def stat(eff):
        m = _nanmean(eff)
        return float(np.nanmax(m)) if np.isfinite(m).any() else math.nan
    return stat, [eff]


def _peak_vb(ds):
    eff = ds["efficiency"].values
    vb = ds["VB"].values

    def stat(eff, vb):
        m = _nanmean(eff)
        if not np.isfinite(m).any():
            return math.nan
        return float(_nanmean(vb)[np.nanargmax(m)])
    return stat, [eff, vb]


def _load_index(ds, load):
    loads = ds["load"].values
    i = int(np.argmin(np.abs(loads - load)))
    return i if abs(loads[i] - load) < 1e-6 * max(1.0, load) else None


def _band_check(row: Row, lo: float, hi: float):
    """Called once the inputs exist: a NaN value is a miss ('undefined')."""
    if math.isfinite(row.value):
        row.status = "pass" if lo <= row.value <= hi else "miss"
    else:
        row.status = "miss (undefined)"


def _rel_band(target, frac):
    return target * (1 - frac), target * (1 + frac)


# ---- the targets -----------------------------------------------------------------
def _twitch_rows(group, rng):
    rows = [Row("twitch time to peak (ms)", "≈ 42", "Fig. S1a", "42 ± 20%"),
            Row("twitch half-relaxation t50 (ms)", "≈ 18", "Fig. S1a", "18 ± 30%"),
            Row("twitch return near baseline (ms)", "≈ 250", "Fig. S1a", "250 ± 30%")]
    ds = group.get(("twitch", None, "base"))
    if ds is None:
        return rows
    t = ds["time"].values
    f = ds["force"].values.T  # (time, replicate)
    keys = ("time_to_peak", "t50", "return_time")
    for row, key, (target, frac) in zip(rows, keys, ((42, 0.2), (18, 0.3), (250, 0.3))):
        stat = lambda f, key=key: obs.twitch_metrics(t, _nanmean(f))[key]
        row.value, draws = _boot_draws(stat, [f], rng)
        ok = np.isfinite(draws)
        row.sem = float(draws[ok].std(ddof=1)) if ok.sum() > 2 else math.nan
        _band_check(row, *_rel_band(target, frac))
        # how often a resampled mean trace leaves the metric undefined (e.g.
        # never back within 5% of the span before the run ends)
        row.extra.update(n=int(f.shape[1]), undefined_fraction=float(1.0 - ok.mean()))
        if not ok.all():
            row.note = f"undefined in {1.0 - ok.mean():.0%} of the bootstrap resamples"
    m = obs.twitch_metrics(t, _nanmean(f))
    rows[0].note = "; ".join(x for x in (rows[0].note, f"baseline {m['baseline']:.1f} pN, peak amplitude {m['peak_amplitude']:.1f} pN "
                    f"(mean trace of {f.shape[1]} replicates)") if x)
    return rows


def _tetanus_rows(group, rng):
    row = Row("200 Hz tetanus relaxation half-time (ms)", "≈ 36", "Fig. S1b", "36 ± 25%")
    ds = group.get(("tetanus", None, "base"))
    if ds is None:
        return [row]
    proto = json.loads(ds.attrs["protocol"])
    t_end = float(proto["t_off_ms"])
    t = ds["time"].values
    f = ds["force"].values.T
    row.value, row.sem = _boot(lambda f: obs.relaxation_half_time(t, _nanmean(f), t_end), [f], rng)
    _band_check(row, *_rel_band(36, 0.25))
    mean = _nanmean(f)
    f_end = mean[np.searchsorted(t, t_end)]
    base = float(mean[(t < 0) & (t >= -50.0)].mean())
    # beside the literal definition: half-way down to the pre-stimulation level
    rel = _half_way_time(t, mean, t_end, base)
    row.extra.update(force_at_train_end=float(f_end), baseline=base, half_way_to_baseline_ms=rel)
    row.note = (f"force at train end {f_end:.1f} pN, pre-stimulation baseline {base:.1f} pN: the force never "
                f"falls to half its end-of-train value while the resting force is above it; half-way down "
                f"to the baseline after {rel:.1f} ms")
    return [row]


def _half_way_time(t, mean, t_end, base):
    """Time after t_end until the mean force falls half-way from its value
    at t_end to `base`."""
    return obs.relaxation_half_time(t, mean - base, t_end)


def _isometric_rows(group, rng, T0):
    out = []
    iso = _iso_files(group)
    for f_hz, target, band, lo, hi in ((40.0, "≈ 255 pN (≈ T0)", "255 pN ± 15%", 255 * 0.85, 255 * 1.15),
                                       (20.0, "≈ 0.4 T0 (100 pN)", "0.4 T0 ± 25% (75–125 pN)", 75.0, 125.0)):
        row = Row(f"isometric (zero-velocity) load, {f_hz:g} Hz (pN)", target, "Fig. 3a", band)
        ds = iso.get(f_hz)
        if ds is not None:
            stat, arrays = _zero_load(ds)
            row.value, row.sem = _boot(stat, arrays, rng)
            _band_check(row, lo, hi)
            clamp = group.get(("isometric", f_hz, "base"))
            if clamp is not None:
                row.extra["length_clamp_force"] = float(clamp["isometric_force_mean"])
                row.note = (f"length-clamp force {float(clamp['isometric_force_mean']):.1f} ± "
                            f"{float(clamp['isometric_force_sem']):.1f} pN")
            row.extra["slipped"] = int(ds["n_slipped"].sum())
            half = _half_failure_load(ds)
            row.extra["half_failure_load"] = half
            row.note = "; ".join(x for x in (row.note, (
                f"runs that slip or lengthen: {_failure_profile(ds)}; half of the runs fail at "
                f"{half:.0f} pN" if math.isfinite(half) else f"runs that slip or lengthen: {_failure_profile(ds)}")) if x)
        out.append(row)
    return out


def _failure_fraction(ds):
    """Per load: fraction of runs that slip or do not shorten (v <= 0)."""
    v = ds["velocity"].values
    slipped = ds["slipped"].values.astype(bool)
    return ((slipped | ~(v > 0)).sum(axis=-1)) / v.shape[-1]


def _failure_profile(ds):
    return ", ".join(f"{x:g} pN {f:.0%}" for x, f in zip(ds["load"].values, _failure_fraction(ds)) if f > 0)


def _half_failure_load(ds):
    """Load at which half of the runs slip or lengthen (linear interpolation):
    a force-control reading of the 'isometric load' that counts the runs the
    zero-velocity load leaves out."""
    loads, frac = ds["load"].values, _failure_fraction(ds)
    for i in range(loads.size - 1):
        if frac[i] < 0.5 <= frac[i + 1]:
            return float(loads[i] + (0.5 - frac[i]) * (loads[i + 1] - loads[i]) / (frac[i + 1] - frac[i]))
    return math.nan


def _power_ratio_rows(group, rng, T0):
    iso = _iso_files(group)
    out = []
    for tb, target in ((0.08, 1.22), (0.2, 1.33), (0.4, 1.74)):
        row = Row(f"P_out(80 Hz) / P_out(40 Hz) at TB = {tb:g}", f"{target}", "Fig. 3b", f"{target} ± 15%")
        a, b = iso.get(80.0), iso.get(40.0)
        if a is not None and b is not None:
            ia, ib = _load_index(a, tb * T0), _load_index(b, tb * T0)
            if ia is not None and ib is not None:
                stat = lambda x, y: float(_nanmean(x) / _nanmean(y))
                row.value, row.sem = _boot(stat, [a["P_out"].values[ia], b["P_out"].values[ib]], rng)
                _band_check(row, *_rel_band(target, 0.15))
            else:
                row.note = f"load {tb * T0:g} pN not in the load grid"
        out.append(row)
    return out


def _efficiency_rows(group, rng, variant="base", label="low Pi"):
    iso = _iso_files(group, variant)
    peak = Row(f"peak efficiency ({label})", "≈ 30%" if variant == "base" else "≈ 40% or more",
               "Fig. 3d–f" if variant == "base" else "Fig. 6", "30% ± 6 points" if variant == "base" else "≥ 40%")
    vbrow = Row(f"VB at peak efficiency ({label})", "≈ 0.25, nearly the same at every frequency",
                "Fig. 3e", "0.25 ± 0.1")
    if not iso:
        return [peak] + ([vbrow] if variant == "base" else [])
    per_f = {}
    for f_hz, ds in sorted(iso.items()):
        st, arr = _peak_eff(ds)
        e, se = _boot(st, arr, rng)
        st2, arr2 = _peak_vb(ds)
        vb, svb = _boot(st2, arr2, rng)
        per_f[f_hz] = (e, se, vb, svb)
    best = max(per_f, key=lambda f: per_f[f][0] if math.isfinite(per_f[f][0]) else -1)
    peak.value, peak.sem = per_f[best][0], per_f[best][1]
    peak.extra = {"per_frequency": {f"{f:g}": {"peak_efficiency": v[0], "sem": v[1], "VB": v[2], "VB_sem": v[3]}
                                    for f, v in per_f.items()}}
    peak.note = "max over frequencies (" + ", ".join(f"{f:g} Hz: {v[0]:.3f}" for f, v in per_f.items()) + ")"
    if variant == "base":
        _band_check(peak, 0.24, 0.36)
        vbrow.value, vbrow.sem = per_f[best][2], per_f[best][3]
        _band_check(vbrow, 0.15, 0.35)
        vbs = [v[2] for v in per_f.values() if math.isfinite(v[2])]
        vbrow.note = ("VB at the peak per frequency: " + ", ".join(f"{f:g} Hz {v[2]:.2f}" for f, v in per_f.items())
                      + (f"; spread {max(vbs) - min(vbs):.2f}" if vbs else ""))
        return [peak, vbrow]
    _band_check(peak, 0.40, math.inf)
    return [peak]


def _efficiency_vs_frequency_row(group):
    row = Row("peak efficiency vs frequency", "rises, plateau above ≈ 60 Hz", "Fig. 3f",
              "check: rises from the lowest frequency to 60 Hz; above 60 Hz within 3 points")
    iso = _iso_files(group)
    if len(iso) < 3:
        return row
    peaks = {}
    for f_hz, ds in iso.items():
        stat, arrays = _peak_eff(ds)
        peaks[f_hz] = stat(*arrays)
    fs = sorted(peaks)
    low = [f for f in fs if f <= 60]
    high = [peaks[f] for f in fs if f >= 60]
    rises = len(low) >= 2 and peaks[low[-1]] > peaks[low[0]]
    plateau = len(high) >= 2 and (max(high) - min(high)) <= 0.03
    row.value = peaks[fs[-1]] - peaks[fs[0]]
    row.status = "pass" if rises and plateau else "miss"
    row.note = ", ".join(f"{f:g} Hz {peaks[f]:.3f}" for f in fs) + f" (rises: {rises}, plateau: {plateau})"
    return row


def _rf_row(group):
    row = Row("R_f above 750 nm/s", "≈ 1, rises with v; curves overlap across f", "Fig. 5a",
              "check: R_f ≥ 0.95 wherever mean v > 750 nm/s")
    iso = _iso_files(group)
    if not iso:
        return row
    vals = []
    for ds in iso.values():
        v, rf = _nanmean(ds["velocity"].values), _nanmean(ds["R_f"].values)
        vals += [r for vv, r in zip(v, rf) if np.isfinite(vv) and vv > 750 and np.isfinite(r)]
    if not vals:
        row.note = "no load with mean velocity above 750 nm/s"
        return row
    row.value = float(min(vals))
    row.status = "pass" if row.value >= 0.95 else "miss"
    row.note = f"minimum R_f over {len(vals)} (frequency, load) points above 750 nm/s"
    return row


def _motor_unit_rows(group, rng, variant, label, targets):
    """Motor units (Figs. 4, 6): loads = fibre load x N; T1 = 100 x the
    zero-velocity load of one fibre at 100 Hz (baseline)."""
    out = []
    base100 = _iso_files(group).get(100.0)
    f40 = _iso_files(group, variant).get(40.0)
    for n_fibres, target in targets:
        row = Row(f"motor unit ({n_fibres} fibres, 40 Hz{label}) isometric load / T1", f"≈ {target} T1",
                  "Fig. 4" if variant == "base" else "Fig. 6", f"{target} ± 20% (project band)")
        if base100 is not None and f40 is not None:
            s1, a1 = _zero_load(f40)
            s2, a2 = _zero_load(base100)
            stat = lambda v40, v100: n_fibres * s1(v40) / (100.0 * s2(v100))
            row.value, row.sem = _boot(stat, a1 + a2, rng)
            _band_check(row, *_rel_band(target, 0.2))
        out.append(row)
    return out


def _gap_rows(group, rng):
    out = []
    for variant, label, band, ok in (("base", "low Pi", "< 5 points", lambda g: g < 0.05),
                                     ("pi20", "20 mM Pi", "> 10 points", lambda g: g > 0.10)):
        row = Row(f"efficiency gap 100 vs 40 Hz ({label})", band, "Figs. 4, 6", band)
        iso = _iso_files(group, variant)
        if 40.0 in iso and 100.0 in iso:
            s40, a40 = _peak_eff(iso[40.0])
            s100, a100 = _peak_eff(iso[100.0])
            row.value, row.sem = _boot(lambda x, y: s100(y) - s40(x), a40 + a100, rng)
            if math.isfinite(row.value):
                row.status = "pass" if ok(abs(row.value)) else "miss"
        out.append(row)
    return out


def _fenn_row(group):
    row = Row("Fenn effect", "strong at high f, fading at low f", "Fig. 3c",
              "check: rise of P_in from the highest load to its maximum, relative, larger at the highest frequency than at the lowest")
    iso = _iso_files(group)
    if len(iso) < 2:
        return row
    rel = {}
    for f_hz, ds in iso.items():
        pin = _nanmean(ds["P_in"].values)
        fin = np.isfinite(pin)
        if fin.sum() >= 2:
            last = pin[fin][-1]
            rel[f_hz] = float((np.nanmax(pin) - last) / np.nanmax(pin))
    if len(rel) < 2:
        return row
    lo, hi = min(rel), max(rel)
    row.value = rel[hi] - rel[lo]
    row.status = "pass" if rel[hi] > rel[lo] else "miss"
    row.note = ", ".join(f"{f:g} Hz {v:.2f}" for f, v in sorted(rel.items()))
    return row


def build(paths, seed: int = 0) -> dict:
    """The report as a dict {column: [Row...]} plus metadata."""
    idx = index(paths)
    report = {}
    for col, group in sorted(idx.items()):
        rng = np.random.default_rng(seed)
        anyds = next(iter(group.values()))
        T0 = json.loads(anyds.attrs["parameters"]).get("T0_ref", 250.0)
        rows = (_twitch_rows(group, rng) + _tetanus_rows(group, rng) + _isometric_rows(group, rng, T0)
                + _power_ratio_rows(group, rng, T0) + _efficiency_rows(group, rng)
                + [_efficiency_vs_frequency_row(group), _rf_row(group)]
                + _motor_unit_rows(group, rng, "base", "", ((50, 0.45), (100, 0.9)))
                + _motor_unit_rows(group, rng, "pi20", ", 20 mM Pi", ((50, 0.25), (100, 0.5)))
                + _efficiency_rows(group, rng, "pi20", "20 mM Pi") + _gap_rows(group, rng) + [_fenn_row(group)])
        report[col] = {"rows": rows, "inputs": sorted(ds.attrs["_path"] for ds in group.values()),
                       "parameters_hash": sorted({ds.attrs.get("parameters_hash", "?") for ds in group.values()})}
    return report


def _fmt(v, se):
    if not math.isfinite(v):
        return "—"
    mag = max(abs(v), 1e-12)
    digits = 3 if mag < 10 else 1
    s = f"{v:.{digits}f}"
    if math.isfinite(se):
        s += f" ± {se:.{digits}f}"
    return s


def to_markdown(report: dict, command: str = "") -> str:
    cols = sorted(report)
    lines = ["# Validation report", "",
             "Model against the paper's reported values (MODEL.md §12). Values are the model's",
             "mean ± sem (bootstrap over replicates); slipped runs are excluded and counted.", ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    head = "| target | paper | where | band | " + " | ".join(f"{c} | {c} status" for c in cols) + " |"
    lines += [head, "|" + "---|" * (4 + 2 * len(cols))]
    n = len(report[cols[0]]["rows"])
    for i in range(n):
        r0 = report[cols[0]]["rows"][i]
        cells = [r0.target, r0.paper, r0.where, r0.band]
        for c in cols:
            r = report[c]["rows"][i]
            cells += [_fmt(r.value, r.sem), r.status]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [""]
    for c in cols:
        lines += [f"## Notes: {c}", ""]
        for r in report[c]["rows"]:
            if r.note:
                lines.append(f"* **{r.target}**: {r.note}")
        lines += ["", f"Parameter hashes: {', '.join(report[c]['parameters_hash'])}", "",
                  "Inputs: " + ", ".join(f"`{p}`" for p in report[c]["inputs"]), ""]
    return "\n".join(lines)


def to_json(report: dict) -> str:
    return json.dumps({c: {"rows": [r.__dict__ for r in v["rows"]], "inputs": v["inputs"],
                           "parameters_hash": v["parameters_hash"]} for c, v in report.items()},
                      indent=2, default=float, allow_nan=True)
