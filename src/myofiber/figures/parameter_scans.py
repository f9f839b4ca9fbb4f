"""Figs. S3-S5 (and any configured scan): the F-V curves of a figure set
with one parameter scaled."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import io
from ..params import ParameterError, parse_override
from . import axes as A
from . import data as D
from .save import save
from .style import plt

PARAMETER_LABELS = {"gamma": r"$\gamma$", "kmR": r"$k_{-R}$", "ka": r"$k_a$"}


def recipe_scale(recipe: dict | None, parameter: str, path: str = "?") -> tuple[float, dict]:
    """(scale of `parameter`, the recipe without it) from a parameter recipe:
    the product of its `parameter*=factor` overrides, 1.0 if there is none.
    An absolute `parameter=value` override is not a scale: ValueError."""
    if not isinstance(recipe, dict):
        raise ValueError(f"{path}: no parameter_recipe attribute (cannot tell the scale of {parameter!r})")
    scale, rest = 1.0, []
    for text in recipe.get("overrides", []):
        try:
            name, op, value = parse_override(str(text))
        except ParameterError:
            name = None  # not an override of `parameter`: kept as it is
        if name == parameter:
            if op != "scale":
                raise ValueError(f"{path}: override {text!r} sets {parameter} absolutely, not as a scale")
            scale *= float(value)
        else:
            rest.append(text)
    return scale, {"set": recipe.get("set"), "overlays": list(recipe.get("overlays", [])), "overrides": rest}


def _param_unit(name: str) -> str:
    """UDUNITS spelling of a parameter's unit (from the parameter spec)."""
    from ..params import load_spec

    spec = load_spec().get(name)
    return io.udunits(spec.unit) if spec is not None else "1"


def sensitivity_data(paths: list[str], parameter: str, frequencies, figure: str | None = None) -> xr.Dataset:
    """F-V files at `frequencies`, the conditions differing only in a scaling
    of `parameter` (read from each file's parameter_recipe; baseline = 1)."""
    figure = figure or f"sensitivity[{parameter}]"
    runs = D.read(paths)
    D.require_kind(runs, "isotonic", figure)
    scales, base = {}, {}
    for r in runs:
        scales[r.path], base[r.path] = recipe_scale(r.recipe, parameter, r.path)
    groups = {}
    for r in runs:
        groups.setdefault(json.dumps(base[r.path], sort_keys=True), []).append(r.path)
    if len(groups) > 1:
        raise ValueError(f"{figure}: inputs differ in more than {parameter}: "
                         + "; ".join(f"{k}: {', '.join(v)}" for k, v in groups.items()))
    want = [float(f) for f in frequencies]
    extra = [r for r in runs if r.frequency not in want]
    if extra:
        raise ValueError(f"{figure}: inputs at frequencies not asked for ({frequencies} Hz): {D.names(extra)}")
    # a scale must give one parameter value (cross-check the recipe with the value)
    for sc in set(scales.values()):
        vals = {float(r.param(parameter)) for r in runs if scales[r.path] == sc}
        if len(vals) > 1:
            raise ValueError(f"{figure}: scale {sc:g} of {parameter} gives different values {sorted(vals)}")
    D.unique_by(runs, lambda r: (scales[r.path], r.frequency), figure, "(scale, frequency)")
    svals = sorted(set(scales.values()))
    parts = []
    for f in want:
        at = [r for r in runs if r.frequency == f]
        if not at:
            raise ValueError(f"{figure}: no input at {f:g} Hz among {D.names(runs)}")
        at = sorted(at, key=lambda r: scales[r.path])
        block = D.fv_block(at, ["VB", "P_in", "efficiency"], "scale", [scales[r.path] for r in at],
                           {"units": "1", "long_name": f"scale of {parameter} (1 = baseline)"})
        parts.append(block.reindex(scale=svals).expand_dims(frequency=[f]))
    ds = xr.concat(parts, dim="frequency", join="outer")
    ds["frequency"].attrs = D.freq_attrs()
    ds = D.add_tb(ds, float(runs[0].param("T0_ref")))
    values = {sc: float(next(r.param(parameter) for r in runs if scales[r.path] == sc)) for sc in svals}
    ds = D.int_counts(ds)
    ds[f"{parameter}_value"] = (("scale",), [values[sc] for sc in svals],
                                {"long_name": f"resolved value of {parameter}",
                                 "units": _param_unit(parameter)})
    ds["hash"] = (("scale", "frequency"), [[next((r.hash for r in runs if scales[r.path] == sc and r.frequency == f),
                                                  "") for f in want] for sc in svals],
                  {"long_name": "parameters_hash of the input file"})
    ds.attrs["parameter"] = parameter
    out = D.finish(ds, runs, figure, parameter=parameter, frequencies=list(frequencies))
    out.attrs["parameters_hash"] = ", ".join(f"×{sc:g}: {h}" for sc, h in
                                             sorted({(scales[r.path], r.hash) for r in runs}))
    out.attrs["builder"] = "sensitivity"  # drawn by `myofiber figure sensitivity` under any figure name
    return out


# any scaled parameter, the figure named by the `figure` option (the
# workflow's studies.sensitivity.parameters)
scan_data = D.requires("parameter", "frequencies", "figure")(sensitivity_data)


@D.requires("parameter", "frequencies")
def figS3_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS3")


@D.requires("parameter", "frequencies")
def figS4_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS4")


@D.requires("parameter", "frequencies")
def figS5_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS5")


def sensitivity_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "sensitivity_plot")
    s, fig, ax = A.setup(style, 3, max(1, ds.sizes["frequency"]), 1.25)
    p = ds.attrs.get("parameter", "?")
    plab = PARAMETER_LABELS.get(p, p)
    scales = ds["scale"].values
    cm = plt.get_cmap("coolwarm")
    lo, hi = float(np.min(scales)), float(np.max(scales))

    def col(sc):
        return "k" if sc == 1.0 else cm(0.5 if hi == lo else 0.05 + 0.9 * (sc - lo) / (hi - lo))
    TB = ds["TB"].values
    rows = (("VB", "VB = v / (1000 nm/s)", "shortening velocity"),
            ("P_in", r"$P_{in}$ (aW)", "power consumption"),
            ("efficiency", r"efficiency $\eta$", "efficiency"))
    for j, f in enumerate(ds["frequency"].values):
        for i, (name, lab, title) in enumerate(rows):
            a = ax[i, j]
            for sc in scales:
                sel = {"frequency": f, "scale": sc}
                v = A.mean_sem(ds, name, sel)
                A.eb(a, TB, v["mean"], v["sem"], color=col(sc), marker="o", hollow=A.unsteady(ds, sel),
                     lw=1.8 if sc == 1.0 else 1.0, label=f"{sc * 100:g}%" + (" (unscaled)" if sc == 1.0 else ""))
            a.set(xlabel="TB = T / T0", ylabel=lab,
                  title=f"({A.LETTERS[ds.sizes['frequency'] * i + j]}) {title} vs load, {f:g} Hz")
            A.floor0(a, "x")
            A.floor0(a)
    A.same_limits(ax)
    A.legend(ax[0, 0], s, title=f"{plab} scaled to")
    name = {"figS3": "Fig. S3", "figS4": "Fig. S4", "figS5": "Fig. S5"}.get(ds.attrs.get("figure"), "")
    A.suptitle(fig, f"{name + ' — ' if name else ''}sensitivity to {plab} ({p}), mean ± sem", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
