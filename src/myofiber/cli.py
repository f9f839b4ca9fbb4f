"""The `myofiber` command line.  Thin: parses, resolves parameters, calls the
library, writes a NetCDF with provenance.  Bad input exits with status 2 and
a one-line message naming the culprit, writes nothing, and prints no
traceback; an interrupt exits with 130 (docs/reliability.md)."""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from pathlib import Path

from . import __version__, limits
from .fit import cli as fit_cli
from .params import ParameterError, resolve

# Documented upper bounds (docs/reliability.md), owned by limits.py (the
# workflow checks its jobs against the same ones)
MAX_REPLICATES = limits.MAX_REPLICATES
MAX_SAMPLES = limits.MAX_SAMPLES
STEPS_PER_PERIOD = limits.STEPS_PER_PERIOD
PARAMETER_SETS = ("paper", "reference")
# a condition name (the workflow's pattern: it names directories)
CONDITION_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")


class UsageError(ValueError):
    pass


class _Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
    """Defaults in the help, except where there is none to show."""

    def _get_help_string(self, action):
        d = action.default
        if d is None or d is False or (isinstance(d, (str, list)) and not d) or action.required:
            return action.help
        return super()._get_help_string(action)


def _finite(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return v


def _nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {v}")
    return v


def _condition_name(text: str) -> str:
    if not CONDITION_NAME.fullmatch(text):
        raise argparse.ArgumentTypeError(f"a condition name is letters, digits, '_', '-', '.', not starting "
                                         f"with '.' or '-', got {text!r}")
    return text


def _directory(text: str) -> str:
    if not Path(text).is_dir():
        raise argparse.ArgumentTypeError(f"{text!r} is not a directory")
    return text


def _add_common(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--config-dir", default=None, metavar="DIR",
                    help="configuration directory holding params/ (default: the parameter files installed "
                         "with the package, the repository's config/params)")
    sp.add_argument("--workdir-git", default=None, metavar="DIR", type=_directory,
                    help="directory whose git state goes into the provenance (the workflow's working "
                         "directory; default: the current directory)")


def _add_params(sp: argparse.ArgumentParser) -> None:
    _add_common(sp)
    sp.add_argument("--set", default="paper", choices=PARAMETER_SETS,
                    help="parameter set: the paper's tables or the authors' program (docs/model/reference-set.md)")
    sp.add_argument("--overlay", action="append", default=[], metavar="NAME|PATH",
                    help="apply the overlay params/overlays/NAME.yaml of the config directory, or an overlay "
                         "file PATH (e.g. a fit's best.yaml) (repeatable)")
    sp.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="one-off override: NAME=VALUE, NAME=VALUE[unit] or NAME*=FACTOR, in the "
                         "parameter's declared unit (repeatable)")


def _params(args):
    base = None if args.config_dir is None else Path(args.config_dir) / "params"
    if base is not None and not (base / "paper.yaml").is_file():
        raise UsageError(f"--config-dir {args.config_dir}: no params/paper.yaml there")
    return resolve(args.set, args.overlay, args.param, base_dir=base)


def _positive(name: str, value: float) -> float:
    if not value > 0:
        raise UsageError(f"{name} must be > 0, got {value!r}")
    return value


def _cpus() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover (not Linux)
        return os.cpu_count() or 1


def _frequency(f: float, ps, allow_zero: bool = False) -> float:
    if allow_zero and f <= 0:
        return f
    if not f > 0:
        raise UsageError(f"--frequency must be > 0 Hz for this protocol (it needs stimulation), got {f!r}")
    try:
        return limits.check_frequency(f, ps["h_ap"])
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _replicates(n: int) -> int:
    try:
        return limits.check_replicates(n)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _run_size(kind: str, ps, compiled=None, **kw) -> float:
    """Refuse a run whose estimated excitation steps or records exceed the
    documented limits (issue 17, finding 6); returns its records.  `compiled`:
    the protocol file `simulate` runs (else the paper protocol `kind`)."""
    from . import protocols
    from .protocols import schedule

    if compiled is not None:
        steps, records = schedule.run_size(compiled, ps)
    else:
        steps, records = protocols.run_size(kind, ps, **kw)
    try:
        limits.check_run_size(steps, records)
    except ValueError as exc:
        raise UsageError(f"{exc}; nothing run") from None
    return records


def _jobs(jobs: int, work_items: int) -> int:
    top = min(work_items, _cpus())
    if not 1 <= jobs <= top:
        raise UsageError(f"--jobs must be in [1, {top}] (min of the {work_items} replicate run(s) and "
                         f"{_cpus()} CPU(s)), got {jobs}")
    return jobs


def _command(args) -> str:
    """The real command line (main's argv, not sys.argv), shell-quoted."""
    import shlex

    return shlex.join(args.argv)


def _check_finite_results(ds, names, what):
    """A run whose observables are NaN without having slipped is a failure of
    the model or its parameters, not a result (issue 12, finding 2)."""
    import numpy as np

    for name in names:
        if name not in ds:
            continue
        v = ds[name]
        bad = ~np.isfinite(v.values)
        if "slipped" in ds and ds["slipped"].dims == v.dims:
            bad &= ds["slipped"].values == 0
        if bad.any():
            idx = np.argwhere(bad)[0]
            where = ", ".join(f"{d} {v[d].values[i] if d in v.coords else i}" for d, i in zip(v.dims, idx))
            raise UsageError(f"{what}: {name} is not finite at {where} without a slip "
                             f"({int(bad.sum())} value(s)); nothing written")


class _Progress:
    """One log line per replicate (load, seed, time taken, slipped or not)
    and a summary; used when stderr is not a terminal (the workflow's logs)."""

    def __init__(self, what, replicates, seed, loads=None):
        self.what, self.n, self.seed, self.loads = what, replicates, seed, loads
        self.total = replicates * (len(loads) if loads else 1)
        self.slipped = 0
        self.t0 = time.perf_counter()

    def __call__(self, i, row, seconds):
        r = i % self.n
        load = f" load {self.loads[i // self.n]:g} pN" if self.loads else ""
        slipped = row.get("slipped")
        self.slipped += bool(slipped)
        tail = "" if slipped is None else f", slipped {'yes' if slipped else 'no'}"
        print(f"{self.what}{load} replicate {r + 1}/{self.n} (seed {self.seed}/{r}): {seconds:.2f} s{tail}",
              file=sys.stderr, flush=True)

    def summary(self, out):
        print(f"{self.what}: {self.total} run(s), {self.slipped} slipped, "
              f"{time.perf_counter() - self.t0:.1f} s wall -> {out}", file=sys.stderr, flush=True)


def _progress(args, what, loads=None):
    return None if sys.stderr.isatty() else _Progress(what, args.replicates, args.seed, loads)


def cmd_excitation(args) -> int:
    from . import io

    ps = _params(args)
    _positive("--duration-ms", args.duration_ms)
    _positive("--sample-ms", args.sample_ms)
    _frequency(args.frequency, ps, allow_zero=True)
    try:
        limits.check_records(args.duration_ms, args.sample_ms)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    if args.t_off_ms is not None and args.t_off_ms < 0:
        raise UsageError(f"--t-off-ms must be >= 0, got {args.t_off_ms!r}")
    records = _run_size("excitation", ps, frequency_hz=args.frequency, duration_ms=args.duration_ms,
                        sample_ms=args.sample_ms, t_off_ms=args.t_off_ms)
    io.check_outputs([("--out", args.out)], size=NETCDF_OVERHEAD + records * VARIABLE_BYTES * 40)
    ds = io.to_dataset(ps, args.frequency, args.duration_ms, args.sample_ms, args.t_off_ms)
    _check_finite_results(ds, [v for v in ds.data_vars], "excitation")
    ds.attrs.update(io.provenance(ps, _command(args), workdir=args.workdir_git, protocol=ds.attrs["protocol"]))
    io.write_netcdf(ds, args.out, command=args.argv)
    return 0


def _write_ensemble(ds, ps, args, progress=None):
    from . import io

    ds.attrs.update(io.provenance(ps, _command(args), workdir=args.workdir_git, protocol=ds.attrs["protocol"],
                                  seeds=ds.attrs["seeds"]))
    if args.wildcards:
        ds.attrs["wildcards"] = args.wildcards
    if args.condition:
        ds.attrs["condition"] = args.condition
    io.write_netcdf(ds, args.out, command=args.argv)
    if progress is not None:
        progress.summary(args.out)
    return 0


# the free-space estimate of a NetCDF output: 8 bytes a value (float64; zlib
# usually makes it less) plus the header and provenance attributes (a
# one-replicate isotonic file is ~0.3 MB)
VARIABLE_BYTES = 8
NETCDF_OVERHEAD = 1 << 19


def _ensemble_checks(args, ps, work_items, compiled=None):
    from . import io

    _replicates(args.replicates)
    _jobs(args.jobs, work_items)
    # `series twitch_control` runs the twitch's record without its spike
    kind = args.command if args.command != "series" else args.protocol.removesuffix("_control")
    records = _run_size(kind, ps, compiled, frequency_hz=getattr(args, "frequency", 0.0))
    # isotonic: ~40 numbers per load and replicate; clamps: 5 traces per replicate
    per_run = 40 if kind == "isotonic" else 5 * records
    inputs = [args.protocol] if compiled is not None and Path(args.protocol).is_file() else []
    io.check_outputs([("--out", args.out)], inputs=inputs,
                     size=NETCDF_OVERHEAD + work_items * per_run * VARIABLE_BYTES)


def cmd_isotonic(args) -> int:
    from .protocols import paper as ensemble

    ps = _params(args)
    _frequency(args.frequency, ps)
    for x in args.load_pN:
        if not x > 0:
            raise UsageError(f"--load-pN values must be > 0, got {x!r}")
    if len(set(args.load_pN)) != len(args.load_pN):
        raise UsageError(f"--load-pN lists a load twice: {args.load_pN}")
    _ensemble_checks(args, ps, args.replicates * len(args.load_pN))
    prog = _progress(args, f"isotonic {args.frequency:g} Hz", list(args.load_pN))
    ds = ensemble.isotonic_ensemble(ps, args.frequency, args.load_pN, args.replicates, args.seed, args.jobs,
                                    progress=prog)
    _check_finite_results(ds, ["velocity"], "isotonic")
    return _write_ensemble(ds, ps, args, prog)


def cmd_isometric(args) -> int:
    from .protocols import paper as ensemble

    ps = _params(args)
    _frequency(args.frequency, ps)
    _ensemble_checks(args, ps, args.replicates)
    prog = _progress(args, f"isometric {args.frequency:g} Hz")
    ds = ensemble.isometric_ensemble(ps, args.frequency, args.replicates, args.seed, args.jobs, progress=prog)
    _check_finite_results(ds, ["isometric_force", "force"], "isometric")
    return _write_ensemble(ds, ps, args, prog)


def cmd_series(args) -> int:
    from .protocols import paper as ensemble

    ps = _params(args)
    _ensemble_checks(args, ps, args.replicates)
    name = getattr(args, "protocol", None) or args.command
    control = name.endswith("_control") or getattr(args, "no_stimulus", False)
    kind = name.removesuffix("_control")
    prog = _progress(args, name)
    ds = ensemble.series_ensemble(kind, ps, args.replicates, args.seed, args.jobs, stimulate=not control,
                                  progress=prog)
    _check_finite_results(ds, ["force"], name)
    return _write_ensemble(ds, ps, args, prog)


def _variables(items) -> dict:
    out = {}
    for text in items:
        name, sep, value = text.partition("=")
        if not sep or not name:
            raise UsageError(f"--var {text!r}: expected NAME=VALUE")
        try:
            v = float(value)
        except ValueError:
            raise UsageError(f"--var {text!r}: {value!r} is not a number") from None
        if not math.isfinite(v):
            raise UsageError(f"--var {text!r}: must be finite")
        if name in out:
            raise UsageError(f"--var sets {name} twice")
        out[name] = v
    return out


def cmd_simulate(args) -> int:
    from .protocols import schedule, simulate

    ps = _params(args)
    try:
        spec = schedule.load(args.protocol)
        c = schedule.compile_protocol(spec, ps, _variables(args.var))
        simulate.check_size(c, _replicates(args.replicates))
    except schedule.ProtocolError as exc:
        raise UsageError(str(exc)) from None
    _ensemble_checks(args, ps, args.replicates, compiled=c)
    prog = _progress(args, f"protocol {c.name}")
    ds = simulate.simulate(c, ps, args.replicates, args.seed, args.jobs, progress=prog)
    _check_finite_results(ds, ["force"], f"protocol {c.name}")
    return _write_ensemble(ds, ps, args, prog)


def _figure(figures, name):
    from . import protocol_figures

    known = {**figures.FIGURES, **protocol_figures.FIGURES}
    try:
        return known[name]
    except KeyError:
        raise UsageError(f"unknown figure {name!r}; known: {', '.join(sorted(known))}") from None


FV_VARIABLES = ("load", "frequency", "slipped", "n_slipped")


def _check_isotonic_input(path, ds, summarised) -> None:
    """An isotonic file's content before aggregate uses it (issue 17,
    finding 3): positive loads, parseable JSON attributes, no NaN in a run
    that did not slip, summaries that are those of the replicates."""
    import numpy as np

    from . import ensemble

    loads = ds["load"].values
    if not (np.isfinite(loads) & (loads > 0)).all():
        raise UsageError(f"{path}: loads must be finite and > 0 pN, got {loads.tolist()}")
    for key in ("parameters", "seeds", "parameter_recipe"):
        try:
            json.loads(ds.attrs.get(key, "null"))
        except (TypeError, json.JSONDecodeError):
            raise UsageError(f"{path}: attribute {key!r} is not JSON") from None
    if not np.isin(ds["slipped"].values, (0, 1)).all():
        raise UsageError(f"{path}: 'slipped' must be 0 or 1")
    if (ds["n_slipped"].values != ds["slipped"].sum("replicate").values).any():
        raise UsageError(f"{path}: n_slipped does not match 'slipped'")
    _check_finite_results(ds, summarised, str(path))
    try:
        ensemble.verify_summaries(ds, summarised, str(path))
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _input_bytes(paths) -> int:
    return sum(Path(p).stat().st_size for p in paths if Path(p).is_file())


def cmd_aggregate(args) -> int:
    from . import figures, io

    # fv joins its inputs; a figure's data summarises them over replicates
    need = _input_bytes(args.inputs) if args.figure == "fv" else NETCDF_OVERHEAD
    io.check_outputs([("--out", args.out)], inputs=args.inputs, size=need)
    if args.figure == "fv":  # per-load isotonic files -> one F-V dataset
        from . import ensemble
        from .observables import ISOTONIC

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
            io.read_checked(p)
        ds = builder(args.inputs, **kwargs)
    ds.attrs["command"] = _command(args)
    io.relative_inputs(ds, args.out)
    io.write_netcdf(ds, args.out, command=args.argv)
    return 0


def _figure_outputs(outs, inputs=(), style=None):
    """Every --out has a format matplotlib writes and can be written, checked
    before drawing (so no output is left behind by a later one failing)."""
    from matplotlib.figure import Figure

    from . import figures, io

    formats = Figure().canvas.get_supported_filetypes()
    for o in outs:
        suffix = Path(o).suffix.lower().lstrip(".")
        if suffix not in formats:
            raise UsageError(f"--out {o}: unknown figure format {suffix or '(no suffix)'!r}; "
                             f"use one of {', '.join(sorted(formats))}")
    if len(set(map(str, outs))) != len(outs):
        raise UsageError(f"--out lists a file twice: {outs}")
    s = figures._style(style)
    raster = 4 * s["dpi"] ** 2 * s["width_in"] * s["height_in"]  # RGBA, uncompressed: an upper bound
    io.check_outputs([("--out", o) for o in outs], inputs=inputs, size=raster * len(outs))


def _figure_datasets(draw, name, inputs) -> None:
    """As many inputs as the figure draws datasets (its arguments before `outs`)."""
    import inspect

    params = list(inspect.signature(draw).parameters)
    n = params.index("outs") if "outs" in params else 1
    if len(inputs) != n:
        raise UsageError(f"figure {name} draws {n} dataset(s), got {len(inputs)} input(s): {', '.join(inputs)}")


def cmd_figure(args) -> int:
    from . import figures, io

    try:
        style = json.loads(args.style) if args.style else {}
    except json.JSONDecodeError as exc:
        raise UsageError(f"--style is not valid JSON: {exc}") from None
    if not isinstance(style, dict):
        raise UsageError(f"--style must be a JSON object, got {args.style!r}")
    try:
        figures.check_style(style)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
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


def _json_option(name: str, text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(f"{name} is not valid JSON: {exc}") from None


def _check_outputs(*pairs, inputs=()) -> None:
    """Before computing: the one output rule (io.check_outputs) for the
    (option, path) pairs of a report's outputs (paths None: not asked for)."""
    from . import io

    io.check_outputs([(what, p) for what, p in pairs if p], inputs=inputs, size=1 << 20)


def _write_texts(outputs) -> None:
    """Write [(path, text)] atomically (temp name with the PID, then rename);
    the caller checked every output first (_check_outputs): all or nothing."""
    import os
    from pathlib import Path

    from . import io

    outputs = [(Path(p), t) for p, t in outputs if p]
    for path, text in outputs:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = io.temp_path(path)
        try:
            tmp.write_text(text)
            tmp.replace(path)
        finally:
            if tmp.exists():
                tmp.unlink()


def cmd_validate(args) -> int:
    from . import io, validation

    _check_outputs(("--out-md", args.out_md), ("--out-json", args.out_json), inputs=[*args.inputs, args.targets])
    columns = _json_option("--columns", args.columns)
    try:
        validation.check_columns(columns)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    targets = validation.load_targets(args.targets)
    report = validation.build(args.inputs, targets, columns, seed=args.seed)
    command = _command(args) if args.command_note is None else args.command_note
    prov = io.provenance(None, command, inputs=[str(p) for p in args.inputs], targets=str(args.targets))
    md = validation.to_markdown(report, command)
    _write_texts([(args.out_md, md), (args.out_json, validation.to_json(report, prov))])
    if not args.out_md and not args.out_json:
        print(md)
    return 0


def cmd_attribution(args) -> int:
    from pathlib import Path

    from . import attribution, io

    _check_outputs(("--out-json", args.out_json), ("--out-md", args.out_md),
                   *(("--out-figure", o) for o in args.out_figure), inputs=args.inputs)
    variants = _json_option("--variants", args.variants)
    factors = _json_option("--factors", args.factors)
    for name, fs in (("--fv-frequencies", args.fv_frequencies), ("--clamp-frequencies", args.clamp_frequencies)):
        for f in fs:
            if not (f > 0 and f < float("inf")):
                raise UsageError(f"{name} values must be finite and > 0 Hz, got {f!r}")
        if len(set(fs)) != len(fs):
            raise UsageError(f"{name} lists a frequency twice: {fs}")
    for out in args.out_figure:
        if Path(out).suffix.lower() not in (".png", ".pdf", ".svg"):
            raise UsageError(f"--out-figure {out}: the suffix must be .png, .pdf or .svg")
    if args.resamples < 10:
        raise UsageError(f"--resamples must be >= 10, got {args.resamples}")
    try:
        attribution.check_variants(variants, factors)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    doc = attribution.build(args.inputs, variants, factors, args.fv_frequencies, args.clamp_frequencies,
                            seed=args.seed, n_boot=args.resamples)
    command = _command(args) if args.command_note is None else args.command_note
    doc["provenance"] = io.provenance(None, command, inputs=[str(p) for p in args.inputs])
    texts = [(args.out_json, attribution.to_json(doc)), (args.out_md, attribution.to_markdown(doc, command))]
    if args.out_figure:
        for out in args.out_figure:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
        attribution.draw_matrix(doc, args.out_figure, doc["provenance"])
    _write_texts(texts)
    return 0


def cmd_morris(args) -> int:
    from . import io, sensitivity, sensitivity_figures, validation

    formats = list(dict.fromkeys(args.formats))
    for fmt in formats:
        if fmt not in ("png", "pdf", "svg"):
            raise UsageError(f"--formats: {fmt!r} is not png, pdf or svg")
    _check_outputs(("--out-json", args.out_json), ("--out-md", args.out_md), inputs=[*args.inputs, args.targets])
    factors = _json_option("--factors", args.factors)
    style = _json_option("--style", args.style) if args.style else {}
    for name in ("resamples", "point_resamples"):
        if getattr(args, name) < 10:
            raise UsageError(f"--{name.replace('_', '-')} must be >= 10, got {getattr(args, name)}")
    if not 0 < args.conf_level < 1:
        raise UsageError(f"--conf-level must be in (0, 1), got {args.conf_level}")
    if args.repeats < 2:
        raise UsageError(f"--repeats must be >= 2 (the noise floor needs two repeats), got {args.repeats}")
    targets = validation.load_targets(args.targets)
    try:
        sensitivity.check_factors(factors)
        sensitivity.required_files(args.outputs, targets, args.frequencies)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    doc = sensitivity.build(args.inputs, args.set_name, factors, args.trajectories, args.levels, args.seed,
                            args.repeats, args.outputs, args.frequencies, targets, n_boot=args.resamples,
                            conf_level=args.conf_level, boot_seed=args.bootstrap_seed,
                            point_boot=args.point_resamples)
    command = _command(args) if args.command_note is None else args.command_note
    doc["provenance"] = io.provenance(None, command, inputs=[str(p) for p in args.inputs], targets=str(args.targets))
    texts = [(args.out_json, sensitivity.to_json(doc)), (args.out_md, sensitivity.to_markdown(doc, command))]
    if args.figure_dir:
        sensitivity_figures.draw(doc, args.figure_dir, formats, style)
    _write_texts(texts)
    return 0


def cmd_bench(args) -> int:
    from . import benchmark

    for name in ("frequency", "load"):
        if not getattr(args, name) > 0:
            raise ParameterError(f"--{name} must be > 0, got {getattr(args, name)!r}")
    if args.repeat < 1:
        raise ParameterError(f"--repeat must be >= 1, got {args.repeat!r}")
    benchmark.run(resolve(args.set), args.frequency, args.load, args.seed, args.repeat)
    return 0


def cmd_provenance(args) -> int:
    from . import io

    print(json.dumps(io.lineage(args.file), indent=2))
    return 0


def cmd_export_sbml(args) -> int:
    from . import io

    ps = _params(args)
    if args.frequency < 0:
        raise UsageError(f"--frequency must be >= 0 Hz (0: rest), got {args.frequency!r}")
    _frequency(args.frequency, ps, allow_zero=True)
    if args.t_off_ms is not None and not args.t_off_ms > 0:
        raise UsageError(f"--t-off-ms must be > 0, got {args.t_off_ms!r}")
    try:
        from . import sbml
        text = sbml.build_sbml(ps, args.frequency, args.t_off_ms)
    except ImportError as exc:
        raise UsageError(f"export-sbml needs python-libsbml ({exc.name} is not installed)") from None
    out = io.check_writable(args.out)
    tmp = io.temp_path(out)
    tmp.write_text(text)
    tmp.replace(out)
    print(f"export-sbml: {ps.set_name} set, {args.frequency:g} Hz, parameters {ps.hash()} -> {out}",
          file=sys.stderr)
    return 0


def cmd_crate(args) -> int:
    from . import crate

    out = crate.build_crate(args.root, args.workflow_dir)
    print(f"crate: {args.root} is a Workflow Run RO-Crate -> {out}", file=sys.stderr)
    return 0


def _sub(sub, name, help, description, example):
    import textwrap

    return sub.add_parser(name, help=help, description=f"{textwrap.fill(description, 79)}\n\nexample:\n  {example}",
                          formatter_class=_Formatter)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="myofiber", formatter_class=_Formatter,
                                 description="Energetics of a single muscle fibre (Xu & Chen 2026): "
                                             "simulations, figure data, figures, validation.",
                                 epilog="Bad input exits with status 2 and a one-line message; an "
                                        "interrupt exits with 130. See docs/reliability.md.")
    ap.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")

    sp = _sub(sub, "excitation", "excitation ODE alone (docs/model/excitation.md); Fig. 2",
              "Integrate the excitation ODE (membrane, RyR, calcium, regulatory units) under a "
              "stimulus train and write the states.",
              "myofiber excitation --frequency 40 --duration-ms 500 --out e40.nc")
    _add_params(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (<= 0: none; at most 1000/(100 h_ap[ms]) Hz)")
    sp.add_argument("--duration-ms", type=_finite, required=True, help="length of the run, ms")
    sp.add_argument("--sample-ms", type=_finite, default=0.1, help="record interval, ms (<= the duration)")
    sp.add_argument("--t-off-ms", type=_finite, default=None,
                    help="end of the stimulus train, ms (default: the duration)")
    sp.add_argument("--out", required=True, help="output NetCDF file")
    sp.set_defaults(func=cmd_excitation)

    def ensemble_args(sp):
        _add_params(sp)
        sp.add_argument("--replicates", type=int, default=100,
                        help=f"independent stochastic replicates (1 to {MAX_REPLICATES})")
        sp.add_argument("--seed", type=_nonneg_int, default=0, help="base seed (replicate seeds derive from it)")
        sp.add_argument("--jobs", type=int, default=1,
                        help="worker processes, 1 to min(replicate runs, CPUs)")
        sp.add_argument("--wildcards", default="", help=argparse.SUPPRESS)
        sp.add_argument("--condition", default=None, type=_condition_name,
                        help="condition name recorded in the file (pipeline)")
        sp.add_argument("--out", required=True, help="output NetCDF file")

    sp = _sub(sub, "isotonic", "force-velocity ensemble at one frequency (docs/model/protocols.md)",
              "Isotonic (afterloaded) contractions at one stimulation frequency: per load and "
              "replicate the velocity, powers, efficiency and the rest of docs/model/observables.md.",
              "myofiber isotonic --frequency 40 --load-pN 50 100 --replicates 20 --jobs 2 --out fv.nc")
    ensemble_args(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (> 0; at most 1000/(100 h_ap[ms]) Hz)")
    sp.add_argument("--load-pN", type=_finite, nargs="+", required=True, help="load(s), pN (> 0, distinct)")
    sp.set_defaults(func=cmd_isotonic)

    sp = _sub(sub, "isometric", "isometric steady state (length clamp) at one frequency",
              "Length-clamped fibre at one stimulation frequency: force(t) and the steady isometric force.",
              "myofiber isometric --frequency 40 --replicates 20 --out iso40.nc")
    ensemble_args(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (> 0; at most 1000/(100 h_ap[ms]) Hz)")
    sp.set_defaults(func=cmd_isometric)

    from .protocols import registry

    sp = _sub(sub, "series", "an isometric time series: " + ", ".join(registry.SERIES),
              "Force(t) of a built-in isometric series under a length clamp, per replicate, with summaries: "
              + "; ".join(f"{n}: {registry.entry(n).help}" for n in registry.SERIES) + ".",
              "myofiber series twitch_control --replicates 20 --out control.nc")
    ensemble_args(sp)
    sp.add_argument("protocol", choices=registry.SERIES, help="the series")
    sp.set_defaults(func=cmd_series)

    for name in ("twitch", "tetanus"):
        text = registry.entry(name).help
        sp = _sub(sub, name, text, f"Force(t) of a {text} under a length clamp, per replicate, with summaries "
                                   f"(the built-in protocol {name}).",
                  f"myofiber {name} --replicates 20 --out {name}.nc")
        ensemble_args(sp)
        sp.add_argument("--no-stimulus", action="store_true",
                        help="paired control: same pre-stimulation phase, record and seeds, no spike")
        sp.set_defaults(func=cmd_series)

    sp = _sub(sub, "simulate", "run a protocol file (or a built-in protocol) as an ensemble",
              "Run the phases of a protocol file (docs/protocols.md): per replicate and record time the force, "
              "the loaded end's position, R_active, the attached motors and the cumulative ATP, their "
              "summaries, and the observables of the protocol's analysis. Built-in protocols: "
              + ", ".join(f"{e.name} ({e.help})" for e in registry.REGISTRY) + ".",
              "myofiber simulate config/protocols/doublet.yaml --replicates 20 --jobs 2 --out doublet.nc")
    ensemble_args(sp)
    sp.add_argument("protocol", help="protocol file (.yaml) or the name of a built-in protocol")
    sp.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                    help="set a variable of the protocol file, in the unit of its name's suffix (repeatable)")
    sp.set_defaults(func=cmd_simulate)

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

    sp = _sub(sub, "figure", "draw a figure from its dataset(s)",
              "Draw a figure from the dataset(s) 'aggregate' built for it.",
              "myofiber figure fig3 fig3.nc --out fig3.png fig3.pdf")
    sp.add_argument("figure", help="figure name, e.g. fig3")
    sp.add_argument("inputs", nargs="+", help="figure dataset(s) (NetCDF)")
    sp.add_argument("--style", default="", help="JSON style options (dpi, width_in, height_in [inches], "
                                                "font_size [pt], cmap)")
    sp.add_argument("--out", nargs="+", required=True, help="output file(s); format from the suffix")
    sp.set_defaults(func=cmd_figure)

    sp = _sub(sub, "validate", "validation report against the paper (docs/model/targets.md)",
              "Score ensemble files against the paper's reported values (docs/model/targets.md): one column per "
              "figure set; files are matched to roles by their condition attribute.",
              "myofiber validate results/fv/*/*.nc --targets config/validation_targets.yaml "
              "--columns '{\"paper\": {\"base\": \"baseline\"}}' --out-md report.md")
    sp.add_argument("inputs", nargs="+", help="ensemble files (twitch, tetanus, isometric, F-V)")
    sp.add_argument("--targets", required=True, help="targets file (config/validation_targets.yaml)")
    sp.add_argument("--columns", required=True, metavar="JSON",
                    help='report columns: {"<column>": {"<role>": "<condition>", ...}, ...}; files are matched '
                         'by their condition attribute')
    sp.add_argument("--out-md", default=None, help="Markdown report (default: print it)")
    sp.add_argument("--out-json", default=None, help="JSON report")
    sp.add_argument("--seed", type=_nonneg_int, default=0, help="bootstrap seed")
    sp.add_argument("--command-note", default=None, help="command to record in the report (default: this one)")
    sp.set_defaults(func=cmd_validate)

    sp = _sub(sub, "attribution", "attribution study: paper vs reference, factor by factor (issue 9)",
              "Targets of the paper and reference variants and of every one-in / one-out factor variant, "
              "their shifts with paired-bootstrap sems, a table and a matrix figure.",
              "myofiber attribution results/fv/attr-*/*.nc ... --variants JSON --factors JSON "
              "--fv-frequencies 20 40 100 --clamp-frequencies 20 40 --out-json a.json --out-md a.md")
    sp.add_argument("inputs", nargs="+", help="F-V files, isometric clamps and twitch files of every variant")
    sp.add_argument("--variants", required=True, metavar="JSON",
                    help='{"paper": C, "reference": C, "one_in": {factor: C}, "one_out": {factor: C}} (C: condition)')
    sp.add_argument("--factors", required=True, metavar="JSON",
                    help='{factor: {"settings": {...}, "description": "..."}}')
    sp.add_argument("--fv-frequencies", type=float, nargs="+", required=True, help="F-V frequencies, Hz")
    sp.add_argument("--clamp-frequencies", type=float, nargs="+", required=True, help="length-clamp frequencies, Hz")
    sp.add_argument("--seed", type=_nonneg_int, default=0, help="bootstrap seed")
    sp.add_argument("--resamples", type=int, default=400, help="bootstrap resamples")
    sp.add_argument("--out-json", required=True, help="attribution table, JSON (validated against its schema)")
    sp.add_argument("--out-md", required=True, help="attribution table, Markdown")
    sp.add_argument("--out-figure", nargs="+", default=[], help="matrix figure(s): .png, .pdf, .svg")
    sp.add_argument("--command-note", default=None, help="command to record (default: this one)")
    sp.set_defaults(func=cmd_attribution)

    sp = _sub(sub, "morris", "global sensitivity: Morris screening around a figure set (issue 18)",
              "Morris elementary effects (SALib) of validation targets over the sample points' F-V curves "
              "and clamps, a noise floor from repeats of the set's own point, and the claim's robustness.",
              "myofiber morris results/sensitivity_global/paper-text/points/*/*.nc --set-name paper-text "
              "--factors JSON --trajectories 4 --seed 1 --repeats 4 --outputs vvmax_peak_f40 --frequencies 20 40 "
              "--targets config/validation_targets.yaml --out-json m.json --out-md m.md")
    sp.add_argument("inputs", nargs="+", help="the points' F-V files and clamps (condition gsa-<set>-<point>)")
    sp.add_argument("--set-name", required=True, help="the figure set the points vary")
    sp.add_argument("--factors", required=True, metavar="JSON",
                    help='[{"param": NAME, "scale": [lo, hi]} or {"overlay": NAME}, ...]')
    sp.add_argument("--trajectories", type=int, required=True, help="Morris trajectories of the design")
    sp.add_argument("--levels", type=int, default=4, help="Morris levels (even)")
    sp.add_argument("--seed", type=_nonneg_int, required=True, help="base seed of the design and of the points")
    sp.add_argument("--repeats", type=int, required=True, help="repeats of the set's own point (noise floor)")
    sp.add_argument("--outputs", nargs="+", required=True, help="validation target ids (see the morris schema)")
    sp.add_argument("--frequencies", type=_finite, nargs="+", required=True, help="F-V frequencies of a point, Hz")
    sp.add_argument("--targets", required=True, help="targets file (config/validation_targets.yaml)")
    sp.add_argument("--resamples", type=int, default=1000, help="bootstrap resamples (mu* interval, noise floor)")
    sp.add_argument("--conf-level", type=_finite, default=0.95, help="level of the intervals")
    sp.add_argument("--bootstrap-seed", type=_nonneg_int, default=0, help="seed of the bootstrap")
    sp.add_argument("--point-resamples", type=int, default=100,
                    help="bootstrap resamples over each point's replicates (the noise along each factor's steps)")
    sp.add_argument("--out-json", required=True, help="morris.json (validated against its schema)")
    sp.add_argument("--out-md", required=True, help="morris.md")
    sp.add_argument("--figure-dir", default=None, help="directory of the mu*-sigma and robustness figures")
    sp.add_argument("--formats", nargs="+", default=["png"], help="figure formats")
    sp.add_argument("--style", default="", help="JSON style options, as for 'figure'")
    sp.add_argument("--command-note", default=None, help="command to record (default: this one)")
    sp.set_defaults(func=cmd_morris)

    sp = _sub(sub, "bench", "engine benchmark: events/s of isotonic replicates, whole and motors alone",
              "One isotonic replicate (activation, then loading) timed per wall and CPU second: events/s of the "
              "whole coupled replicate, of the motors alone (R_active frozen), and their ratio.",
              "myofiber bench --repeat 1")
    sp.add_argument("--set", default="paper", choices=("paper", "reference"), help="parameter set")
    sp.add_argument("--frequency", type=_finite, default=40.0, help="stimulation frequency, Hz")
    sp.add_argument("--load", type=_finite, default=100.0, help="load, pN")
    sp.add_argument("--seed", type=_nonneg_int, default=1, help="seed of the first replicate")
    sp.add_argument("--repeat", type=int, default=3, help="replicates timed")
    sp.set_defaults(func=cmd_bench)

    sp = _sub(sub, "export-sbml", "write the excitation model as SBML (docs/model/excitation.md)",
              "The excitation ODE of a parameter set as SBML Level 3 Version 2 (rate rules, the spike "
              "onsets as an event, the waveform as a piecewise function), for libRoadRunner, COPASI, "
              "OpenCOR or Myokit. Time in ms from the section-10 state; the train starts after the "
              "rest equilibration (rest_duration).",
              "myofiber export-sbml --set paper --frequency 40 --out excitation40.xml")
    _add_params(sp)
    sp.add_argument("--frequency", type=_finite, default=40.0, help="stimulation frequency, Hz (0: rest)")
    sp.add_argument("--t-off-ms", type=_finite, default=None,
                    help="end of the train, ms after its start (default: no end)")
    sp.add_argument("--out", required=True, help="output SBML file (.xml)")
    sp.set_defaults(func=cmd_export_sbml)

    sp = _sub(sub, "crate", "make a pipeline run's output root a Workflow Run RO-Crate",
              "Write ROOT/ro-crate-metadata.json and copy the workflow definition and configuration "
              "into ROOT/workflow/: every output file with its parameter hash, recipe, lineage and "
              "software versions from its provenance, and one CreateAction for the run.",
              "myofiber crate results --workflow-dir .")
    sp.add_argument("root", help="the pipeline's output root (results, results/quick)")
    sp.add_argument("--workflow-dir", default=".", help="the workflow's directory (holding the Snakefile)")
    sp.set_defaults(func=cmd_crate)

    sp = _sub(sub, "provenance", "print a file's lineage",
              "Print, as JSON, a file's provenance and that of the files it was made from.",
              "myofiber provenance results/figures/fig3.nc")
    sp.add_argument("file", help="a NetCDF file written by myofiber")
    sp.set_defaults(func=cmd_provenance)
    fit_cli.register(sub)
    return ap


def _one_line(text) -> str:
    return " ".join(str(text).split()) or "(no message)"


def _error(command, text) -> int:
    print(f"myofiber {command}: error: {_one_line(text)}", file=sys.stderr)
    return 2


def main(argv: list[str] | None = None) -> int:
    from concurrent.futures import BrokenExecutor

    from .io import InputError
    from .yamlio import YAMLInputError

    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = ["myofiber", *argv]  # the real command line, for the files' history
    cmd = args.command
    try:
        t0 = time.perf_counter()
        rc = args.func(args)
        if rc == 0 and cmd in _SUMMARIZED:
            _summary(args, time.perf_counter() - t0)
        return rc
    except KeyboardInterrupt as exc:
        return _stopped(cmd, exc)
    except SystemError as exc:
        # a SIGINT inside a compiled kernel surfaces as SystemError
        # ("CPUDispatcher ... returned a result with an exception set")
        stop = _interrupted(exc)
        if stop is not None:
            return _stopped(cmd, stop)
        raise
    except (ParameterError, UsageError, InputError, YAMLInputError) as exc:
        return _error(cmd, exc)
    except BrokenExecutor:
        print(f"myofiber {cmd}: error: a worker process died (killed or out of memory); nothing written",
              file=sys.stderr)
        return 1
    except OSError as exc:
        name = exc.filename or ""
        return _error(cmd, f"{name}: {exc.strerror or exc}" if name else exc)
    except KeyError as exc:
        return _error(cmd, f"missing entry {exc} in an input of {cmd} ({', '.join(map(str, _inputs(args)))})")
    except (TypeError, ValueError, ArithmeticError) as exc:
        # ValueError: the library's own checks of its inputs (e.g. a load
        # that leaves no analysis window); the message names the culprit
        return _error(cmd, f"{type(exc).__name__ + ': ' if isinstance(exc, ArithmeticError) else ''}{exc}")


# commands without a per-replicate progress log: one line for the job log
_SUMMARIZED = ("excitation", "aggregate", "figure", "validate", "attribution", "morris")


def _summary(args, seconds: float) -> None:
    outs = []
    for name in ("out", "out_md", "out_json", "out_figure"):
        v = getattr(args, name, None)
        outs += [v] if isinstance(v, str) else list(v or [])
    n_in = len(getattr(args, "inputs", None) or [])
    src = f" from {n_in} input file(s)" if n_in else ""
    print(f"myofiber {args.command}: wrote {', '.join(map(str, outs)) or 'nothing'}{src} in {seconds:.1f} s",
          file=sys.stderr)


def _interrupted(exc: BaseException):
    """The KeyboardInterrupt (or ensemble.Terminated) in the chain of causes, or None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None


def _stopped(cmd, exc: KeyboardInterrupt) -> int:
    """Ctrl-C: 130; SIGTERM/SIGHUP (ensemble.Terminated): 128 + signum."""
    import signal

    signum = getattr(exc, "signum", signal.SIGINT)
    what = "interrupted" if signum == signal.SIGINT else f"terminated by {signal.Signals(signum).name}"
    print(f"myofiber {cmd}: {what}; nothing written", file=sys.stderr)
    return 128 + int(signum)


def _inputs(args):
    return getattr(args, "inputs", None) or [getattr(args, "file", None) or "-"]


if __name__ == "__main__":
    sys.exit(main())
