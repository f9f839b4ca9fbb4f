"""Motor units (Fig. 4, and Fig. 6 with added phosphate): the fibre's F-V
curves scaled to motor units of several sizes, loads relative to T1."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import ensemble as ens
from . import axes as A
from . import data as D
from .save import save
from .style import colors

BOUND_TEXT = {1: "", 0: " (lower bound: no load lengthened)", -1: " (upper bound: the lightest load lengthened)"}


def motor_unit_data(paths: list[str], figure: str, condition: str, frequencies, sizes,
                    reference_condition: str, reference_frequency: float,
                    reference_fibres: int = 100) -> xr.Dataset:
    """Motor units of `sizes` fibres from F-V files of `condition` at
    `frequencies`.  T1 = reference_fibres x the zero-velocity load of one
    fibre of `reference_condition` at `reference_frequency` (the baseline
    file of the condition itself for Fig. 4; for Fig. 6 the file of the
    condition without added Pi, given beside the curves)."""
    runs = D.read(paths)
    D.require_kind(runs, "isotonic", figure)
    sizes = [int(n) for n in sizes]
    if not sizes or any(n < 1 for n in sizes) or len(set(sizes)) != len(sizes):
        raise ValueError(f"{figure}: sizes must be distinct positive fibre counts, got {sizes}")
    frequencies = [float(f) for f in frequencies]
    ref = [r for r in runs if r.condition == reference_condition and r.frequency == float(reference_frequency)]
    if len(ref) != 1:
        raise ValueError(f"{figure}: need exactly one {reference_condition!r} file at {reference_frequency:g} Hz "
                         f"to define T1, found {len(ref)}: {D.names(ref) or 'none'} among {D.names(runs)}")
    ref = ref[0]
    curves = [r for r in runs if r.condition == condition]
    other = [r for r in runs if r.condition != condition and r is not ref]
    if other:
        raise ValueError(f"{figure}: inputs of neither condition {condition!r} nor the T1 reference: "
                         + ", ".join(f"{r.path} ({r.condition or '?'!r}, {r.frequency:g} Hz)" for r in other))
    D.require_same(curves, "hash", figure, f"parameter set within condition {condition!r}")
    D.unique_by(curves, lambda r: r.frequency, figure, "frequency (Hz)")
    curves = sorted(D.select_frequencies(curves, frequencies, figure), key=lambda r: r.frequency)
    T1_fibre, bound = D.zero_load(ref)
    if not math.isfinite(T1_fibre):
        raise ValueError(f"{figure}: {ref.path} has no finite mean velocity: T1 undefined")
    T1 = reference_fibres * T1_fibre
    ds = D.fv_block(curves, ["VB", "P_in", "efficiency"], "frequency", [r.frequency for r in curves],
                    D.freq_attrs())
    size = xr.DataArray(np.array(sizes), dims="size", attrs={"units": "1", "long_name": "fibres per motor unit"})
    ds = ds.assign_coords(size=size)
    ds["mu_load"] = (ds["size"] * ds["load"]).assign_attrs(units="pN", long_name="motor-unit load = fibres x fibre load")
    ds["TD"] = (ds["mu_load"] / T1).assign_attrs(units="1", long_name="TD = motor-unit load / T1")
    for st in ("mean", "sem", "sd"):
        ds[f"P_in_mu_{st}"] = (ds["size"] * ds[f"P_in_{st}"] / D.AW_PER_FW).assign_attrs(
            ens.summary_attrs("P_in_mu", st, "fW", "motor-unit power consumption (fibres x fibre P_in)"))
    ds = ds.drop_vars(["P_in_mean", "P_in_sem", "P_in_sd"]).rename({"P_in_n": "P_in_mu_n"})
    ds["P_in_mu_n"].attrs = ens.summary_attrs("P_in_mu", "n", "1", "fibre power consumption")
    ds["T1"] = ((), T1, {"units": "pN", "long_name": f"T1 = {reference_fibres} x zero-velocity load of one "
                         f"{reference_condition} fibre at {reference_frequency:g} Hz", "source_file": ref.path,
                         "reference_fibres": int(reference_fibres), "reference_frequency_hz": float(reference_frequency),
                         "bracketed": int(bound)})
    zl = [D.zero_load(r) for r in curves]
    ds["fibre_zero_velocity_load"] = (("frequency",), [z[0] for z in zl],
                                      {"units": "pN", "long_name": "zero-velocity load of one fibre (docs/model/observables.md)"})
    ds["fibre_zero_velocity_load_bracketed"] = (("frequency",), [int(z[1]) for z in zl],
                                                dict(D.BOUND_FLAG_ATTRS, long_name="1: a load lengthened "
                                                     "(interpolated); 0: a lower bound (the largest load that still "
                                                     "shortens); -1: an upper bound (the lightest load lengthens)"))
    ds["mu_isometric_load_T1"] = (ds["size"] * ds["fibre_zero_velocity_load"] / T1).assign_attrs(
        units="1", long_name="motor-unit zero-velocity load / T1")
    ds.attrs["T1_reference_condition"] = reference_condition
    ds.attrs["T1_reference_hash"] = ref.hash
    ds.attrs["condition"] = condition
    out = D.finish(ds, curves + ([ref] if ref not in curves else []), figure, condition=condition,
                   frequencies=frequencies, sizes=sizes, reference_condition=reference_condition,
                   reference_frequency=reference_frequency, reference_fibres=reference_fibres)
    out.attrs["parameters_hash"] = curves[0].hash
    return out


@D.requires("sizes", "frequencies", "condition", "reference_frequency")
def fig4_data(paths: list[str], sizes=None, frequencies=None, condition: str | None = None,
              reference_frequency: float | None = None, reference_fibres: int = 100) -> xr.Dataset:
    # T1 is the condition's own fibre at reference_frequency
    return motor_unit_data(paths, "fig4", condition, frequencies, sizes, condition, reference_frequency,
                           reference_fibres)


@D.requires("sizes", "frequencies", "condition", "reference_condition", "reference_frequency")
def fig6_data(paths: list[str], sizes=None, frequencies=None, condition: str | None = None,
              reference_condition: str | None = None, reference_frequency: float | None = None,
              reference_fibres: int = 100) -> xr.Dataset:
    return motor_unit_data(paths, "fig6", condition, frequencies, sizes, reference_condition,
                           reference_frequency, reference_fibres)


def motor_unit_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "motor_unit_plot")
    s, fig, ax = A.setup(style, 3, max(1, ds.sizes["frequency"]), 1.25)
    sizes = ds["size"].values
    cols = colors(len(sizes), s["cmap"])  # sizes are ordered: a sequential map
    nf = ds.sizes["frequency"]
    figure = ds.attrs.get("figure", "")
    for j, f in enumerate(ds["frequency"].values):
        hollow = A.unsteady(ds, {"frequency": f})
        for i, n in enumerate(sizes):
            TD = ds["TD"].sel(size=n).values
            kw = dict(color=cols[i], marker="o", label=f"{n} fibres")
            v = A.mean_sem(ds, "VB", {"frequency": f})
            A.eb(ax[0, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
            v = A.mean_sem(ds, "P_in_mu", {"frequency": f, "size": n})
            A.eb(ax[1, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
            v = A.mean_sem(ds, "efficiency", {"frequency": f})
            A.eb(ax[2, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
    titles = (("VB = v / (1000 nm/s)", "shortening velocity"),
              ("motor-unit $P_{in}$ (fW)", "power consumption"),
              (r"efficiency $\eta$", "efficiency"))
    for i, (lab, title) in enumerate(titles):
        for j, f in enumerate(ds["frequency"].values):
            ax[i, j].set(xlabel="TD = motor-unit load / T1", ylabel=lab,
                         title=f"({A.LETTERS[i * nf + j]}) {title} vs motor-unit load, {f:g} Hz")
            A.floor0(ax[i, j], "x")
            A.floor0(ax[i, j])
    A.same_limits(ax, x=True)
    A.legend(ax[0, 0], s, title="motor-unit size")
    T1 = float(ds["T1"])
    nref = int(ds["T1"].attrs["reference_fibres"])
    fref = float(ds["T1"].attrs["reference_frequency_hz"])
    ref = ds.attrs.get("T1_reference_condition", "?")
    bound = BOUND_TEXT.get(int(ds["T1"].attrs.get("bracketed", 1)), "")
    name = {"fig4": "Fig. 4", "fig6": "Fig. 6"}.get(figure, figure)
    A.suptitle(fig, f"{name} — motor units{A.condition_text(ds)}, mean ± sem of the fibre\n"
                    f"T1 = {nref} × zero-velocity load of one {ref} fibre at {fref:g} Hz = {nref} × {T1 / nref:.1f} pN"
                    f"{bound}", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
