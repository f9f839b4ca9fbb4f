"""What every data builder shares (xarray only, no matplotlib): reading the
simulation files, checking that they fit together (a ValueError naming the
offending files otherwise), stacking force-velocity summaries, and the
provenance of the figure dataset.

A builder reads simulation files and returns ONE dataset with exactly the
numbers drawn; every option is a JSON-able keyword with a default, or a
required option (`requires`) where only the workflow knows the value."""

from __future__ import annotations

import functools
import inspect
import json
import math
from pathlib import Path

import numpy as np
import xarray as xr

from .. import ensemble as ens
from .. import io
from .. import observables as obs

FV_STATS = ("mean", "sem", "sd", "n")
LIGHT_LOAD = ("velocity", "velocity_first_half", "velocity_second_half", "overlap_end")
AW_PER_FW = 1000.0  # 1 fW = 1000 aW
# points whose two half-window mean velocities differ by more than this
# fraction of the window's velocity, and by more than UNSTEADY_SEMS combined
# sem (so that replicate noise near stall, where v ~ 0, does not flag every
# point), are drawn hollow: a decelerating slide
UNSTEADY_FRACTION = 0.10
UNSTEADY_SEMS = 2.0
# the zero-velocity load's bound as a flag of the figure datasets (CF flag_values)
BOUND_FLAG = {"": 1, "lower": 0, "upper": -1}
BOUND_FLAG_ATTRS = {"units": "1", "flag_values": np.array(list(BOUND_FLAG.values()), np.int64),
                    "flag_meanings": "bracketed lower_bound upper_bound"}


def requires(*required):
    """Builder options that name conditions, frequencies or parameters have
    no default: only the workflow knows them.  A missing or unknown option is
    a ValueError naming it (the CLI's exit 2), not a TypeError."""
    def deco(fn):
        params = inspect.signature(fn).parameters
        figure = fn.__name__.removesuffix("_data")

        @functools.wraps(fn)
        def wrapper(paths, **options):
            unknown = sorted(k for k in options if k not in params or k == "paths")
            if unknown:
                raise ValueError(f"{figure}: unknown option(s) {', '.join(unknown)}; known: "
                                 + ", ".join(k for k in params if k != "paths"))
            missing = [k for k in required if options.get(k) is None]
            if missing:
                raise ValueError(f"{figure}: missing option(s) {', '.join(missing)} "
                                 "(pass them with --options, as the workflow does)")
            return fn(paths, **options)
        wrapper.required_options = tuple(required)
        return wrapper
    return deco


def dataset(item) -> tuple[str, xr.Dataset]:
    """A builder's input: a simulation file, or the Dataset itself (what the
    API returns); (name for messages and `inputs`, dataset)."""
    if isinstance(item, xr.Dataset):
        return item.attrs.get("condition") or "<dataset>", item
    if not isinstance(item, (str, Path)):
        raise ValueError(f"paths: an input is a file path or an xarray Dataset, got {type(item).__name__}")
    return str(item), io.read_checked(item)


def drawn(ds, figure: str) -> None:
    """A plotter's argument is the Dataset its builder made."""
    if not isinstance(ds, xr.Dataset):
        raise ValueError(f"{figure}: ds must be an xarray Dataset (the figure's data, from its builder or "
                         f"`myofiber aggregate`), got {type(ds).__name__}")


class Run:
    """One simulation file and what it says about itself."""

    def __init__(self, path, ds):
        self.path = str(path)
        self.ds = ds
        try:
            self.protocol = json.loads(ds.attrs.get("protocol", "{}"))
        except json.JSONDecodeError:
            raise ValueError(f"{self.path}: attribute 'protocol' is not JSON") from None
        self.kind = self.protocol.get("kind", "")
        self.condition = ds.attrs.get("condition", "")
        self.hash = ds.attrs.get("parameters_hash", "")
        self.recipe = json.loads(ds.attrs.get("parameter_recipe", "null") or "null")
        self.parameters = json.loads(ds.attrs.get("parameters", "{}") or "{}")
        if "frequency" in ds:
            self.frequency = float(ds["frequency"])
        elif "frequency_hz" in self.protocol:
            self.frequency = float(self.protocol["frequency_hz"])
        else:
            self.frequency = math.nan

    def param(self, name):
        if name not in self.parameters:
            raise ValueError(f"{self.path}: parameter {name!r} missing from attribute 'parameters'")
        return self.parameters[name]


def read(paths) -> list[Run]:
    if isinstance(paths, (str, Path, xr.Dataset)):
        paths = [paths]
    if not paths:
        raise ValueError("no input files")
    return [Run(*dataset(p)) for p in paths]


def names(runs) -> str:
    return ", ".join(r.path for r in runs)


def require_kind(runs, kinds, figure):
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    bad = [r for r in runs if r.kind not in kinds]
    if bad:
        raise ValueError(f"{figure}: expected {'/'.join(kinds)} files, got "
                         + ", ".join(f"{r.path} (kind {r.kind or '?'!r})" for r in bad))


def require_same(runs, key, figure, what=None):
    """All runs share `key` (an attribute of Run); else name the files."""
    vals = {}
    for r in runs:
        vals.setdefault(str(getattr(r, key)), []).append(r.path)
    if len(vals) > 1:
        detail = "; ".join(f"{k or '?'}: {', '.join(v)}" for k, v in sorted(vals.items()))
        raise ValueError(f"{figure}: inputs must share one {what or key}, got {detail}")
    return getattr(runs[0], key)


def unique_by(runs, keyfun, figure, what):
    """Map key -> run; two runs with one key is an error naming both."""
    out = {}
    for r in runs:
        k = keyfun(r)
        if k in out:
            raise ValueError(f"{figure}: two inputs for the same {what} {k}: {out[k].path} and {r.path}")
        out[k] = r
    return out


def select_frequencies(runs, frequencies, figure):
    """Keep the requested frequencies (all of them must be present)."""
    if frequencies is None:
        return runs
    want = [float(f) for f in frequencies]
    have = {r.frequency for r in runs}
    missing = [f for f in want if f not in have]
    if missing:
        raise ValueError(f"{figure}: no input at {', '.join(f'{f:g}' for f in missing)} Hz among {names(runs)}")
    extra = [r for r in runs if r.frequency not in want]
    if extra:
        raise ValueError(f"{figure}: inputs at frequencies not asked for ({frequencies} Hz): {names(extra)}")
    return runs


def freq_attrs():
    return {"units": "Hz", "long_name": "stimulation frequency"}


def fv_block(runs, names_, dim, coord, coord_attrs, extra_coords=None) -> xr.Dataset:
    """Stack the per-load summaries (X_mean/sem/sd/n, n_slipped) of F-V files
    along a new dimension `dim`; loads are the union (n = 0, NaN where
    absent).  Files with the light-load diagnostic also give the half-window
    velocities, the overlap left and the `unsteady` flag."""
    parts = []
    diag = all(f"{n}_{st}" in r.ds for r in runs for n in LIGHT_LOAD for st in ("mean", "sem"))
    for r, c in zip(runs, coord):
        d = r.ds.reset_coords(drop=True)  # scalar frequency/condition, TB: set again below
        missing = [f"{n}_{s}" for n in names_ for s in FV_STATS if f"{n}_{s}" not in d]
        if missing or "load" not in d.dims:
            raise ValueError(f"{r.path}: not a force-velocity file (missing {missing or ['load']})")
        keep = {}
        for n in names_:
            units = (d[n] if n in d else d[f"{n}_mean"]).attrs.get("units", obs.UNITS.get(n, "1"))
            for st in FV_STATS:
                keep[f"{n}_{st}"] = d[f"{n}_{st}"].astype(float).assign_attrs(
                    ens.summary_attrs(n, st, units, obs.LONG_NAMES.get(n, n)))
        keep["n_slipped"] = d["n_slipped"].astype(float)
        if diag:
            for n in LIGHT_LOAD[1:]:
                for st in ("mean", "sem"):
                    keep[f"{n}_{st}"] = d[f"{n}_{st}"].astype(float).assign_attrs(
                        ens.summary_attrs(n, st, obs.UNITS[n], obs.LONG_NAMES[n]))
                keep[f"{n}_mean"].attrs["ancillary_variables"] = f"{n}_sem"
        part = xr.Dataset(keep, coords={"load": d["load"].values})
        parts.append(part.expand_dims({dim: [c]}))
    ds = xr.concat(parts, dim=dim, join="outer", combine_attrs="override", coords="minimal")
    # counts: a load absent from a file had no replicate there
    for name in [v for v in ds.data_vars if v.endswith("_n")] + ["n_slipped"]:
        ds[name] = ds[name].fillna(0).astype(np.int32)
    ds["n_slipped"].attrs = {"units": "1", "long_name": "replicates that slipped"}
    for n in names_:
        ds[f"{n}_mean"].attrs["ancillary_variables"] = f"{n}_sd {n}_sem {n}_n"
    if diag:
        v1, v2 = ds["velocity_first_half_mean"], ds["velocity_second_half_mean"]
        if "velocity_mean" in ds:
            v = ds["velocity_mean"]
        else:
            v = xr.concat([r.ds.reset_coords(drop=True)["velocity_mean"].expand_dims({dim: [c]})
                           for r, c in zip(runs, coord)], dim=dim, join="outer").reindex_like(v1)
        se = np.sqrt(ds["velocity_first_half_sem"] ** 2 + ds["velocity_second_half_sem"] ** 2)
        gap = np.abs(v2 - v1)
        ds["unsteady"] = ((gap > UNSTEADY_FRACTION * np.abs(v)) & (gap > UNSTEADY_SEMS * se.fillna(0))).astype(np.int8)
        ds["unsteady"].attrs = dict(
            units="1", long_name="1: the mean velocities of the two halves of the analysis window differ by more "
                                 f"than {UNSTEADY_FRACTION:.0%} of the window's and by more than {UNSTEADY_SEMS:g} "
                                 "combined sem (a decelerating slide)",
            threshold=UNSTEADY_FRACTION, threshold_sem=UNSTEADY_SEMS)
    ds["load"].attrs = {"units": "pN", "long_name": "filament load (per fibre)"}
    ds[dim].attrs.update(coord_attrs)
    for k, v in (extra_coords or {}).items():
        ds = ds.assign_coords({k: v})
    return ds


def int_counts(ds) -> xr.Dataset:
    """Counts as integers again after a reindex/concat filled gaps with NaN
    (a gap had no replicate: 0)."""
    for name in [v for v in ds.data_vars if v.endswith("_n")] + ["n_slipped"]:
        if name in ds and ds[name].dtype.kind == "f":
            ds[name] = ds[name].fillna(0).astype(np.int32).assign_attrs(ds[name].attrs)
    return ds


def add_tb(ds, T0) -> xr.Dataset:
    return ds.assign_coords(TB=("load", ds["load"].values / T0,
                                {"units": "1", "long_name": "TB = T / T0", "T0_pN": T0}))


def finish(ds, runs, figure, **options):
    paths = [r.path for r in runs]
    ds.attrs.update(io.provenance(None, None, inputs=paths, figure=figure, **options))
    ds.attrs["inputs"] = json.dumps(paths)
    hashes = sorted({r.hash for r in runs if r.hash})
    reps = sorted({int(r.protocol.get("replicates", r.ds.sizes.get("replicate", 0))) for r in runs} - {0})
    ds.attrs["replicates"] = json.dumps(reps)
    ds.attrs["parameters_hash"] = hashes[0] if len(hashes) == 1 else ", ".join(hashes)
    ds.attrs["parameters_hashes"] = json.dumps({r.path: r.hash for r in runs}, sort_keys=True)
    if len(hashes) == 1:
        ds.attrs["parameters"] = runs[0].ds.attrs.get("parameters", "")
    return ds


def fv_runs(paths, figure, condition=None, frequencies=None):
    runs = read(paths)
    require_kind(runs, "isotonic", figure)
    if condition is not None:
        bad = [r for r in runs if r.condition != condition]
        if bad:
            raise ValueError(f"{figure}: expected condition {condition!r}, got "
                             + ", ".join(f"{r.path} ({r.condition or '?'!r})" for r in bad))
    require_same(runs, "condition", figure)
    require_same(runs, "hash", figure, "parameter set (parameters_hash)")
    unique_by(runs, lambda r: r.frequency, figure, "frequency (Hz)")
    return sorted(select_frequencies(runs, frequencies, figure), key=lambda r: r.frequency)


def zero_load(run) -> tuple[float, int]:
    """(zero-velocity load, bound flag) of an F-V file from its mean
    velocities (observables.zero_velocity_load / zero_velocity_bound; the
    flag is BOUND_FLAG's: 1 bracketed, 0 a lower bound, -1 an upper bound)."""
    loads, v = run.ds["load"].values, run.ds["velocity_mean"].values
    return obs.zero_velocity_load(loads, v), BOUND_FLAG[obs.zero_velocity_bound(loads, v)]


def peak_efficiency(run) -> float:
    """η_max of an F-V file from its mean curve (observables.efficiency_peak,
    the definition of the validation report)."""
    return obs.efficiency_peak(run.ds["velocity_mean"].values, run.ds["efficiency_mean"].values)["eta"]


def series_block(run, prefix, pre_ms):
    """A twitch or tetanus file's mean ± sem force from `pre_ms` before the
    stimulus, as ({variables}, {coordinate})."""
    d = run.ds
    for v in ("force_mean", "force_sem", "force"):
        if v not in d:
            raise ValueError(f"{run.path}: no {v!r} (not a twitch/tetanus file)")
    t = d["time"].values
    keep = t >= -float(pre_ms) - 1e-9
    dim = f"{prefix}_time"
    n = int(d["force"].notnull().all("time").sum())
    what = f"{prefix} force"
    mean = ens.summary_attrs(f"{prefix}_force", "mean", "pN", what)
    mean["ancillary_variables"] = f"{prefix}_force_sem {prefix}_n"
    return {
        f"{prefix}_force_mean": ((dim,), d["force_mean"].values[keep], mean),
        f"{prefix}_force_sem": ((dim,), d["force_sem"].values[keep],
                                ens.summary_attrs(f"{prefix}_force", "sem", "pN", what)),
        f"{prefix}_n": ((), np.int32(n), {"units": "1", "long_name": f"replicates of the {prefix} (no NaN in the trace)"}),
    }, {dim: (dim, t[keep], {"units": "ms", "long_name": "time from the stimulus onset"})}


def mean_sem(d, name, dim, keep=slice(None)):
    """`name`_mean and `name`_sem of a protocol file along `dim`."""
    what = d[name].attrs.get("long_name", name)
    units = d[name].attrs.get("units", "1")
    mean = ens.summary_attrs(name, "mean", units, what)
    mean["ancillary_variables"] = f"{name}_sem"
    return {f"{name}_mean": ((dim,), d[f"{name}_mean"].values[keep], mean),
            f"{name}_sem": ((dim,), d[f"{name}_sem"].values[keep], ens.summary_attrs(name, "sem", units, what))}


def study_runs(paths, kind, figure, condition, needs):
    """The runs of one protocol study: one protocol kind, analysed (`needs`
    present), one condition (the one the workflow names), one parameter set."""
    runs = read(paths)
    require_kind(runs, kind, figure)
    require_same(runs, "condition", figure)
    require_same(runs, "hash", figure, "parameter set (parameters_hash)")
    if runs[0].condition != condition:
        raise ValueError(f"{figure}: expected condition {condition!r}, got {runs[0].condition!r}")
    for r in runs:
        if needs not in r.ds:
            raise ValueError(f"{r.path}: no {needs} (not analysed as a {kind})")
    return runs
