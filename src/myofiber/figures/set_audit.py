"""The audit figure (not a figure of the paper): figure sets side by side,
in the workflow the paper's text against the authors' program."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import observables as obs
from . import axes as A
from . import data as D
from .save import save
from .style import palette

BOUND_SIGN = {1: "", 0: "≥ ", -1: "≤ "}


@D.requires("conditions", "frequencies")
def audit_data(paths: list[str], conditions=None, frequencies=None, pre_ms: float = 50.0) -> xr.Dataset:
    """F-V files of each condition at each frequency, and one twitch file per
    condition (in the workflow: the paper set, then the authors' program)."""
    runs = D.read(paths)
    D.require_kind(runs, ("isotonic", "twitch"), "audit")
    conditions = list(conditions)
    stray = [r for r in runs if r.condition not in conditions]
    if stray:
        raise ValueError(f"audit: inputs of conditions other than {conditions}: "
                         + ", ".join(f"{r.path} ({r.condition or '?'!r})" for r in stray))
    want = [float(f) for f in frequencies]
    fv_parts, tw_parts, metrics = [], [], []
    for c in conditions:
        at = [r for r in runs if r.condition == c]
        D.require_same(at, "hash", "audit", f"parameter set within condition {c!r}")
        fv = [r for r in at if r.kind == "isotonic"]
        tw = [r for r in at if r.kind == "twitch"]
        if len(tw) != 1:
            raise ValueError(f"audit: need one twitch file of {c!r}, got {len(tw)}: {D.names(tw) or 'none'}")
        D.unique_by(fv, lambda r: r.frequency, "audit", f"{c} frequency (Hz)")
        fv = sorted(D.select_frequencies(fv, want, "audit"), key=lambda r: r.frequency)
        fv_parts.append(D.fv_block(fv, ["VB", "efficiency"], "frequency", [r.frequency for r in fv],
                                   D.freq_attrs()).expand_dims(condition=[c]))
        d, coords = D.series_block(tw[0], "twitch", pre_ms)
        tw_parts.append(xr.Dataset(d, coords=coords).expand_dims(condition=[c]))
        m = obs.twitch_metrics(tw[0].ds["time"].values, tw[0].ds["force_mean"].values)
        zl = [D.zero_load(r) for r in fv]
        peaks = [D.peak_efficiency(r) for r in fv]
        metrics.append((m, zl, at[0].hash, at[0].recipe, peaks))
    T0s = {float(r.param("T0_ref")) for r in runs if r.kind == "isotonic"}
    if len(T0s) != 1:
        raise ValueError(f"audit: conditions use different T0_ref {sorted(T0s)}: TB would not compare")
    ds = xr.merge([xr.concat(fv_parts, dim="condition", join="outer"),
                   xr.concat(tw_parts, dim="condition", join="outer")], combine_attrs="override")
    ds.attrs = {}  # the variables keep their CF attributes; the globals are the audit's own (data.finish)
    ds = D.add_tb(ds, T0s.pop())
    ds = D.int_counts(ds)
    ds["condition"].attrs = {"long_name": "pipeline condition (parameter set) name"}
    ds["condition_hash"] = (("condition",), [m[2] for m in metrics], {"long_name": "parameters_hash of the condition"})
    ds["condition_recipe"] = (("condition",), [json.dumps(m[3]) for m in metrics],
                              {"long_name": "parameter recipe of the condition (JSON)"})
    for k in ("time_to_peak", "t50", "return_time"):
        ds[f"twitch_{k}"] = (("condition",), [m[0][k] for m in metrics],
                             {"units": "ms", "long_name": f"twitch {k.replace('_', ' ')} of the mean trace"})
    ds["zero_velocity_load"] = (("condition", "frequency"), [[z[0] for z in m[1]] for m in metrics],
                                {"units": "pN", "long_name": "F-V zero-velocity load (docs/model/observables.md)"})
    ds["zero_velocity_load_bracketed"] = (("condition", "frequency"), [[int(z[1]) for z in m[1]] for m in metrics],
                                          dict(D.BOUND_FLAG_ATTRS, long_name="1: interpolated; 0: a lower bound; "
                                               "-1: an upper bound"))
    ds["efficiency_peak"] = (("condition", "frequency"), [m[4] for m in metrics],
                             {"units": "1", "long_name": "peak of the mean efficiency against the mean velocity "
                              "(observables.efficiency_peak)"})
    out = D.finish(ds, runs, "audit", conditions=conditions, frequencies=list(frequencies), pre_ms=pre_ms)
    out.attrs["parameters_hash"] = ", ".join(f"{c}: {m[2]}" for c, m in zip(conditions, metrics))
    return out


def audit(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "audit")
    s, fig, axes = A.setup(style, 2, 2)
    ax = axes.ravel()
    conds = list(ds["condition"].values)
    freqs = ds["frequency"].values
    ccol = dict(zip(conds, palette(len(conds), s)))
    marks = ["o", "s", "^", "D"]
    styles = ["-", "--", ":", "-."]
    TB = ds["TB"].values
    for c in conds:
        for j, f in enumerate(freqs):
            kw = dict(color=ccol[c], marker=marks[j % 4], ls=styles[j % 4], label=f"{c}, {f:g} Hz")
            for a, name in ((ax[0], "VB"), (ax[1], "efficiency")):
                m = A.mean_sem(ds, name, {"condition": c, "frequency": f})
                A.eb(a, TB, m["mean"], m["sem"], hollow=A.unsteady(ds, {"condition": c, "frequency": f}), **kw)
        t = ds["twitch_time"].values
        m, e = ds["twitch_force_mean"].sel(condition=c).values, ds["twitch_force_sem"].sel(condition=c).values
        ok = np.isfinite(m)
        ax[2].fill_between(t[ok], (m - e)[ok], (m + e)[ok], color=ccol[c], alpha=0.25, lw=0)
        ax[2].plot(t[ok], m[ok], color=ccol[c], lw=1.0, label=f"{c} (n = {int(ds['twitch_n'].sel(condition=c))})")
    ax[2].axvline(0.0, color="0.4", ls="--", lw=0.8, label="stimulus")
    ax[0].set(xlabel="TB = T / T0", ylabel="VB = v / (1000 nm/s)", title="(a) shortening velocity vs load")
    ax[1].set(xlabel="TB = T / T0", ylabel=r"efficiency $\eta$", title="(b) efficiency vs load")
    ax[2].set(xlabel="time from the stimulus onset (ms)", ylabel="force (pN)", title="(c) twitch, mean ± sem")
    for a in ax[:2]:
        A.floor0(a, "x")
        A.floor0(a)
    for a in ax[:3]:
        A.legend(a, s)
    # (d) the numbers side by side
    rows = [["", *conds]]
    for k, lab in (("time_to_peak", "twitch time to peak (ms)"), ("t50", "twitch t50 (ms)"),
                   ("return_time", "twitch back within 5% (ms)")):
        rows.append([lab, *[A.num(v, ".1f") for v in ds[f"twitch_{k}"].values]])
    for f in freqs:
        zl = ds["zero_velocity_load"].sel(frequency=f).values
        br = ds["zero_velocity_load_bracketed"].sel(frequency=f).values
        rows.append([f"zero-velocity load, {f:g} Hz (pN)",
                     *[("" if not math.isfinite(float(v)) else BOUND_SIGN.get(int(b), "")) + A.num(v, ".0f")
                       for v, b in zip(zl, br)]])
        rows.append([f"peak efficiency, {f:g} Hz",
                     *[A.num(v, ".3f") for v in ds["efficiency_peak"].sel(frequency=f).values]])
    ax[3].axis("off")
    w = 0.52
    tab = ax[3].table(cellText=rows[1:], colLabels=rows[0], cellLoc="center", bbox=[0.0, 0.05, 1.0, 0.85],
                      colWidths=[w] + [(1 - w) / len(conds)] * len(conds))
    tab.auto_set_font_size(False)
    tab.set_fontsize(s["font_size"] - 1)
    ax[3].set_title("(d) summary (means; ≥ / ≤: the zero-velocity load is a bound; —: not reached / no data)")
    A.suptitle(fig, f"Audit — {' vs '.join(map(str, conds))}, mean ± sem", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
