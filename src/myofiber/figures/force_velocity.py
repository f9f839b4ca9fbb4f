"""Force-velocity figures of one fibre: Fig. 3 (F-V and energetics at each
frequency), Fig. 5 (power-stroke features against velocity), Fig. S2 (the
replicate spread) and Fig. S6 (Ca precipitation)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from . import axes as A
from . import data as D
from .save import save
from .style import palette


# ---- Fig. 3: force-velocity and energetics at each frequency --------------------
@D.requires("condition")
def fig3_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    """F-V files of `condition`, one per frequency (default: whatever is given;
    e.g. frequencies=[20, 30, 40, 60, 80, 100] insists on exactly those).
    η_max is observables.efficiency_peak of each mean curve (the validation
    report's); its sem, n, load and VB are those of the largest point."""
    runs = D.fv_runs(paths, "fig3", condition, frequencies)
    T0 = float(runs[0].param("T0_ref"))
    ds = D.fv_block(runs, ["VB", "P_out", "P_in", "efficiency"], "frequency",
                    [r.frequency for r in runs], D.freq_attrs())
    ds = D.add_tb(ds, T0)
    eta = ds["efficiency_mean"]
    has = eta.notnull().any("load")
    imax = eta.fillna(-np.inf).argmax("load")

    def pick(v):
        return xr.where(has, ds[v].isel(load=imax), np.nan)
    ds["efficiency_peak"] = xr.DataArray([D.peak_efficiency(r) for r in runs], dims="frequency").assign_attrs(
        units="1", long_name="peak of the mean efficiency against the mean velocity (vertex of the parabola "
                             "through the largest point and its neighbours; the largest point at the end of "
                             "the grid)", ancillary_variables="efficiency_peak_sem efficiency_peak_n")
    ds["efficiency_peak_sem"] = pick("efficiency_sem").assign_attrs(
        units="1", long_name="standard error of the mean efficiency at the load of the largest point")
    ds["efficiency_peak_n"] = xr.where(has, ds["efficiency_n"].isel(load=imax), 0).astype(np.int32).assign_attrs(
        units="1", long_name="replicates with a finite efficiency at the load of the largest point")
    ds["load_at_peak"] = xr.where(has, ds["load"].isel(load=imax), np.nan).assign_attrs(
        units="pN", long_name="load of the largest mean efficiency on the grid")
    ds["VB_at_peak"] = pick("VB_mean").assign_attrs(units="1", long_name="VB at the largest mean efficiency")
    ds = ds.drop_vars([v for v in ds.coords if v not in ("frequency", "load", "TB")], errors="ignore")
    return D.finish(ds, runs, "fig3", condition=condition, frequencies=frequencies)


def fig3(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "fig3")
    s, fig, axes = A.setup(style, 2, 3)
    ax = axes.ravel()
    freqs = ds["frequency"].values
    cols = palette(len(freqs), s)
    TB = ds["TB"].values
    for i, f in enumerate(freqs):
        kw = dict(color=cols[i], marker="o", label=f"{f:g} Hz")
        sel = {"frequency": f}
        hollow = A.unsteady(ds, sel)
        for k, name in enumerate(("VB", "P_out", "P_in", "efficiency")):
            v = A.mean_sem(ds, name, sel)
            A.eb(ax[k], TB, v["mean"], v["sem"], hollow=hollow, **kw)
        e, vb = A.mean_sem(ds, "efficiency", sel), A.mean_sem(ds, "VB", sel)
        A.eb(ax[4], vb["mean"], e["mean"], e["sem"], xerr=vb["sem"], hollow=hollow, **kw)
    ax[0].set(xlabel="TB = T / T0", ylabel="VB = v / (1000 nm/s)", title="(a) shortening velocity vs load")
    ax[1].set(xlabel="TB = T / T0", ylabel=r"$P_{out}$ (aW)", title="(b) output power vs load")
    ax[2].set(xlabel="TB = T / T0", ylabel=r"$P_{in}$ (aW)", title="(c) power consumption vs load")
    ax[3].set(xlabel="TB = T / T0", ylabel=r"efficiency $\eta$", title="(d) efficiency vs load")
    ax[4].set(xlabel="VB = v / (1000 nm/s)", ylabel=r"efficiency $\eta$", title="(e) efficiency vs velocity")
    A.eb(ax[5], freqs, ds["efficiency_peak"].values, ds["efficiency_peak_sem"].values, color="k", marker="o")
    ax[5].set(xlabel="stimulation frequency (Hz)", ylabel=r"peak efficiency $\eta_{max}$",
              title="(f) peak efficiency vs frequency")
    for a in ax[:5]:
        A.floor0(a, "x")
    for a in ax:
        A.floor0(a)
    A.legend(ax[0], s, title="stimulation", loc="upper right")
    T0 = ds["TB"].attrs.get("T0_pN")
    A.suptitle(fig, f"Fig. 3 — single fibre{A.condition_text(ds)}, mean ± sem"
                    + (f" (T0 = {float(T0):g} pN)" if T0 is not None else ""), ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)


# ---- Fig. 5: power-stroke features vs velocity --------------------------------
@D.requires("condition")
def fig5_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    runs = D.fv_runs(paths, "fig5", condition, frequencies)
    ds = D.fv_block(runs, ["velocity", "R_f", "d_mean", "f_mean"], "frequency",
                    [r.frequency for r in runs], D.freq_attrs())
    ds.attrs["Ls_nm"] = float(runs[0].parameters.get("Ls", math.nan))
    return D.finish(ds, runs, "fig5", condition=condition, frequencies=frequencies)


def fig5(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "fig5")
    s, fig, axes = A.setup(style, 1, 3, 0.5)
    ax = axes[0]
    freqs = ds["frequency"].values
    cols = palette(len(freqs), s)
    lost = 0
    for i, f in enumerate(freqs):
        sel = {"frequency": f}
        v = A.mean_sem(ds, "velocity", sel)
        hollow = A.unsteady(ds, sel)
        lost += int((~np.isfinite(v["mean"])).sum())
        for k, name in enumerate(("R_f", "d_mean", "f_mean")):
            y = A.mean_sem(ds, name, sel)
            A.eb(ax[k], v["mean"], y["mean"], y["sem"], xerr=v["sem"], hollow=hollow, color=cols[i], marker="o",
                 label=f"{f:g} Hz")
    ax[0].set(ylabel=r"$R_f$ (fraction of full strokes)", title="(a) full power strokes", ylim=(0, 1.08))
    Ls = ds.attrs.get("Ls_nm")
    Ls = float(Ls) if Ls is not None and math.isfinite(float(Ls)) else None
    ax[1].set(ylabel=r"$\bar d$ (nm)", title="(b) mean swing distance per cycle"
              + (f"\n(dotted line: Ls = {Ls:g} nm)" if Ls else ""))
    if Ls:
        ax[1].axhline(Ls, color="0.6", ls=":", lw=0.8)
    ax[2].set(ylabel=r"$\bar f$ (pN)", title="(c) mean force of attached motors")
    for a in ax:
        a.set_xlabel("shortening velocity v (nm/s)")
        A.floor0(a, "x")
    A.floor0(ax[1])
    if Ls:
        ax[1].set_ylim(top=max(ax[1].get_ylim()[1], Ls * 1.08))
    fig._myo_unplaced = lost  # no velocity, no place on these axes: said under the figure (axes.marks_key)
    A.legend(ax[2], s, title="stimulation")
    A.suptitle(fig, f"Fig. 5 — power-stroke features{A.condition_text(ds)}, mean ± sem", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)


# ---- Fig. S2: error bars at 40 and 100 Hz ----------------------------------------
@D.requires("frequencies", "condition")
def figS2_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    runs = D.fv_runs(paths, "figS2", condition, frequencies)
    ds = D.fv_block(runs, ["VB", "efficiency"], "frequency", [r.frequency for r in runs], D.freq_attrs())
    ds = D.add_tb(ds, float(runs[0].param("T0_ref")))
    return D.finish(ds, runs, "figS2", condition=condition, frequencies=list(frequencies))


def figS2(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "figS2")
    s, fig, axes = A.setup(style, 1, 2, 0.6)
    ax = axes[0]
    freqs = ds["frequency"].values
    cols = palette(len(freqs), s)
    TB = ds["TB"].values
    dx = 0.006 * (np.nanmax(TB) - np.nanmin(TB) + 1e-12)
    for a, name in zip(ax, ("VB", "efficiency")):
        for i, f in enumerate(freqs):
            sel = {"frequency": f}
            m = ds[f"{name}_mean"].sel(sel).values
            sd = ds[f"{name}_sd"].sel(sel).values
            se = ds[f"{name}_sem"].sel(sel).values
            n = ds[f"{name}_n"].sel(sel).values
            sl = ds["n_slipped"].sel(sel).values
            x = TB + (i - (len(freqs) - 1) / 2) * dx * 2
            A.eb(a, x, m, sd, color=cols[i], marker="none", ls="none", capsize=4, elinewidth=0.8, alpha=0.6,
                 label=f"{f:g} Hz: ± sd")
            A.eb(a, x, m, se, color=cols[i], marker="o", capsize=2, elinewidth=1.6, label=f"{f:g} Hz: mean ± sem",
                 hollow=A.unsteady(ds, sel))
            for xi, yi, ni, si in zip(x, m, n, sl):
                if np.isfinite(yi):
                    a.annotate(f"{int(ni)}" + (f"/{int(si)}s" if si else ""), (xi, yi), xytext=(3, 3),
                               textcoords="offset points", fontsize=s["font_size"] - 2, color=cols[i])
        a.set_xlabel("TB = T / T0")
        A.floor0(a, "x")
        A.floor0(a)
        A.legend(a, s, loc="best")
    ax[0].set(ylabel="VB = v / (1000 nm/s)", title="(a) error bars of the shortening velocity")
    ax[1].set(ylabel=r"efficiency $\eta$", title="(b) error bars of the energy efficiency")
    A.suptitle(fig, f"Fig. S2 — replicate spread{A.condition_text(ds)}: ± sd (wide light caps) and ± sem "
                    "(narrow dark caps)\nnumbers beside the points: n replicates per load "
                    "('/k s': k slipped runs, excluded)", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)


# ---- Fig. S6: Ca precipitation at 20 mM Pi, 100 Hz ---------------------------------
def _param_diff(a: D.Run, b: D.Run, ignore=()) -> list[str]:
    keys = set(a.parameters) | set(b.parameters)
    return sorted(k for k in keys if k not in ignore and a.parameters.get(k) != b.parameters.get(k))


@D.requires("frequency", "parameter")
def figS6_data(paths: list[str], frequency: float | None = None, parameter: str | None = None) -> xr.Dataset:
    """F-V files (isotonic) and excitation files at `frequency`, one of each
    per value of `parameter` (c_avail: 1 = no precipitation, 0.71 = 29% less
    Ca2+ seen by troponin); otherwise identical parameters."""
    runs = D.read(paths)
    D.require_kind(runs, ("isotonic", "excitation"), "figS6")
    bad = [r for r in runs if r.frequency != float(frequency)]
    if bad:
        raise ValueError(f"figS6: inputs not at {frequency:g} Hz: "
                         + ", ".join(f"{r.path} ({r.frequency:g} Hz)" for r in bad))
    for r in runs[1:]:
        diff = _param_diff(runs[0], r, ignore=(parameter,))
        if diff:
            raise ValueError(f"figS6: {r.path} and {runs[0].path} differ in more than {parameter}: {diff}")
    fv = [r for r in runs if r.kind == "isotonic"]
    ex = [r for r in runs if r.kind == "excitation"]
    fv_by = D.unique_by(fv, lambda r: float(r.param(parameter)), "figS6", f"isotonic {parameter}")
    ex_by = D.unique_by(ex, lambda r: float(r.param(parameter)), "figS6", f"excitation {parameter}")
    if set(fv_by) != set(ex_by) or len(fv_by) < 2:
        raise ValueError(f"figS6: need an isotonic and an excitation file for each of >= 2 values of {parameter}; "
                         f"isotonic: {sorted(fv_by)}, excitation: {sorted(ex_by)} ({D.names(runs)})")
    vals = sorted(fv_by, reverse=True)  # 1.0 (standard) first
    time = ex_by[vals[0]].ds["time"]
    for v in vals[1:]:
        t = ex_by[v].ds["time"]
        if t.size != time.size or not np.allclose(t, time):
            raise ValueError(f"figS6: time grid of {ex_by[v].path} differs from {ex_by[vals[0]].path}")
    ds = D.fv_block([fv_by[v] for v in vals], ["VB", "P_in", "efficiency"], parameter, vals,
                    {"units": "1", "long_name": "fraction of [Ca]_BMP seen by troponin"})
    ds = D.add_tb(ds, float(fv[0].param("T0_ref")))
    ds = ds.assign_coords(time=("time", time.values, {"units": "ms", "long_name": "time from stimulation onset"}))
    ds["R_active"] = ((parameter, "time"), np.stack([ex_by[v].ds["R_active"].values for v in vals]),
                      {"units": "1", "long_name": "fraction of active regulatory units (excitation alone)"})
    ds["condition"] = ((parameter,), [fv_by[v].condition for v in vals],
                       {"long_name": "pipeline condition of the isotonic input"})
    ds.attrs["parameter"] = parameter
    ds.attrs["frequency_hz"] = float(frequency)
    ds.attrs["Pi_mM"] = float(fv[0].parameters.get("Pi", math.nan))
    out = D.finish(ds, runs, "figS6", frequency=frequency, parameter=parameter)
    out.attrs["parameters_hash"] = ", ".join(f"{parameter}={v:g}: {fv_by[v].hash}" for v in vals)
    return out


def figS6(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "figS6")
    s, fig, axes = A.setup(style, 2, 2)
    ax = axes.ravel()
    p = ds.attrs["parameter"]
    vals = ds[p].values
    cols = ["k"] + palette(max(len(vals) - 1, 1), s)

    def lab(v):
        return (f"standard Ca$^{{2+}}$ ({p} = {v:g})" if v == 1.0
                else f"reduced Ca$^{{2+}}$ ({p} = {v:g}, −{(1 - v) * 100:.0f}%)")
    TB = ds["TB"].values
    for i, v in enumerate(vals):
        c = cols[i % len(cols)]
        ax[0].plot(ds["time"].values, ds["R_active"].sel({p: v}).values, color=c, lw=1.0, label=lab(v))
        for k, name in enumerate(("VB", "P_in", "efficiency"), start=1):
            m = A.mean_sem(ds, name, {p: v})
            A.eb(ax[k], TB, m["mean"], m["sem"], color=c, marker="o", label=lab(v), hollow=A.unsteady(ds, {p: v}))
    f = ds.attrs["frequency_hz"]
    ax[0].set(xlabel="time from stimulation onset (ms)", ylabel=r"$R_{active}$",
              title=f"(a) $R_{{active}}$ (excitation alone), {float(f):g} Hz", ylim=(0, None))
    ax[1].set(xlabel="TB = T / T0", ylabel="VB = v / (1000 nm/s)", title="(b) shortening velocity vs load")
    ax[2].set(xlabel="TB = T / T0", ylabel=r"$P_{in}$ (aW)", title="(c) power consumption vs load")
    ax[3].set(xlabel="TB = T / T0", ylabel=r"efficiency $\eta$", title="(d) efficiency vs load")
    for a in ax[1:]:
        A.floor0(a, "x")
        A.floor0(a)
    ax[0].set_ylim(bottom=0)
    A.legend(ax[0], s, loc="lower right")
    A.suptitle(fig, f"Fig. S6 — Ca precipitation at [Pi] = {float(ds.attrs['Pi_mM']):g} mM, "
                    f"{float(f):g} Hz, mean ± sem", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
