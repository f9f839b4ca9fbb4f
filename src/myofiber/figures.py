"""Figure data (one NetCDF per figure, aggregated from the simulation files)
and figure panels (PNG/PDF).  Every figure dataset lists its inputs, so
`myofiber provenance` can walk back to the runs that made each number."""

from __future__ import annotations

import json
import math
import re
from importlib import resources
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from . import io  # noqa: E402

DEFAULT_STYLE = {"dpi": 150, "width_in": 10.0, "height_in": 7.5, "font_size": 9, "cmap": "viridis",
                 "palette": "tab10"}
# points whose two half-window mean velocities differ by more than this
# fraction of the window's velocity, and by more than UNSTEADY_SEMS combined
# sem (so that replicate noise near stall, where v ~ 0, does not flag every
# point), are drawn hollow: a decelerating slide (issue 9 §4)
UNSTEADY_FRACTION = 0.10
UNSTEADY_SEMS = 2.0


def check_style(style) -> dict:
    """`style` against schemas/style.schema.yaml, and its colormap names
    against matplotlib's; ValueError naming the key."""
    import jsonschema

    from .yamlio import loads_strict

    schema = loads_strict(resources.files("myofiber").joinpath("schemas", "style.schema.yaml").read_text())
    try:
        jsonschema.validate(style, schema)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path)
        raise ValueError(f"--style{' ' + where if where else ''}: {exc.message}") from None
    for key in ("cmap", "palette"):
        if key in style and style[key] not in matplotlib.colormaps:
            raise ValueError(f"--style {key}: unknown colormap {style[key]!r}")
    return style


def _style(style: dict | None) -> dict:
    s = dict(DEFAULT_STYLE)
    s.update(style or {})
    return s


def _colors(n: int, cmap: str):
    """n colours of an ordered quantity (a sequential colormap)."""
    cm = plt.get_cmap(cmap)
    return [cm(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def _palette(n: int, s: dict):
    """n distinct colours of a categorical quantity (frequencies, conditions):
    a qualitative palette, cycled only beyond its size."""
    cm = plt.get_cmap(s["palette"])
    cols = list(getattr(cm, "colors", []))
    if not cols or len(cols) > 20:  # not a qualitative (listed) palette: sample it
        return _colors(n, s["palette"])
    return [cols[i % len(cols)] for i in range(max(n, 1))]


def _stamp(ds) -> tuple[str, str]:
    """(parameter hashes, code commit) of a figure dataset."""
    hashes = ds.attrs.get("parameters_hash", "?") if ds is not None else "?"
    t1 = ds.attrs.get("T1_reference_hash") if ds is not None else None
    if t1 and t1 != hashes:
        hashes = f"{hashes}; T1 from {t1}"
    commit = ds.attrs.get("git_commit", "unknown") if ds is not None else "unknown"
    if ds is not None and ds.attrs.get("git_dirty") == "true":
        commit += " (dirty)"
    return str(hashes), str(commit)


def _metadata(fig, ds, fmt: str) -> dict:
    title = fig._suptitle.get_text().split("\n")[0] if fig._suptitle is not None else "myofiber figure"
    hashes, commit = _stamp(ds)
    what = f"parameters {hashes}; code {commit}"
    if fmt == "pdf":  # PDF info dictionary: only its standard keys
        return {"Title": title, "Subject": what, "Creator": f"myofiber {_version()}",
                "Keywords": f"parameters_hash={hashes} git_commit={commit}"}
    return {"Title": title, "Software": f"myofiber {_version()}", "Description": what,
            "parameters_hash": hashes, "git_commit": commit}


def _version() -> str:
    from . import __version__

    return __version__


def _footer(fig, ds, s):
    hashes, commit = _stamp(ds)
    short = commit[:12] + (" (dirty)" if commit.endswith("(dirty)") else "")
    fig.text(0.995, 0.002, f"parameters {hashes} · code {short}", ha="right", va="bottom",
             fontsize=max(s["font_size"] - 3, 5), color="0.55")


def _save(fig, outs, ds=None) -> list[Path] | Figure:
    """Save to every path in `outs` (format from the suffix), atomically,
    with the parameter hashes and the commit in the file's metadata.  No
    `outs` (None): return the Figure itself (e.g. to show in a notebook)."""
    if outs is None:
        return fig
    written = []
    paths = [Path(p) for p in ([outs] if isinstance(outs, (str, Path)) else outs)]
    io.check_outputs([("outs", p) for p in paths])  # the CLI's output rule for API calls too
    for path in paths:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = io.temp_path(path)
        fmt = path.suffix.lstrip(".").lower()
        meta = _metadata(fig, ds, fmt) if fmt in ("png", "pdf") else None
        fig.savefig(tmp, dpi=fig.dpi, bbox_inches="tight", metadata=meta)
        tmp.replace(path)
        written.append(path)
    plt.close(fig)
    return written


def _replicates_text(ds) -> str:
    n = json.loads(ds.attrs.get("replicates", "null") or "null")
    if not n:
        return ""
    n = sorted(set(n)) if isinstance(n, list) else [n]
    return f"n = {n[0]} replicates" if len(n) == 1 else f"n = {n[0]}–{n[-1]} replicates"


def _suptitle(fig, text, ds, s=None):
    """Title with the replicate count; the hashes and commit go to a footer
    and to the file metadata (`_save`), not into the title."""
    text = text.rstrip()
    n = _replicates_text(ds)
    lines = text.split("\n")
    lines[0] = f"{lines[0]}, {n}" if n else lines[0]
    fig.suptitle("\n".join(lines), fontsize=(s or _style(None))["font_size"] + 1)
    _footer(fig, ds, s or _style(None))
    _marks_key(fig, s or _style(None))


# ---- Fig. 2 ------------------------------------------------------------------
def saturated_r_active(ds: xr.Dataset, window_ms: float) -> float:
    """Fig. 2c: mean R_active over the last `window_ms` of the run."""
    t = ds["time"].values
    sel = t >= t[-1] - window_ms
    return float(ds["R_active"].values[sel].mean())


def _dataset(item) -> tuple[str, xr.Dataset]:
    """A builder's input: a simulation file, or the Dataset itself (what the
    API returns); (name for messages and `inputs`, dataset)."""
    if isinstance(item, xr.Dataset):
        return item.attrs.get("condition") or "<dataset>", item
    if not isinstance(item, (str, Path)):
        raise ValueError(f"paths: an input is a file path or an xarray Dataset, got {type(item).__name__}")
    return str(item), io.read_checked(item)


def _drawn(ds, figure: str) -> None:
    """A plotter's argument is the Dataset its builder made."""
    if not isinstance(ds, xr.Dataset):
        raise ValueError(f"{figure}: ds must be an xarray Dataset (the figure's data, from its builder or "
                         f"`myofiber aggregate`), got {type(ds).__name__}")


def fig2_data(paths: list, window_ms: float) -> xr.Dataset:
    if isinstance(paths, (str, Path, xr.Dataset)):
        paths = [paths]
    if not paths:
        raise ValueError("fig2: paths: no input files")
    paths, runs = zip(*map(_dataset, paths))
    for p, r in zip(paths, runs):  # another kind used to end in a raw KeyError
        io.check_dataset(r, p, kinds="excitation", variables=("time", "Ca_MP", "R_active", "V"))
    freqs = [json.loads(r.attrs["protocol"])["frequency_hz"] for r in runs]
    order = np.argsort(freqs)
    runs = [runs[i] for i in order]
    paths = [str(paths[i]) for i in order]
    freqs = [freqs[i] for i in order]
    time = runs[0]["time"]
    for p, r in zip(paths, runs):
        if r.sizes["time"] != time.size or not np.allclose(r["time"], time):
            raise ValueError(f"{p}: time grid differs from {paths[0]}")
    hashes = {r.attrs.get("parameters_hash") for r in runs}
    if len(hashes) != 1:
        raise ValueError(f"fig2 inputs come from different parameter sets: {sorted(map(str, hashes))}")
    runs = [r.reset_coords(drop=True) for r in runs]  # each file's scalar frequency becomes the dimension
    time = runs[0]["time"]
    stack = lambda v: np.stack([r[v].values for r in runs])
    ds = xr.Dataset(
        {
            "Ca_MP": (("frequency", "time"), stack("Ca_MP"), runs[0]["Ca_MP"].attrs),
            "R_active": (("frequency", "time"), stack("R_active"), runs[0]["R_active"].attrs),
            "V": (("frequency", "time"), stack("V"), runs[0]["V"].attrs),
            "R_active_saturated": (("frequency",), [saturated_r_active(r, window_ms) for r in runs],
                                   {"units": "1", "long_name": f"mean R_active over the last {window_ms:g} ms of the run",
                                    "cell_methods": "time: mean"}),
        },
        coords={"frequency": ("frequency", np.array(freqs), {"units": "Hz", "long_name": "stimulation frequency"}),
                "time": time},
    )
    ds.attrs.update(io.provenance(None, None, inputs=paths, figure="fig2", window_ms=window_ms))
    ds.attrs["parameters_hash"] = hashes.pop()
    ds.attrs["parameters"] = runs[0].attrs.get("parameters", "")
    return ds


def fig2(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "fig2")
    s = _style(style)
    plt.rcParams.update({"font.size": s["font_size"]})
    fig, ax = plt.subplots(2, 2, figsize=(s["width_in"], s["height_in"]), dpi=s["dpi"])
    freqs = ds["frequency"].values
    cols = _palette(len(freqs), s)
    t = ds["time"].values
    for i, f in enumerate(freqs):
        lab = f"{f:g} Hz"
        ax[0, 0].plot(t, ds["Ca_MP"].values[i], color=cols[i], lw=0.8, label=lab)
        ax[0, 1].plot(t, ds["R_active"].values[i], color=cols[i], lw=1.0, label=lab)
    ax[0, 0].set(xlabel="time (ms)", ylabel=r"$Ca_{MP}$ (µM)", title="(a) myoplasmic Ca$^{2+}$")
    ax[0, 1].set(xlabel="time (ms)", ylabel=r"$R_{active}$", title="(b) active regulatory units")
    # one colour key for (a) and (b), in (b) beside its curves, outside the data
    _legend(ax[0, 1], s, ncol=1, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="stimulation")
    ax[1, 0].plot(freqs, ds["R_active_saturated"].values, "o-", color="k")
    window = json.loads(ds.attrs.get("window_ms", "null") or "null")
    ax[1, 0].set(xlabel="stimulation frequency (Hz)", ylabel=r"$\bar R_{active}$",
                 title="(c) saturated $R_{active}$" + (f" (mean of the last {window:g} ms)" if window else ""))
    # (d) the first 100 ms of up to four trains spread over the frequencies, offset for legibility
    show = sorted({int(round(x)) for x in np.linspace(0, len(freqs) - 1, min(4, len(freqs)))})
    sel = t <= 100.0
    for k, i in enumerate(show):
        ax[1, 1].plot(t[sel], ds["V"].values[i, sel] + 150.0 * k, color=cols[i], lw=0.8)
        ax[1, 1].text(1.01, (k + 0.5) / max(len(show), 1), f"{freqs[i]:g} Hz\n(+{150 * k} mV)", color=cols[i],
                      va="center", fontsize=s["font_size"] - 1, transform=ax[1, 1].transAxes)
    ax[1, 1].set(xlabel="time (ms)", ylabel="V (mV, offset)", title="(d) T-tubule membrane potential",
                 xlim=(0, 100))
    _suptitle(fig, "Fig. 2 — excitation alone (deterministic)", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


FIGURES = {"fig2": (fig2_data, fig2)}


# =============================================================================
# Figures 3-6, S1-S6 and the paper-vs-reference audit.
#
# Builders read the simulation files written by the CLI, check that they fit
# together (ValueError naming the offending files otherwise) and return ONE
# dataset with exactly the numbers drawn.  Plotters draw from that dataset
# alone.  Every option of a builder is a JSON-able keyword with a default.
# =============================================================================
from . import ensemble as ens  # noqa: E402
import functools  # noqa: E402
import inspect  # noqa: E402
from . import observables as obs  # noqa: E402

FV_STATS = ("mean", "sem", "sd", "n")


def _requires(*required):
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
AW_PER_FW = 1000.0  # 1 fW = 1000 aW


class _Run:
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


def _read(paths) -> list[_Run]:
    if isinstance(paths, (str, Path, xr.Dataset)):
        paths = [paths]
    if not paths:
        raise ValueError("no input files")
    return [_Run(*_dataset(p)) for p in paths]


def _names(runs) -> str:
    return ", ".join(r.path for r in runs)


def _require_kind(runs, kinds, figure):
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    bad = [r for r in runs if r.kind not in kinds]
    if bad:
        raise ValueError(f"{figure}: expected {'/'.join(kinds)} files, got "
                         + ", ".join(f"{r.path} (kind {r.kind or '?'!r})" for r in bad))


def _require_same(runs, key, figure, what=None):
    """All runs share `key` (an attribute of _Run); else name the files."""
    vals = {}
    for r in runs:
        vals.setdefault(str(getattr(r, key)), []).append(r.path)
    if len(vals) > 1:
        detail = "; ".join(f"{k or '?'}: {', '.join(v)}" for k, v in sorted(vals.items()))
        raise ValueError(f"{figure}: inputs must share one {what or key}, got {detail}")
    return getattr(runs[0], key)


def _unique_by(runs, keyfun, figure, what):
    """Map key -> run; two runs with one key is an error naming both."""
    out = {}
    for r in runs:
        k = keyfun(r)
        if k in out:
            raise ValueError(f"{figure}: two inputs for the same {what} {k}: {out[k].path} and {r.path}")
        out[k] = r
    return out


def _select_frequencies(runs, frequencies, figure):
    """Keep the requested frequencies (all of them must be present)."""
    if frequencies is None:
        return runs
    want = [float(f) for f in frequencies]
    have = {r.frequency for r in runs}
    missing = [f for f in want if f not in have]
    if missing:
        raise ValueError(f"{figure}: no input at {', '.join(f'{f:g}' for f in missing)} Hz among {_names(runs)}")
    extra = [r for r in runs if r.frequency not in want]
    if extra:
        raise ValueError(f"{figure}: inputs at frequencies not asked for ({frequencies} Hz): {_names(extra)}")
    return runs


LIGHT_LOAD = ("velocity", "velocity_first_half", "velocity_second_half", "overlap_end")


def _fv_block(runs, names, dim, coord, coord_attrs, extra_coords=None) -> xr.Dataset:
    """Stack the per-load summaries (X_mean/sem/sd/n, n_slipped) of F-V files
    along a new dimension `dim`; loads are the union (n = 0, NaN where
    absent).  Files with the light-load diagnostic (issue 9 §4) also give
    the half-window velocities, the overlap left and the `unsteady` flag."""
    parts = []
    diag = all(f"{n}_{st}" in r.ds for r in runs for n in LIGHT_LOAD for st in ("mean", "sem"))
    for r, c in zip(runs, coord):
        d = r.ds.reset_coords(drop=True)  # scalar frequency/condition, TB: set again below
        missing = [f"{n}_{s}" for n in names for s in FV_STATS if f"{n}_{s}" not in d]
        if missing or "load" not in d.dims:
            raise ValueError(f"{r.path}: not a force-velocity file (missing {missing or ['load']})")
        keep = {}
        for n in names:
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
    for n in names:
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


def _int_counts(ds) -> xr.Dataset:
    """Counts as integers again after a reindex/concat filled gaps with NaN
    (a gap had no replicate: 0)."""
    for name in [v for v in ds.data_vars if v.endswith("_n")] + ["n_slipped"]:
        if name in ds and ds[name].dtype.kind == "f":
            ds[name] = ds[name].fillna(0).astype(np.int32).assign_attrs(ds[name].attrs)
    return ds


def _add_tb(ds, T0) -> xr.Dataset:
    ds = ds.assign_coords(TB=("load", ds["load"].values / T0,
                              {"units": "1", "long_name": "TB = T / T0", "T0_pN": T0}))
    return ds


def _finish(ds, runs, figure, **options):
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


def _fv_runs(paths, figure, condition=None, frequencies=None):
    runs = _read(paths)
    _require_kind(runs, "isotonic", figure)
    if condition is not None:
        bad = [r for r in runs if r.condition != condition]
        if bad:
            raise ValueError(f"{figure}: expected condition {condition!r}, got "
                             + ", ".join(f"{r.path} ({r.condition or '?'!r})" for r in bad))
    _require_same(runs, "condition", figure)
    _require_same(runs, "hash", figure, "parameter set (parameters_hash)")
    _unique_by(runs, lambda r: r.frequency, figure, "frequency (Hz)")
    runs = sorted(_select_frequencies(runs, frequencies, figure), key=lambda r: r.frequency)
    return runs


def _freq_attrs():
    return {"units": "Hz", "long_name": "stimulation frequency"}


# ---- shared drawing helpers ---------------------------------------------------
def _setup(style, nrows, ncols, height_scale=1.0):
    s = _style(style)
    plt.rcParams.update({"font.size": s["font_size"]})
    fig, ax = plt.subplots(nrows, ncols, figsize=(s["width_in"], s["height_in"] * height_scale),
                           dpi=s["dpi"], squeeze=False)
    return s, fig, ax


def _eb(ax, x, y, yerr, xerr=None, hollow=None, **kw):
    """Error-bar curve.  A point without a finite mean (every run slipped, or
    the load missing) is marked by a cross on the x axis instead of being
    dropped; points flagged in `hollow` (unsteady slide) get hollow markers."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    lost = np.isfinite(x) & ~np.isfinite(y)
    color = kw.get("color")
    if lost.any():
        ax.plot(x[lost], np.full(lost.sum(), 0.02), transform=ax.get_xaxis_transform(), ls="none", marker="x",
                ms=5, mew=1.2, color=color, clip_on=False, zorder=5)
        ax._myo_lost = True
    if not ok.any():
        return None
    ye = None if yerr is None else np.nan_to_num(np.asarray(yerr, float)[ok])
    xe = None if xerr is None else np.nan_to_num(np.asarray(xerr, float)[ok])
    kw.setdefault("capsize", 2)
    kw.setdefault("ms", 3.5)
    kw.setdefault("lw", 1.0)
    kw.setdefault("elinewidth", 0.7)
    out = ax.errorbar(x[ok], y[ok], yerr=ye, xerr=xe, **kw)
    if hollow is not None:
        h = np.asarray(hollow, bool) & ok
        if h.any() and kw.get("marker", "none") not in ("none", "", None):
            ax.plot(x[h], y[h], ls="none", marker=kw["marker"], ms=kw["ms"] + 0.6, mfc="white",
                    mec=color, mew=1.0, zorder=4)
            ax._myo_hollow = True
    return out


def _legend(ax, s, **kw):
    """Legend of the curves of this axes (one entry per label); the keys of
    the hollow and crossed marks are one line under the figure (`_marks_key`)."""
    h, l = ax.get_legend_handles_labels()
    seen, hh, ll = set(), [], []
    for a, b in zip(h, l):
        if b not in seen:
            seen.add(b)
            hh.append(a)
            ll.append(b)
    if hh:
        kw.setdefault("frameon", True)
        kw.setdefault("framealpha", 0.85)
        kw.setdefault("edgecolor", "none")
        kw.setdefault("fontsize", s["font_size"] - 1)
        ax.legend(hh, ll, **kw)


def _marks_key(fig, s):
    """One legend line under the figure for the marks any panel uses."""
    from matplotlib.lines import Line2D

    hh, ll = [], []
    if any(getattr(a, "_myo_hollow", False) for a in fig.axes):
        hh.append(Line2D([], [], ls="none", marker="o", mfc="white", mec="0.3"))
        ll.append(f"hollow marker: the two half-window velocities differ by > {UNSTEADY_FRACTION:.0%} "
                  f"(and > {UNSTEADY_SEMS:g} sem): a decelerating slide, not a steady state")
    if any(getattr(a, "_myo_lost", False) for a in fig.axes):
        hh.append(Line2D([], [], ls="none", marker="x", color="0.3"))
        ll.append("× on the axis: no finite mean at that load (every run slipped, or no run)")
    unplaced = getattr(fig, "_myo_unplaced", 0)
    if unplaced:
        hh.append(Line2D([], [], ls="none", marker="x", color="0.3"))
        ll.append(f"not drawn: {unplaced} (frequency, load) point(s) without a finite mean velocity "
                  "(every run slipped), which has no place on a velocity axis")
    if hh:
        fig.legend(hh, ll, loc="upper left", bbox_to_anchor=(0.0, 0.0), ncol=1, frameon=False,
                   fontsize=s["font_size"] - 1)


def _unsteady(ds, sel):
    return ds["unsteady"].sel(sel).values.astype(bool) if "unsteady" in ds else None


def _floor0(a, axis="y"):
    """Start the axis at 0 unless some data (error bars included) lie below
    it, in which case keep them visible and mark the zero line."""
    lo = a.dataLim.y0 if axis == "y" else a.dataLim.x0
    if lo >= 0:
        (a.set_ylim if axis == "y" else a.set_xlim)(0, None)
    else:
        (a.axhline if axis == "y" else a.axvline)(0.0, color="0.6", lw=0.6, zorder=0)


def _zero_load(run):
    """(zero-velocity load, bracketed?) of an F-V file, from its mean
    velocities; not bracketed = no load lengthens, the value is the largest
    load that still shortens (a lower bound)."""
    v = run.ds["velocity_mean"].values
    ok = np.isfinite(v)
    return obs.zero_velocity_load(run.ds["load"].values, v), bool(ok.any() and (v[ok] <= 0).any())


def _condition_text(ds) -> str:
    c = ds.attrs.get("condition")
    return f", condition {c}" if c else ""


def _v(ds, name, sel):
    return {s: ds[f"{name}_{s}"].sel(sel).values for s in ("mean", "sem")}


# ---- Fig. 3: force-velocity and energetics at each frequency --------------------
@_requires("condition")
def fig3_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    """F-V files of `condition`, one per frequency (default: whatever is given;
    e.g. frequencies=[20, 30, 40, 60, 80, 100] insists on exactly those)."""
    runs = _fv_runs(paths, "fig3", condition, frequencies)
    T0 = float(runs[0].param("T0_ref"))
    ds = _fv_block(runs, ["VB", "P_out", "P_in", "efficiency"], "frequency",
                   [r.frequency for r in runs], _freq_attrs())
    ds = _add_tb(ds, T0)
    eta = ds["efficiency_mean"]
    has = eta.notnull().any("load")
    imax = eta.fillna(-np.inf).argmax("load")
    pick = lambda v: xr.where(has, ds[v].isel(load=imax), np.nan)
    ds["efficiency_peak"] = pick("efficiency_mean").assign_attrs(
        units="1", long_name="peak of the mean efficiency over the loads",
        cell_methods="realization: mean load: maximum", ancillary_variables="efficiency_peak_sem efficiency_peak_n")
    ds["efficiency_peak_sem"] = pick("efficiency_sem").assign_attrs(
        units="1", long_name="standard error of the mean efficiency at the peak load")
    ds["efficiency_peak_n"] = xr.where(has, ds["efficiency_n"].isel(load=imax), 0).astype(np.int32).assign_attrs(
        units="1", long_name="replicates with a finite efficiency at the peak load")
    ds["load_at_peak"] = xr.where(has, ds["load"].isel(load=imax), np.nan).assign_attrs(
        units="pN", long_name="load of the peak mean efficiency")
    ds["VB_at_peak"] = pick("VB_mean").assign_attrs(units="1", long_name="VB at the peak efficiency")
    ds = ds.drop_vars([v for v in ds.coords if v not in ("frequency", "load", "TB")], errors="ignore")
    return _finish(ds, runs, "fig3", condition=condition, frequencies=frequencies)


def fig3(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "fig3")
    s, fig, axes = _setup(style, 2, 3)
    ax = axes.ravel()
    freqs = ds["frequency"].values
    cols = _palette(len(freqs), s)
    TB = ds["TB"].values
    for i, f in enumerate(freqs):
        kw = dict(color=cols[i], marker="o", label=f"{f:g} Hz")
        sel = {"frequency": f}
        hollow = _unsteady(ds, sel)
        for k, name in enumerate(("VB", "P_out", "P_in", "efficiency")):
            v = _v(ds, name, sel)
            _eb(ax[k], TB, v["mean"], v["sem"], hollow=hollow, **kw)
        e, vb = _v(ds, "efficiency", sel), _v(ds, "VB", sel)
        _eb(ax[4], vb["mean"], e["mean"], e["sem"], xerr=vb["sem"], hollow=hollow, **kw)
    ax[0].set(xlabel="TB = T / T0", ylabel="VB = v / (1000 nm/s)", title="(a) shortening velocity vs load")
    ax[1].set(xlabel="TB = T / T0", ylabel=r"$P_{out}$ (aW)", title="(b) output power vs load")
    ax[2].set(xlabel="TB = T / T0", ylabel=r"$P_{in}$ (aW)", title="(c) power consumption vs load")
    ax[3].set(xlabel="TB = T / T0", ylabel=r"efficiency $\eta$", title="(d) efficiency vs load")
    ax[4].set(xlabel="VB = v / (1000 nm/s)", ylabel=r"efficiency $\eta$", title="(e) efficiency vs velocity")
    _eb(ax[5], freqs, ds["efficiency_peak"].values, ds["efficiency_peak_sem"].values, color="k", marker="o")
    ax[5].set(xlabel="stimulation frequency (Hz)", ylabel=r"peak efficiency $\eta_{max}$",
              title="(f) peak efficiency vs frequency")
    for a in ax[:5]:
        _floor0(a, "x")
    for a in ax:
        _floor0(a)
    _legend(ax[0], s, title="stimulation", loc="upper right")
    T0 = ds["TB"].attrs.get("T0_pN")
    _suptitle(fig, f"Fig. 3 — single fibre{_condition_text(ds)}, mean ± sem"
                   + (f" (T0 = {float(T0):g} pN)" if T0 is not None else ""), ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- Fig. 4 / Fig. 6: motor units ---------------------------------------------
def motor_unit_data(paths: list[str], figure: str, condition: str, frequencies, sizes,
                    reference_condition: str, reference_frequency: float,
                    reference_fibres: int = 100) -> xr.Dataset:
    """Motor units of `sizes` fibres from F-V files of `condition` at
    `frequencies`.  T1 = reference_fibres x the zero-velocity load of one
    fibre of `reference_condition` at `reference_frequency` (the baseline
    file of the condition itself for Fig. 4; for Fig. 6 the file of the
    condition without added Pi, given beside the curves)."""
    runs = _read(paths)
    _require_kind(runs, "isotonic", figure)
    sizes = [int(n) for n in sizes]
    if not sizes or any(n < 1 for n in sizes) or len(set(sizes)) != len(sizes):
        raise ValueError(f"{figure}: sizes must be distinct positive fibre counts, got {sizes}")
    frequencies = [float(f) for f in frequencies]
    ref = [r for r in runs if r.condition == reference_condition and r.frequency == float(reference_frequency)]
    if len(ref) != 1:
        raise ValueError(f"{figure}: need exactly one {reference_condition!r} file at {reference_frequency:g} Hz "
                         f"to define T1, found {len(ref)}: {_names(ref) or 'none'} among {_names(runs)}")
    ref = ref[0]
    curves = [r for r in runs if r.condition == condition]
    other = [r for r in runs if r.condition != condition and r is not ref]
    if other:
        raise ValueError(f"{figure}: inputs of neither condition {condition!r} nor the T1 reference: "
                         + ", ".join(f"{r.path} ({r.condition or '?'!r}, {r.frequency:g} Hz)" for r in other))
    _require_same(curves, "hash", figure, f"parameter set within condition {condition!r}")
    _unique_by(curves, lambda r: r.frequency, figure, "frequency (Hz)")
    curves = sorted(_select_frequencies(curves, frequencies, figure), key=lambda r: r.frequency)
    T1_fibre, bracketed = _zero_load(ref)
    if not math.isfinite(T1_fibre):
        raise ValueError(f"{figure}: {ref.path} has no finite mean velocity: T1 undefined")
    T1 = reference_fibres * T1_fibre
    ds = _fv_block(curves, ["VB", "P_in", "efficiency"], "frequency", [r.frequency for r in curves],
                   _freq_attrs())
    size = xr.DataArray(np.array(sizes), dims="size", attrs={"units": "1", "long_name": "fibres per motor unit"})
    ds = ds.assign_coords(size=size)
    ds["mu_load"] = (ds["size"] * ds["load"]).assign_attrs(units="pN", long_name="motor-unit load = fibres x fibre load")
    ds["TD"] = (ds["mu_load"] / T1).assign_attrs(units="1", long_name="TD = motor-unit load / T1")
    for st in ("mean", "sem", "sd"):
        ds[f"P_in_mu_{st}"] = (ds["size"] * ds[f"P_in_{st}"] / AW_PER_FW).assign_attrs(
            ens.summary_attrs("P_in_mu", st, "fW", "motor-unit power consumption (fibres x fibre P_in)"))
    ds = ds.drop_vars(["P_in_mean", "P_in_sem", "P_in_sd"]).rename({"P_in_n": "P_in_mu_n"})
    ds["P_in_mu_n"].attrs = ens.summary_attrs("P_in_mu", "n", "1", "fibre power consumption")
    ds["T1"] = ((), T1, {"units": "pN", "long_name": f"T1 = {reference_fibres} x zero-velocity load of one "
                         f"{reference_condition} fibre at {reference_frequency:g} Hz", "source_file": ref.path,
                         "reference_fibres": int(reference_fibres), "reference_frequency_hz": float(reference_frequency),
                         "bracketed": int(bracketed)})
    zl = [_zero_load(r) for r in curves]
    ds["fibre_zero_velocity_load"] = (("frequency",), [z[0] for z in zl],
                                      {"units": "pN", "long_name": "zero-velocity load of one fibre (docs/model/observables.md)"})
    ds["fibre_zero_velocity_load_bracketed"] = (("frequency",), [int(z[1]) for z in zl],
                                                {"units": "1", "long_name": "1: a load lengthened (interpolated); "
                                                 "0: lower bound (largest load that still shortens)"})
    ds["mu_isometric_load_T1"] = (ds["size"] * ds["fibre_zero_velocity_load"] / T1).assign_attrs(
        units="1", long_name="motor-unit zero-velocity load / T1")
    ds.attrs["T1_reference_condition"] = reference_condition
    ds.attrs["T1_reference_hash"] = ref.hash
    ds.attrs["condition"] = condition
    out = _finish(ds, curves + ([ref] if ref not in curves else []), figure, condition=condition,
                  frequencies=frequencies, sizes=sizes, reference_condition=reference_condition,
                  reference_frequency=reference_frequency, reference_fibres=reference_fibres)
    out.attrs["parameters_hash"] = curves[0].hash
    return out


@_requires("sizes", "frequencies", "condition", "reference_frequency")
def fig4_data(paths: list[str], sizes=None, frequencies=None, condition: str | None = None,
              reference_frequency: float | None = None, reference_fibres: int = 100) -> xr.Dataset:
    # T1 is the condition's own fibre at reference_frequency
    return motor_unit_data(paths, "fig4", condition, frequencies, sizes, condition, reference_frequency,
                           reference_fibres)


@_requires("sizes", "frequencies", "condition", "reference_condition", "reference_frequency")
def fig6_data(paths: list[str], sizes=None, frequencies=None, condition: str | None = None,
              reference_condition: str | None = None, reference_frequency: float | None = None,
              reference_fibres: int = 100) -> xr.Dataset:
    return motor_unit_data(paths, "fig6", condition, frequencies, sizes, reference_condition,
                           reference_frequency, reference_fibres)


def motor_unit_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "motor_unit_plot")
    s, fig, ax = _setup(style, 3, max(1, ds.sizes["frequency"]), 1.25)
    sizes = ds["size"].values
    cols = _colors(len(sizes), s["cmap"])  # sizes are ordered: a sequential map
    nf = ds.sizes["frequency"]
    letters = "abcdefghijklmnopqrstuvwxyz"
    figure = ds.attrs.get("figure", "")
    for j, f in enumerate(ds["frequency"].values):
        hollow = _unsteady(ds, {"frequency": f})
        for i, n in enumerate(sizes):
            TD = ds["TD"].sel(size=n).values
            kw = dict(color=cols[i], marker="o", label=f"{n} fibres")
            v = _v(ds, "VB", {"frequency": f})
            _eb(ax[0, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
            v = _v(ds, "P_in_mu", {"frequency": f, "size": n})
            _eb(ax[1, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
            v = _v(ds, "efficiency", {"frequency": f})
            _eb(ax[2, j], TD, v["mean"], v["sem"], hollow=hollow, **kw)
    titles = (("VB = v / (1000 nm/s)", "shortening velocity"),
              ("motor-unit $P_{in}$ (fW)", "power consumption"),
              (r"efficiency $\eta$", "efficiency"))
    for i, (lab, title) in enumerate(titles):
        for j, f in enumerate(ds["frequency"].values):
            ax[i, j].set(xlabel="TD = motor-unit load / T1", ylabel=lab,
                         title=f"({letters[i * nf + j]}) {title} vs motor-unit load, {f:g} Hz")
            _floor0(ax[i, j], "x")
            _floor0(ax[i, j])
    # same axes at every frequency, so the frequencies compare by eye
    for i in range(3):
        lo = min(a.get_ylim()[0] for a in ax[i])
        hi = max(a.get_ylim()[1] for a in ax[i])
        xlo = min(a.get_xlim()[0] for a in ax[i])
        xhi = max(a.get_xlim()[1] for a in ax[i])
        for a in ax[i]:
            a.set_ylim(lo, hi)
            a.set_xlim(xlo, xhi)
    _legend(ax[0, 0], s, title="motor-unit size")
    T1 = float(ds["T1"])
    nref = int(ds["T1"].attrs["reference_fibres"])
    fref = float(ds["T1"].attrs["reference_frequency_hz"])
    ref = ds.attrs.get("T1_reference_condition", "?")
    bound = "" if int(ds["T1"].attrs.get("bracketed", 1)) else " (lower bound: no load lengthened)"
    name = {"fig4": "Fig. 4", "fig6": "Fig. 6"}.get(figure, figure)
    _suptitle(fig, f"{name} — motor units{_condition_text(ds)}, mean ± sem of the fibre\n"
                   f"T1 = {nref} × zero-velocity load of one {ref} fibre at {fref:g} Hz = {nref} × {T1 / nref:.1f} pN"
                   f"{bound}", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- Fig. 5: power-stroke features vs velocity --------------------------------
@_requires("condition")
def fig5_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    runs = _fv_runs(paths, "fig5", condition, frequencies)
    ds = _fv_block(runs, ["velocity", "R_f", "d_mean", "f_mean"], "frequency",
                   [r.frequency for r in runs], _freq_attrs())
    ds.attrs["Ls_nm"] = float(runs[0].parameters.get("Ls", math.nan))
    return _finish(ds, runs, "fig5", condition=condition, frequencies=frequencies)


def fig5(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "fig5")
    s, fig, axes = _setup(style, 1, 3, 0.5)
    ax = axes[0]
    freqs = ds["frequency"].values
    cols = _palette(len(freqs), s)
    lost = 0
    for i, f in enumerate(freqs):
        sel = {"frequency": f}
        v = _v(ds, "velocity", sel)
        hollow = _unsteady(ds, sel)
        lost += int((~np.isfinite(v["mean"])).sum())
        for k, name in enumerate(("R_f", "d_mean", "f_mean")):
            y = _v(ds, name, sel)
            _eb(ax[k], v["mean"], y["mean"], y["sem"], xerr=v["sem"], hollow=hollow, color=cols[i], marker="o",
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
        _floor0(a, "x")
    _floor0(ax[1])
    if Ls:
        ax[1].set_ylim(top=max(ax[1].get_ylim()[1], Ls * 1.08))
    fig._myo_unplaced = lost  # no velocity, no place on these axes: said under the figure (_marks_key)
    _legend(ax[2], s, title="stimulation")
    _suptitle(fig, f"Fig. 5 — power-stroke features{_condition_text(ds)}, mean ± sem", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- Fig. S1: twitch and tetanus ------------------------------------------------
def _series_block(run, prefix, pre_ms):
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


def figS1_data(paths: list[str], pre_ms: float = 50.0) -> xr.Dataset:
    """One twitch and one tetanus file of the same parameter set; traces from
    `pre_ms` before the stimulus (docs/model/protocols.md), with the timing metrics."""
    runs = _read(paths)
    _require_kind(runs, ("twitch", "tetanus"), "figS1")
    by = _unique_by(runs, lambda r: r.kind, "figS1", "protocol")
    if set(by) != {"twitch", "tetanus"}:
        raise ValueError(f"figS1: need one twitch and one tetanus file, got {sorted(by)} ({_names(runs)})")
    _require_same(runs, "hash", "figS1", "parameter set (parameters_hash)")
    tw, te = by["twitch"], by["tetanus"]
    data, coords = {}, {}
    for prefix, r in (("twitch", tw), ("tetanus", te)):
        d, c = _series_block(r, prefix, pre_ms)
        data.update(d)
        coords.update(c)
    m = obs.twitch_metrics(tw.ds["time"].values, tw.ds["force_mean"].values, baseline_ms=50.0)
    for k, v in m.items():
        data[f"twitch_{k}"] = ((), v, {"units": obs.UNITS.get(k, "ms"),
                                       "long_name": f"twitch {k.replace('_', ' ')} of the mean trace"})
    t_off = te.protocol.get("t_off_ms", math.nan)
    t_off = float(t_off) if t_off not in ("inf", None) else math.inf
    spikes = np.asarray(te.protocol.get("stimulus_spikes_ms", [0.0]), float)
    data["tetanus_relaxation_half_time"] = ((), obs.relaxation_half_time(te.ds["time"].values,
                                                                        te.ds["force_mean"].values, t_off),
                                            {"units": "ms", "long_name": "time from the end of the train "
                                             "to half the force at that moment (mean trace)"})
    data["tetanus_t_off"] = ((), t_off, {"units": "ms", "long_name": "end of the stimulus train"})
    data["tetanus_train_frequency"] = ((), 1000.0 / float(np.median(np.diff(spikes))) if spikes.size > 1 else math.nan,
                                       {"units": "Hz", "long_name": "frequency of the tetanus train"})
    data["twitch_spike"] = ((), float(json.loads(tw.ds.attrs["protocol"]).get("stimulus_spikes_ms", [0.0])[0]),
                            {"units": "ms", "long_name": "stimulus (spike onset)"})
    ds = xr.Dataset(data, coords=coords)
    cond = {"condition": tw.condition} if tw.condition else {}
    return _finish(ds, runs, "figS1", pre_ms=pre_ms, **cond)


def figS1(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "figS1")
    s, fig, axes = _setup(style, 1, 2, 0.55)
    ax = axes[0]
    for a, p in zip(ax, ("twitch", "tetanus")):
        t = ds[f"{p}_time"].values
        m, e = ds[f"{p}_force_mean"].values, ds[f"{p}_force_sem"].values
        a.fill_between(t, m - e, m + e, color="C0", alpha=0.3, lw=0, label="± sem")
        a.plot(t, m, color="C0", lw=1.0, label=f"mean of {int(ds[f'{p}_n'])} replicates")
        a.set(xlabel="time from the stimulus onset (ms)", ylabel="force (pN)", xlim=(t[0], t[-1]))
    t0 = float(ds["twitch_spike"])
    ax[0].axvline(t0, color="crimson", lw=0.9, ls="--", label="stimulus (one action potential)")
    ax[0].set_title("(a) single twitch")
    fmt = lambda v: f"{float(v):.1f} ms" if math.isfinite(float(v)) else "not reached"
    txt = (f"time to peak {fmt(ds['twitch_time_to_peak'])}\nt50 {fmt(ds['twitch_t50'])}\n"
           f"back within 5%: {fmt(ds['twitch_return_time'])}\n(of the mean trace)")
    box = dict(boxstyle="round", fc="white", ec="0.8", alpha=0.9)
    ax[0].text(0.03, 0.04, txt, transform=ax[0].transAxes, ha="left", va="bottom", fontsize=s["font_size"] - 1,
               bbox=box)
    toff = float(ds["tetanus_t_off"])
    fr = float(ds["tetanus_train_frequency"])
    ax[1].axvspan(0.0, toff, color="crimson", alpha=0.12, lw=0, label=f"{fr:g} Hz train")
    ax[1].set_title("(b) tetanus")
    rh = float(ds["tetanus_relaxation_half_time"])
    rh = f"{rh:.1f} ms" if math.isfinite(rh) else "not reached in the record"
    ax[1].text(0.03, 0.04, f"relaxation half-time (mean trace)\n{rh}",
               transform=ax[1].transAxes, ha="left", va="bottom", fontsize=s["font_size"] - 1, bbox=box)
    for a in ax:
        a.set_ylim(bottom=min(0.0, a.get_ylim()[0]))
        _legend(a, s, loc="lower right")
    _suptitle(fig, f"Fig. S1 — isometric force{_condition_text(ds)}, mean ± sem", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- Fig. S2: error bars at 40 and 100 Hz ----------------------------------------
@_requires("frequencies", "condition")
def figS2_data(paths: list[str], frequencies=None, condition: str | None = None) -> xr.Dataset:
    runs = _fv_runs(paths, "figS2", condition, frequencies)
    ds = _fv_block(runs, ["VB", "efficiency"], "frequency", [r.frequency for r in runs], _freq_attrs())
    ds = _add_tb(ds, float(runs[0].param("T0_ref")))
    return _finish(ds, runs, "figS2", condition=condition, frequencies=list(frequencies))


def figS2(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "figS2")
    s, fig, axes = _setup(style, 1, 2, 0.6)
    ax = axes[0]
    freqs = ds["frequency"].values
    cols = _palette(len(freqs), s)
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
            _eb(a, x, m, sd, color=cols[i], marker="none", ls="none", capsize=4, elinewidth=0.8, alpha=0.6,
                label=f"{f:g} Hz: ± sd")
            _eb(a, x, m, se, color=cols[i], marker="o", capsize=2, elinewidth=1.6, label=f"{f:g} Hz: mean ± sem",
                hollow=_unsteady(ds, sel))
            for xi, yi, ni, si in zip(x, m, n, sl):
                if np.isfinite(yi):
                    a.annotate(f"{int(ni)}" + (f"/{int(si)}s" if si else ""), (xi, yi), xytext=(3, 3),
                               textcoords="offset points", fontsize=s["font_size"] - 2, color=cols[i])
        a.set_xlabel("TB = T / T0")
        _floor0(a, "x")
        _floor0(a)
        _legend(a, s, loc="best")
    ax[0].set(ylabel="VB = v / (1000 nm/s)", title="(a) error bars of the shortening velocity")
    ax[1].set(ylabel=r"efficiency $\eta$", title="(b) error bars of the energy efficiency")
    _suptitle(fig, f"Fig. S2 — replicate spread{_condition_text(ds)}: ± sd (wide light caps) and ± sem "
                   "(narrow dark caps)\nnumbers beside the points: n replicates per load "
                   "('/k s': k slipped runs, excluded)", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- Figs. S3-S5: parameter sensitivity ------------------------------------------
_OVERRIDE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(\*?=)\s*(.+?)\s*$")


def recipe_scale(recipe: dict | None, parameter: str, path: str = "?") -> tuple[float, dict]:
    """(scale of `parameter`, the recipe without it) from a parameter recipe:
    the product of its `parameter*=factor` overrides, 1.0 if there is none.
    An absolute `parameter=value` override is not a scale: ValueError."""
    if not isinstance(recipe, dict):
        raise ValueError(f"{path}: no parameter_recipe attribute (cannot tell the scale of {parameter!r})")
    scale, rest = 1.0, []
    for text in recipe.get("overrides", []):
        m = _OVERRIDE.match(str(text))
        if m and m.group(1) == parameter:
            if m.group(2) != "*=":
                raise ValueError(f"{path}: override {text!r} sets {parameter} absolutely, not as a scale")
            scale *= float(m.group(3))
        else:
            rest.append(text)
    return scale, {"set": recipe.get("set"), "overlays": list(recipe.get("overlays", [])), "overrides": rest}


def sensitivity_data(paths: list[str], parameter: str, frequencies, figure: str | None = None) -> xr.Dataset:
    """F-V files at `frequencies`, the conditions differing only in a scaling
    of `parameter` (read from each file's parameter_recipe; baseline = 1)."""
    figure = figure or f"sensitivity[{parameter}]"
    runs = _read(paths)
    _require_kind(runs, "isotonic", figure)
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
        raise ValueError(f"{figure}: inputs at frequencies not asked for ({frequencies} Hz): {_names(extra)}")
    # a scale must give one parameter value (cross-check the recipe with the value)
    for sc in set(scales.values()):
        vals = {float(r.param(parameter)) for r in runs if scales[r.path] == sc}
        if len(vals) > 1:
            raise ValueError(f"{figure}: scale {sc:g} of {parameter} gives different values {sorted(vals)}")
    _unique_by(runs, lambda r: (scales[r.path], r.frequency), figure, "(scale, frequency)")
    svals = sorted(set(scales.values()))
    parts = []
    for f in want:
        at = [r for r in runs if r.frequency == f]
        if not at:
            raise ValueError(f"{figure}: no input at {f:g} Hz among {_names(runs)}")
        at = sorted(at, key=lambda r: scales[r.path])
        block = _fv_block(at, ["VB", "P_in", "efficiency"], "scale", [scales[r.path] for r in at],
                          {"units": "1", "long_name": f"scale of {parameter} (1 = baseline)"})
        parts.append(block.reindex(scale=svals).expand_dims(frequency=[f]))
    ds = xr.concat(parts, dim="frequency", join="outer")
    ds["frequency"].attrs = _freq_attrs()
    ds = _add_tb(ds, float(runs[0].param("T0_ref")))
    values = {sc: float(next(r.param(parameter) for r in runs if scales[r.path] == sc)) for sc in svals}
    ds = _int_counts(ds)
    ds[f"{parameter}_value"] = (("scale",), [values[sc] for sc in svals],
                                {"long_name": f"resolved value of {parameter}",
                                 "units": _param_unit(parameter)})
    ds["hash"] = (("scale", "frequency"), [[next((r.hash for r in runs if scales[r.path] == sc and r.frequency == f),
                                                  "") for f in want] for sc in svals],
                  {"long_name": "parameters_hash of the input file"})
    ds.attrs["parameter"] = parameter
    out = _finish(ds, runs, figure, parameter=parameter, frequencies=list(frequencies))
    out.attrs["parameters_hash"] = ", ".join(f"×{sc:g}: {h}" for sc, h in
                                             sorted({(scales[r.path], r.hash) for r in runs}))
    out.attrs["builder"] = "sensitivity"  # drawn by `myofiber figure sensitivity` under any figure name
    return out


def _param_unit(name: str) -> str:
    """UDUNITS spelling of a parameter's unit (from the parameter spec)."""
    from .params import load_spec

    spec = load_spec().get(name)
    return io.udunits(spec.unit) if spec is not None else "1"


PARAMETER_LABELS = {"gamma": r"$\gamma$", "kmR": r"$k_{-R}$", "ka": r"$k_a$"}


def sensitivity_plot(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "sensitivity_plot")
    s, fig, ax = _setup(style, 3, max(1, ds.sizes["frequency"]), 1.25)
    p = ds.attrs.get("parameter", "?")
    plab = PARAMETER_LABELS.get(p, p)
    scales = ds["scale"].values
    cm = plt.get_cmap("coolwarm")
    lo, hi = float(np.min(scales)), float(np.max(scales))
    col = lambda sc: "k" if sc == 1.0 else cm(0.5 if hi == lo else 0.05 + 0.9 * (sc - lo) / (hi - lo))
    TB = ds["TB"].values
    letters = "abcdefghijklmnopqrstuvwxyz"
    rows = (("VB", "VB = v / (1000 nm/s)", "shortening velocity"),
            ("P_in", r"$P_{in}$ (aW)", "power consumption"),
            ("efficiency", r"efficiency $\eta$", "efficiency"))
    for j, f in enumerate(ds["frequency"].values):
        for i, (name, lab, title) in enumerate(rows):
            a = ax[i, j]
            for sc in scales:
                v = _v(ds, name, {"frequency": f, "scale": sc})
                _eb(a, TB, v["mean"], v["sem"], color=col(sc), marker="o", hollow=_unsteady(ds, {"frequency": f,
                                                                                                "scale": sc}),
                    lw=1.8 if sc == 1.0 else 1.0, label=f"{sc * 100:g}%" + (" (unscaled)" if sc == 1.0 else ""))
            a.set(xlabel="TB = T / T0", ylabel=lab,
                  title=f"({letters[ds.sizes['frequency'] * i + j]}) {title} vs load, {f:g} Hz")
            _floor0(a, "x")
            _floor0(a)
    for i in range(3):
        lo = min(a.get_ylim()[0] for a in ax[i])
        top = max(a.get_ylim()[1] for a in ax[i])
        for a in ax[i]:
            a.set_ylim(lo, top)
    _legend(ax[0, 0], s, title=f"{plab} scaled to")
    name = {"figS3": "Fig. S3", "figS4": "Fig. S4", "figS5": "Fig. S5"}.get(ds.attrs.get("figure"), "")
    _suptitle(fig, f"{name + ' — ' if name else ''}sensitivity to {plab} ({p}), mean ± sem", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


@_requires("parameter", "frequencies")
def figS3_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS3")


@_requires("parameter", "frequencies")
def figS4_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS4")


@_requires("parameter", "frequencies")
def figS5_data(paths, parameter=None, frequencies=None):
    return sensitivity_data(paths, parameter, frequencies, "figS5")


# ---- Fig. S6: Ca precipitation at 20 mM Pi, 100 Hz ---------------------------------
def _param_diff(a: _Run, b: _Run, ignore=()) -> list[str]:
    keys = set(a.parameters) | set(b.parameters)
    return sorted(k for k in keys if k not in ignore and a.parameters.get(k) != b.parameters.get(k))


@_requires("frequency", "parameter")
def figS6_data(paths: list[str], frequency: float | None = None, parameter: str | None = None) -> xr.Dataset:
    """F-V files (isotonic) and excitation files at `frequency`, one of each
    per value of `parameter` (c_avail: 1 = no precipitation, 0.71 = 29% less
    Ca2+ seen by troponin); otherwise identical parameters."""
    runs = _read(paths)
    _require_kind(runs, ("isotonic", "excitation"), "figS6")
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
    fv_by = _unique_by(fv, lambda r: float(r.param(parameter)), "figS6", f"isotonic {parameter}")
    ex_by = _unique_by(ex, lambda r: float(r.param(parameter)), "figS6", f"excitation {parameter}")
    if set(fv_by) != set(ex_by) or len(fv_by) < 2:
        raise ValueError(f"figS6: need an isotonic and an excitation file for each of >= 2 values of {parameter}; "
                         f"isotonic: {sorted(fv_by)}, excitation: {sorted(ex_by)} ({_names(runs)})")
    vals = sorted(fv_by, reverse=True)  # 1.0 (standard) first
    time = ex_by[vals[0]].ds["time"]
    for v in vals[1:]:
        t = ex_by[v].ds["time"]
        if t.size != time.size or not np.allclose(t, time):
            raise ValueError(f"figS6: time grid of {ex_by[v].path} differs from {ex_by[vals[0]].path}")
    ds = _fv_block([fv_by[v] for v in vals], ["VB", "P_in", "efficiency"], parameter, vals,
                   {"units": "1", "long_name": "fraction of [Ca]_BMP seen by troponin"})
    ds = _add_tb(ds, float(fv[0].param("T0_ref")))
    ds = ds.assign_coords(time=("time", time.values, {"units": "ms", "long_name": "time from stimulation onset"}))
    ds["R_active"] = ((parameter, "time"), np.stack([ex_by[v].ds["R_active"].values for v in vals]),
                      {"units": "1", "long_name": "fraction of active regulatory units (excitation alone)"})
    ds["condition"] = ((parameter,), [fv_by[v].condition for v in vals],
                       {"long_name": "pipeline condition of the isotonic input"})
    ds.attrs["parameter"] = parameter
    ds.attrs["frequency_hz"] = float(frequency)
    ds.attrs["Pi_mM"] = float(fv[0].parameters.get("Pi", math.nan))
    out = _finish(ds, runs, "figS6", frequency=frequency, parameter=parameter)
    out.attrs["parameters_hash"] = ", ".join(f"{parameter}={v:g}: {fv_by[v].hash}" for v in vals)
    return out


def figS6(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "figS6")
    s, fig, axes = _setup(style, 2, 2)
    ax = axes.ravel()
    p = ds.attrs["parameter"]
    vals = ds[p].values
    cols = ["k"] + _palette(max(len(vals) - 1, 1), s)
    lab = lambda v: (f"standard Ca$^{{2+}}$ ({p} = {v:g})" if v == 1.0
                     else f"reduced Ca$^{{2+}}$ ({p} = {v:g}, −{(1 - v) * 100:.0f}%)")
    TB = ds["TB"].values
    for i, v in enumerate(vals):
        c = cols[i % len(cols)]
        ax[0].plot(ds["time"].values, ds["R_active"].sel({p: v}).values, color=c, lw=1.0, label=lab(v))
        for k, name in enumerate(("VB", "P_in", "efficiency"), start=1):
            m = _v(ds, name, {p: v})
            _eb(ax[k], TB, m["mean"], m["sem"], color=c, marker="o", label=lab(v), hollow=_unsteady(ds, {p: v}))
    f = ds.attrs["frequency_hz"]
    ax[0].set(xlabel="time from stimulation onset (ms)", ylabel=r"$R_{active}$",
              title=f"(a) $R_{{active}}$ (excitation alone), {float(f):g} Hz", ylim=(0, None))
    ax[1].set(xlabel="TB = T / T0", ylabel="VB = v / (1000 nm/s)", title="(b) shortening velocity vs load")
    ax[2].set(xlabel="TB = T / T0", ylabel=r"$P_{in}$ (aW)", title="(c) power consumption vs load")
    ax[3].set(xlabel="TB = T / T0", ylabel=r"efficiency $\eta$", title="(d) efficiency vs load")
    for a in ax[1:]:
        _floor0(a, "x")
        _floor0(a)
    ax[0].set_ylim(bottom=0)
    _legend(ax[0], s, loc="lower right")
    _suptitle(fig, f"Fig. S6 — Ca precipitation at [Pi] = {float(ds.attrs['Pi_mM']):g} mM, "
                   f"{float(f):g} Hz, mean ± sem", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


# ---- audit: paper vs reference ----------------------------------------------------
@_requires("conditions", "frequencies")
def audit_data(paths: list[str], conditions=None, frequencies=None, pre_ms: float = 50.0) -> xr.Dataset:
    """F-V files of each condition at each frequency, and one twitch file per
    condition (in the workflow: the paper set, then the authors' program)."""
    runs = _read(paths)
    _require_kind(runs, ("isotonic", "twitch"), "audit")
    conditions = list(conditions)
    stray = [r for r in runs if r.condition not in conditions]
    if stray:
        raise ValueError(f"audit: inputs of conditions other than {conditions}: "
                         + ", ".join(f"{r.path} ({r.condition or '?'!r})" for r in stray))
    want = [float(f) for f in frequencies]
    fv_parts, tw_parts, metrics = [], [], []
    for c in conditions:
        at = [r for r in runs if r.condition == c]
        _require_same(at, "hash", "audit", f"parameter set within condition {c!r}")
        fv = [r for r in at if r.kind == "isotonic"]
        tw = [r for r in at if r.kind == "twitch"]
        if len(tw) != 1:
            raise ValueError(f"audit: need one twitch file of {c!r}, got {len(tw)}: {_names(tw) or 'none'}")
        _unique_by(fv, lambda r: r.frequency, "audit", f"{c} frequency (Hz)")
        fv = sorted(_select_frequencies(fv, want, "audit"), key=lambda r: r.frequency)
        fv_parts.append(_fv_block(fv, ["VB", "efficiency"], "frequency", [r.frequency for r in fv],
                                  _freq_attrs()).expand_dims(condition=[c]))
        d, coords = _series_block(tw[0], "twitch", pre_ms)
        tw_parts.append(xr.Dataset(d, coords=coords).expand_dims(condition=[c]))
        m = obs.twitch_metrics(tw[0].ds["time"].values, tw[0].ds["force_mean"].values)
        zl = [_zero_load(r) for r in fv]
        metrics.append((m, zl, at[0].hash, at[0].recipe))
    T0s = {float(r.param("T0_ref")) for r in runs if r.kind == "isotonic"}
    if len(T0s) != 1:
        raise ValueError(f"audit: conditions use different T0_ref {sorted(T0s)}: TB would not compare")
    ds = xr.merge([xr.concat(fv_parts, dim="condition", join="outer"),
                   xr.concat(tw_parts, dim="condition", join="outer")], combine_attrs="override")
    ds.attrs = {}  # the variables keep their CF attributes; the globals are the audit's own (_finish)
    ds = _add_tb(ds, T0s.pop())
    ds = _int_counts(ds)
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
                                          {"units": "1", "long_name": "1: interpolated; 0: lower bound"})
    eta = ds["efficiency_mean"]
    ds["efficiency_peak"] = eta.max("load", skipna=True).assign_attrs(
        units="1", long_name="peak of the mean efficiency over the loads", cell_methods="realization: mean load: maximum")
    out = _finish(ds, runs, "audit", conditions=conditions, frequencies=list(frequencies), pre_ms=pre_ms)
    out.attrs["parameters_hash"] = ", ".join(f"{c}: {m[2]}" for c, m in zip(conditions, metrics))
    return out


def audit(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    _drawn(ds, "audit")
    s, fig, axes = _setup(style, 2, 2)
    ax = axes.ravel()
    conds = list(ds["condition"].values)
    freqs = ds["frequency"].values
    ccol = dict(zip(conds, _palette(len(conds), s)))
    marks = ["o", "s", "^", "D"]
    styles = ["-", "--", ":", "-."]
    TB = ds["TB"].values
    for c in conds:
        for j, f in enumerate(freqs):
            kw = dict(color=ccol[c], marker=marks[j % 4], ls=styles[j % 4], label=f"{c}, {f:g} Hz")
            for a, name in ((ax[0], "VB"), (ax[1], "efficiency")):
                m = _v(ds, name, {"condition": c, "frequency": f})
                _eb(a, TB, m["mean"], m["sem"], hollow=_unsteady(ds, {"condition": c, "frequency": f}), **kw)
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
        _floor0(a, "x")
        _floor0(a)
    for a in ax[:3]:
        _legend(a, s)
    # (d) the numbers side by side
    rows = [["", *conds]]
    for k, lab in (("time_to_peak", "twitch time to peak (ms)"), ("t50", "twitch t50 (ms)"),
                   ("return_time", "twitch back within 5% (ms)")):
        rows.append([lab, *[_num(v, ".1f") for v in ds[f"twitch_{k}"].values]])
    for f in freqs:
        zl = ds["zero_velocity_load"].sel(frequency=f).values
        br = ds["zero_velocity_load_bracketed"].sel(frequency=f).values
        rows.append([f"zero-velocity load, {f:g} Hz (pN)",
                     *[("" if b or not math.isfinite(float(v)) else "≥ ") + _num(v, ".0f") for v, b in zip(zl, br)]])
        rows.append([f"peak efficiency, {f:g} Hz",
                     *[_num(v, ".3f") for v in ds["efficiency_peak"].sel(frequency=f).values]])
    ax[3].axis("off")
    w = 0.52
    tab = ax[3].table(cellText=rows[1:], colLabels=rows[0], cellLoc="center", bbox=[0.0, 0.05, 1.0, 0.85],
                      colWidths=[w] + [(1 - w) / len(conds)] * len(conds))
    tab.auto_set_font_size(False)
    tab.set_fontsize(s["font_size"] - 1)
    ax[3].set_title("(d) summary (means; ≥: no load lengthened; —: not reached / no data)")
    _suptitle(fig, f"Audit — {' vs '.join(map(str, conds))}, mean ± sem", ds, s)
    fig.tight_layout()
    return _save(fig, outs, ds)


def _num(v, fmt: str) -> str:
    """A table number; "—" where there is none (NaN), never a raw 'nan'."""
    v = float(v)
    return format(v, fmt) if math.isfinite(v) else "—"


FIGURES.update({
    "fig3": (fig3_data, fig3),
    "fig4": (fig4_data, motor_unit_plot),
    "fig5": (fig5_data, fig5),
    "fig6": (fig6_data, motor_unit_plot),
    "figS1": (figS1_data, figS1),
    "figS2": (figS2_data, figS2),
    "figS3": (figS3_data, sensitivity_plot),
    "figS4": (figS4_data, sensitivity_plot),
    "figS5": (figS5_data, sensitivity_plot),
    "sensitivity": (_requires("parameter", "frequencies", "figure")(sensitivity_data), sensitivity_plot),  # any scaled parameter, named by the `figure` option
    "figS6": (figS6_data, figS6),
    "audit": (audit_data, audit),
})
