"""The quick length-step study: T1 and T2 against the step, and the force
around each step."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import ensemble as ens
from . import axes as A
from . import data as D
from .save import save
from .style import colors


# ---- length steps ------------------------------------------------------------------
@D.requires("condition")
def length_steps_data(paths, condition=None, trace_ms: float = 10.0) -> xr.Dataset:
    """Length-step files of one condition at several steps: T1/T0 and T2/T0
    (mean ± sem) against the step, and the mean force around each step."""
    runs = D.study_runs(paths, "length_step", "length_steps", condition, "T1_rel_mean")
    by = {}
    for r in runs:
        st = float(json.loads(r.ds.attrs["length_step"])["step_nm"])
        if st in by:
            raise ValueError(f"length_steps: two files for step {st:g} nm: {by[st].path}, {r.path}")
        by[st] = r
    steps = sorted(by)
    data = {}
    for name in ("T1_rel", "T2_rel", "T0"):
        for stat in ("mean", "sem"):
            arr = np.array([float(by[x].ds[f"{name}_{stat}"]) for x in steps])
            attrs = ens.summary_attrs(name, stat, by[steps[0]].ds[name].attrs.get("units", "1"),
                                      by[steps[0]].ds[name].attrs.get("long_name", name))
            if stat == "mean":
                attrs["ancillary_variables"] = f"{name}_sem"
            data[f"{name}_{stat}"] = (("step",), arr, attrs)
    t = by[steps[0]].ds["time"].values
    keep = (t >= -2.0 - 1e-9) & (t <= trace_ms + 1e-9)
    tr = []
    for x in steps:
        d = by[x].ds
        if not np.array_equal(d["time"].values, t):
            raise ValueError(f"length_steps: {by[x].path} has another record grid than {by[steps[0]].path}")
        tr.append(d["force_mean"].values[keep] / float(d["T0_mean"]))
    data["force_rel"] = (("step", "trace_time"), np.stack(tr),
                         {"units": "1", "long_name": "mean force / mean T0 around the step"})
    ds = xr.Dataset(data, coords={"step": ("step", steps, {"units": "nm", "long_name": "length step per "
                                                            "half-sarcomere (negative: release)"}),
                                  "trace_time": ("trace_time", t[keep], {"units": "ms",
                                                                         "long_name": "time from the step"})})
    ls = json.loads(runs[0].ds.attrs["length_step"])
    ds.attrs["t2_ms"] = json.dumps(ls["t2_ms"])
    return D.finish(ds, runs, "length_steps", condition=condition, trace_ms=trace_ms)


def length_steps_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "length_steps_plot")
    s, fig, axes = A.setup(style, 1, 2, 0.6)
    ax = axes[0, 0]
    cols = colors(ds.sizes["step"], s["cmap"])
    for k, x in enumerate(ds["step"].values):
        # steps-post: a record holds until the next (the step itself is instantaneous)
        ax.plot(ds["trace_time"].values, ds["force_rel"].values[k], color=cols[k], lw=0.9, label=f"{x:g} nm",
                drawstyle="steps-post")
    a, b = json.loads(ds.attrs["t2_ms"])
    ax.axvspan(a, b, color="0.85", lw=0, label="T2 window")
    ax.set(xlabel="time from the step (ms)", ylabel="force / T0", title="(a) force around the step")
    A.legend(ax, s, ncol=2)
    ax = axes[0, 1]
    x = ds["step"].values
    A.eb(ax, x, ds["T1_rel_mean"].values, ds["T1_rel_sem"].values, marker="o", color="C0", label="T1 / T0")
    A.eb(ax, x, ds["T2_rel_mean"].values, ds["T2_rel_sem"].values, marker="s", color="C3", label="T2 / T0")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axhline(1.0, color="0.6", lw=0.6, ls=":")
    ax.set(xlabel="step per half-sarcomere (nm; − release)", ylabel="force / T0", title="(b) T1 and T2 curves")
    A.legend(ax, s)
    A.suptitle(fig, f"Quick length steps{A.condition_text(ds)} (mean ± sem)", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
