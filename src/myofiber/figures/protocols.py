"""The generic figure of any protocol-file run: force, position and
R_active against time, and a force-length loop when the length varies.
A trace that stays constant (the position under a length hold, the force
under a force clamp) carries nothing: its value goes into the title, not
into a flat panel."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from . import axes as A
from . import data as D
from .save import save

TRACES = (("force", "force (pN)", "C0", "pN"), ("x_load", "loaded-end position (nm)", "C1", "nm"),
          ("R_active", "R_active", "C2", ""))
FLAT_TOLERANCE = 1e-6  # a trace whose range is below this (its own units) is constant


def protocol_data(paths) -> xr.Dataset:
    """One protocol file's mean traces (force, position, R_active)."""
    runs = D.read(paths)
    if len(runs) != 1:
        raise ValueError(f"protocol: expects one protocol file, got {len(runs)}")
    r = runs[0]
    for v in ("force_mean", "x_load_mean", "R_active_mean"):
        if v not in r.ds:
            raise ValueError(f"{r.path}: no {v!r} (not a file of `myofiber simulate`)")
    d = r.ds
    data = {}
    for name in ("force", "x_load", "R_active"):
        data.update(D.mean_sem(d, name, "time"))
    x = d["x_load_mean"].values
    data["length_varies"] = ((), np.int8(np.nanmax(x) - np.nanmin(x) > FLAT_TOLERANCE if np.isfinite(x).any() else 0),
                             {"units": "1", "long_name": "the loaded end moves (1) or not"})
    data["n"] = ((), np.int32(d.sizes["replicate"] - int(d["slipped"].sum())),
                 {"units": "1", "long_name": "replicates that did not slip"})
    ds = xr.Dataset(data, coords={"time": d["time"]})
    ds.attrs["protocol_name"] = r.kind
    return D.finish(ds, runs, "protocol", **({"condition": r.condition} if r.condition else {}))


def _constant(m) -> float | None:
    """The value of a constant trace; None if it varies (or has no value)."""
    ok = np.isfinite(m)
    if not ok.any() or np.ptp(m[ok]) > FLAT_TOLERANCE:
        return None
    return float(m[ok][0])


def protocol_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "protocol_plot")
    loop = bool(ds["length_varies"])
    shown, held = [], []
    for name, label, col, unit in TRACES:
        c = _constant(ds[f"{name}_mean"].values)
        if c is None or (name == "x_load" and loop):
            shown.append((name, label, col))
        else:
            held.append(f"{label.split(' (')[0]} constant at {c:g}{' ' + unit if unit else ''}")
    shown = shown or [TRACES[0][:3]]  # nothing varies: still show the force
    s, fig, axes = A.setup(style, len(shown), 2 if loop else 1, 0.3 * len(shown))
    t = ds["time"].values
    for (name, label, col), ax in zip(shown, axes[:, 0]):
        m, e = ds[f"{name}_mean"].values, ds[f"{name}_sem"].values
        ax.fill_between(t, m - e, m + e, color=col, alpha=0.25, lw=0)
        ax.plot(t, m, color=col, lw=1.0)
        ax.set(ylabel=label, xlim=(t[0], t[-1]))
    axes[-1, 0].set_xlabel(f"{ds['time'].attrs.get('long_name', 'time')} (ms)")
    if loop:  # the force-length loop spans the right column
        gs = axes[0, 1].get_gridspec()
        for ax in axes[:, 1]:
            ax.remove()
        ax = fig.add_subplot(gs[:, 1])
        ax.plot(ds["x_load_mean"].values, ds["force_mean"].values, color="C0", lw=0.9)
        ax.set(xlabel="loaded-end position (nm; − shortens)", ylabel="force (pN)",
               title="force–length (mean traces)")
    title = f"protocol {ds.attrs.get('protocol_name', '?')}{A.condition_text(ds)}, mean ± sem"
    A.suptitle(fig, title + (f"\n{'; '.join(held)}" if held else ""), ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
