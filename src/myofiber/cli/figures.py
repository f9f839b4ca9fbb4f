"""Figure data and figures: aggregate (simulation files -> a figure's
dataset) and figure (dataset(s) -> image files)."""

from __future__ import annotations

import json
from pathlib import Path

from .. import checks, limits
from .common import UsageError, _add_common, _command, _figure_style, _finite, _sub


def _figure(figures, name):
    """(data builder, plotter) of a registered figure (figures.registry)."""
    try:
        fig = figures.get(name)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    return fig.build, fig.draw


FV_VARIABLES = ("load", "frequency", "slipped", "n_slipped")
FV_UNITS = {"load": "pN", "frequency": "Hz", "slipped": "1", "n_slipped": "1", "TB": "1"}


def _check_isotonic_input(path, ds, summarised) -> None:
    """An isotonic file's content before aggregate uses it
    (docs/reliability.md): positive loads, parseable JSON attributes, no NaN in a run
    that did not slip, summaries that are those of the replicates."""
    import numpy as np

    from .. import ensemble, io

    loads = ds["load"].values
    if not (np.isfinite(loads) & (loads > 0)).all():
        raise UsageError(f"{path}: loads must be finite and > 0 pN, got {loads.tolist()}")
    for key in ("parameters", "seeds", "parameter_recipe"):
        try:
            json.loads(ds.attrs.get(key, "null"))
        except (TypeError, json.JSONDecodeError):
            raise UsageError(f"{path}: attribute {key!r} is not JSON") from None
    io.check_units(ds, path, ensemble.declared_units(summarised, FV_UNITS))
    _check_parameters(path, ds)
    if not np.isin(ds["slipped"].values, (0, 1)).all():
        raise UsageError(f"{path}: 'slipped' must be 0 or 1")
    if (ds["n_slipped"].values != ds["slipped"].sum("replicate").values).any():
        raise UsageError(f"{path}: n_slipped does not match 'slipped'")
    checks.finite_results(ds, summarised, str(path))
    try:
        ensemble.verify_summaries(ds, summarised, str(path))
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _check_parameters(path, ds) -> None:
    """The resolved values an input records are those of declared parameters."""
    from ..params import check_values

    try:
        values = json.loads(ds.attrs.get("parameters", "null"))
    except (TypeError, json.JSONDecodeError):
        raise UsageError(f"{path}: attribute 'parameters' is not JSON") from None
    if values is not None:
        check_values(values, f"{path}: attribute 'parameters'")


def _input_bytes(paths) -> int:
    return sum(Path(p).stat().st_size for p in paths if Path(p).is_file())


def cmd_aggregate(args) -> int:
    from .. import figures, io

    # fv joins its inputs; a figure's data summarises them over replicates
    need = _input_bytes(args.inputs) if args.figure == "fv" else limits.NETCDF_OVERHEAD
    io.check_outputs([("--out", args.out)], inputs=args.inputs, size=need)
    if args.figure == "fv":  # per-load isotonic files -> one F-V dataset
        from .. import ensemble
        from ..observables import ISOTONIC

        summarised = [v for v in ISOTONIC if v != "TB"]  # TB is a coordinate on load
        need = FV_VARIABLES + ("TB",) + tuple(summarised) + tuple(f"{v}_{s}" for v in summarised for s in ("mean", "sem"))
        data = [io.read_checked(p, kinds="isotonic", variables=need) for p in args.inputs]
        for p, d in zip(args.inputs, data):
            _check_isotonic_input(p, d, summarised)
        ds = ensemble.concat_loads(data)
        # the aggregate's own provenance; parameters and seeds stay the inputs'
        ds.attrs.update(io.provenance(None, None, workdir=args.workdir_git, inputs=[str(p) for p in args.inputs]))
    else:
        builder = _figure(figures, args.figure)[0]
        try:
            kwargs = json.loads(args.options) if args.options else {}
        except json.JSONDecodeError as exc:
            raise UsageError(f"--options is not valid JSON: {exc}") from None
        if not isinstance(kwargs, dict):
            raise UsageError(f"--options must be a JSON object, got {args.options!r}")
        if args.window_ms is not None:
            kwargs["window_ms"] = args.window_ms
        for p in args.inputs:  # each input is a readable simulation file (the builder checks kinds)
            _check_parameters(p, io.read_checked(p))
        ds = builder(args.inputs, **kwargs)
    ds.attrs["command"] = _command(args)
    io.relative_inputs(ds, args.out)
    io.write_netcdf(ds, args.out, command=args.argv)
    return 0


def _figure_outputs(outs, inputs=(), style=None):
    """Every --out has a format matplotlib writes and can be written, checked
    before drawing (so no output is left behind by a later one failing)."""
    from .. import io
    from ..figures import save, style as fstyle

    formats = save.formats()
    for o in outs:
        suffix = Path(o).suffix.lower().lstrip(".")
        if suffix not in formats:
            raise UsageError(f"--out {o}: unknown figure format {suffix or '(no suffix)'!r}; "
                             f"use one of {', '.join(sorted(formats))}")
    if len(set(map(str, outs))) != len(outs):
        raise UsageError(f"--out lists a file twice: {outs}")
    s = fstyle.resolve(style)
    raster = 4 * s["dpi"] ** 2 * s["width_in"] * s["height_in"]  # RGBA, uncompressed: an upper bound
    io.check_outputs([("--out", o) for o in outs], inputs=inputs, size=raster * len(outs))


def _figure_datasets(draw, name, inputs) -> None:
    """A plotter draws one dataset."""
    if len(inputs) != 1:
        raise UsageError(f"figure {name} draws 1 dataset(s), got {len(inputs)} input(s): {', '.join(inputs)}")


def cmd_figure(args) -> int:
    from .. import figures, io

    style = _figure_style(args.style)
    draw = _figure(figures, args.figure)[1]
    _figure_datasets(draw, args.figure, args.inputs)
    _figure_outputs(args.out, args.inputs, style)
    data = [io.read_checked(p, figure=args.figure) for p in args.inputs]
    before = {o: (Path(o).stat().st_mtime_ns if Path(o).exists() else None) for o in args.out}
    try:
        draw(*data, args.out, style=style)
    except BaseException:
        # a later output failing must not leave the earlier ones of this run behind
        for o, mtime in before.items():
            if Path(o).exists() and Path(o).stat().st_mtime_ns != mtime:
                Path(o).unlink()
        raise
    return 0


def register(sub) -> None:
    sp = _sub(sub, "aggregate", "collect simulation files into one figure dataset",
              "Combine simulation files into one dataset: 'fv' joins per-load isotonic files; a "
              "figure name builds that figure's data.",
              "myofiber aggregate fv iso_T50.nc iso_T100.nc --out fv40.nc")
    _add_common(sp)
    sp.add_argument("figure", help="'fv' or a figure name, e.g. fig3")
    sp.add_argument("inputs", nargs="+", help="input NetCDF files")
    sp.add_argument("--window-ms", type=_finite, default=None, help="averaging window of the builder, ms")
    sp.add_argument("--options", default="", help="JSON object of keyword options of the figure's data builder")
    sp.add_argument("--out", required=True, help="output NetCDF file")
    sp.set_defaults(func=cmd_aggregate)

    from ..figures.registry import FIGURES  # light: no matplotlib

    sp = _sub(sub, "figure", "draw a figure from its dataset",
              "Draw a figure from the dataset 'aggregate' built for it.",
              "myofiber figure fig3 fig3.nc --out fig3.png fig3.pdf")
    sp.add_argument("figure", help=f"figure name: {', '.join(FIGURES)}")
    sp.add_argument("inputs", nargs="+", help="the figure's dataset (NetCDF)")
    sp.add_argument("--style", default="", help="JSON style options (dpi, width_in, height_in [inches], "
                                                "font_size [pt], cmap)")
    sp.add_argument("--out", nargs="+", required=True, help="output file(s); format from the suffix")
    sp.set_defaults(func=cmd_figure)
