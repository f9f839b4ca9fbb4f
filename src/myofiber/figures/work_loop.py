"""The work-loop study: net work, ATP and efficiency per cycle over
stimulation frequency and burst phase, and the loops themselves."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import ensemble as ens
from ..protocols import work_loop
from . import axes as A
from . import data as D
from .save import save
from .style import colors, palette


# ---- work loops ------------------------------------------------------------------------
def _var(r, name):
    try:
        return float(r.protocol["variables"][name])
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{r.path}: protocol variable {name!r} missing") from None


def burst_phase(r) -> float:
    """The burst phase of a work-loop run (protocols.work_loop.burst_phase of its variables)."""
    return work_loop.burst_phase(_var(r, "burst_start_ms"), _var(r, "period_ms"))


@D.requires("condition", "loop_frequencies", "loop_phase")
def work_loop_data(paths, condition=None, loop_frequencies=None, loop_phase=None) -> xr.Dataset:
    """Work-loop files of one condition at several stimulation frequencies
    and burst phases: net work, ATP and efficiency per cycle (mean ± sem)
    on a (frequency, phase) grid, and the mean loop of the last cycle at
    `loop_frequencies` and burst phase `loop_phase` (fraction of a cycle)."""
    runs = D.study_runs(paths, "work_loop", "work_loop", condition, "net_work_mean")
    key = {}
    for r in runs:
        k = (_var(r, "frequency_hz"), round(burst_phase(r), 9))
        if k in key:
            raise ValueError(f"work_loop: two files for frequency {k[0]:g} Hz, phase {k[1]:g}: "
                             f"{key[k].path}, {r.path}")
        key[k] = r
    freqs = sorted({k[0] for k in key})
    phases = sorted({k[1] for k in key})
    names = ("net_work", "atp_per_cycle", "loop_efficiency", "net_power")
    data = {}
    for name in names:
        for stat in ("mean", "sem"):
            arr = np.full((len(freqs), len(phases)), np.nan)
            for (f, p), r in key.items():
                arr[freqs.index(f), phases.index(p)] = float(r.ds[f"{name}_{stat}"])
            u = runs[0].ds[name].attrs.get("units", "1")
            attrs = ens.summary_attrs(name, stat, u, runs[0].ds[name].attrs.get("long_name", name))
            if stat == "mean":
                attrs["ancillary_variables"] = f"{name}_sem"
            data[f"{name}_{stat}"] = (("frequency", "burst_phase"), arr, attrs)
    loop_p = min(phases, key=lambda p: abs(p - float(loop_phase)))
    loops_f = [f for f in map(float, loop_frequencies) if (f, loop_p) in key]
    if not loops_f:
        raise ValueError(f"work_loop: no file at loop_frequencies {loop_frequencies} and phase {loop_p:g}")
    cyc = None
    lx, lf = [], []
    for f in loops_f:
        d = key[(f, loop_p)].ds
        wl = json.loads(d.attrs["work_loop"])
        period = 1000.0 / wl["cycle_hz"]
        t = d["time"].values
        t_end = wl["cycles"] * period
        sel = (t >= t_end - period - 1e-9) & (t <= t_end + 1e-9)
        x, fo = d["x_load_mean"].values[sel], d["force_mean"].values[sel]
        if cyc is None:
            cyc = t[sel] - (t_end - period)
        n = min(len(cyc), len(x))
        lx.append(x[:n])
        lf.append(fo[:n])
        cyc = cyc[:n]
    n = min(map(len, lx))
    data["loop_x"] = (("loop_frequency", "loop_time"), np.stack([a[:n] for a in lx]),
                      {"units": "nm", "long_name": "mean loaded-end position over the last cycle"})
    data["loop_force"] = (("loop_frequency", "loop_time"), np.stack([a[:n] for a in lf]),
                          {"units": "pN", "long_name": "mean force over the last cycle"})
    coords = {"frequency": ("frequency", freqs, D.freq_attrs()),
              "burst_phase": ("burst_phase", phases, {"units": "1", "long_name": "burst onset from the start of "
                                                       "shortening, fraction of a cycle"}),
              "loop_frequency": ("loop_frequency", loops_f, D.freq_attrs()),
              "loop_time": ("loop_time", cyc[:n], {"units": "ms", "long_name": "time within the cycle"})}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["loop_phase"] = loop_p
    wl = json.loads(runs[0].ds.attrs["work_loop"])
    ds.attrs["work_loop"] = json.dumps({k: wl[k] for k in ("cycle_hz", "cycles", "settle_cycles", "amplitude_nm")})
    return D.finish(ds, runs, "work_loop", condition=condition, loop_frequencies=loop_frequencies,
                      loop_phase=loop_phase)


def work_loop_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "work_loop_plot")
    s, fig, axes = A.setup(style, 2, 2)
    ax = axes[0, 0]
    cols = palette(ds.sizes["loop_frequency"], s)
    for k, f in enumerate(ds["loop_frequency"].values):
        ax.plot(ds["loop_x"].values[k], ds["loop_force"].values[k], color=cols[k], lw=1.0, label=f"{f:g} Hz")
    ax.set(xlabel="loaded-end position (nm; − shortens)", ylabel="force (pN)",
           title=f"(a) loops of the last cycle, burst phase {float(ds.attrs['loop_phase']):g}")
    A.legend(ax, s)
    f = ds["frequency"].values
    pcols = colors(ds.sizes["burst_phase"], s["cmap"])
    for ax, name, label, title in ((axes[0, 1], "net_work", "net work per cycle (pN nm)", "(b) net work"),
                                   (axes[1, 0], "loop_efficiency", "efficiency", "(c) efficiency"),
                                   (axes[1, 1], "atp_per_cycle", "ATP per cycle", "(d) ATP used")):
        for j, p in enumerate(ds["burst_phase"].values):
            A.eb(ax, f, ds[f"{name}_mean"].values[:, j], ds[f"{name}_sem"].values[:, j], color=pcols[j],
                   marker="o", label=f"burst phase {p:g}")
        ax.axhline(0.0, color="0.6", lw=0.6)
        ax.set(xlabel="stimulation frequency (Hz)", ylabel=label, title=title)
        A.legend(ax, s)
    wl = json.loads(ds.attrs["work_loop"])
    A.suptitle(fig, f"Work loops{A.condition_text(ds)}: {wl['cycle_hz']:g} Hz cycles, amplitude "
                      f"{wl['amplitude_nm']:g} nm, cycles {wl['settle_cycles']}–{wl['cycles'] - 1} (mean ± sem)", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
