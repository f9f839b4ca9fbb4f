"""The `myofiber` command line.  Thin: parses, resolves parameters, calls the
library, writes a NetCDF with provenance.  Bad input exits with status 2 and
a message naming the culprit, and writes nothing."""

from __future__ import annotations

import argparse
import json
import sys

from .params import ParameterError, resolve


class UsageError(ValueError):
    pass


def _add_params(sp: argparse.ArgumentParser) -> None:
    sp.add_argument("--set", default="paper", help="parameter set: paper (default) or reference")
    sp.add_argument("--overlay", action="append", default=[], metavar="NAME",
                    help="apply the overlay config/params/overlays/NAME.yaml (repeatable)")
    sp.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                    help="one-off override: NAME=VALUE, NAME=VALUE[unit] or NAME*=FACTOR (repeatable)")


def _params(args):
    return resolve(args.set, args.overlay, args.param)


def _positive(name: str, value: float) -> float:
    if not value > 0:
        raise UsageError(f"{name} must be > 0, got {value!r}")
    return value


def cmd_excitation(args) -> int:
    from . import excitation, io

    ps = _params(args)
    _positive("--duration-ms", args.duration_ms)
    _positive("--sample-ms", args.sample_ms)
    ds = excitation.to_dataset(ps, args.frequency, args.duration_ms, args.sample_ms, args.t_off_ms)
    ds.attrs.update(io.provenance(ps, ["myofiber"] + sys.argv[1:], protocol=ds.attrs["protocol"]))
    io.write_netcdf(ds, args.out)
    return 0


def _replicates(n: int) -> int:
    if n < 1:
        raise UsageError(f"--replicates must be >= 1, got {n}")
    return n


def _frequency(f: float) -> float:
    if not f > 0:
        raise UsageError(f"--frequency must be > 0 Hz for this protocol (it needs stimulation), got {f!r}")
    return f


def _write_ensemble(ds, ps, args):
    from . import io

    ds.attrs.update(io.provenance(ps, ["myofiber"] + sys.argv[1:], protocol=ds.attrs["protocol"],
                                  seeds=ds.attrs["seeds"]))
    if args.wildcards:
        ds.attrs["wildcards"] = args.wildcards
    if args.condition:
        ds.attrs["condition"] = args.condition
    io.write_netcdf(ds, args.out)
    return 0


def cmd_isotonic(args) -> int:
    from . import ensemble

    ps = _params(args)
    _frequency(args.frequency)
    _replicates(args.replicates)
    for x in args.load_pN:
        if not x > 0:
            raise UsageError(f"--load-pN values must be > 0, got {x!r}")
    ds = ensemble.isotonic_ensemble(ps, args.frequency, args.load_pN, args.replicates, args.seed, args.jobs)
    return _write_ensemble(ds, ps, args)


def cmd_isometric(args) -> int:
    from . import ensemble

    ps = _params(args)
    _frequency(args.frequency)
    _replicates(args.replicates)
    ds = ensemble.isometric_ensemble(ps, args.frequency, args.replicates, args.seed, args.jobs)
    return _write_ensemble(ds, ps, args)


def cmd_series(args) -> int:
    from . import ensemble

    ps = _params(args)
    _replicates(args.replicates)
    ds = ensemble.series_ensemble(args.command, ps, args.replicates, args.seed, args.jobs)
    return _write_ensemble(ds, ps, args)


def _figure(figures, name):
    try:
        return figures.FIGURES[name]
    except KeyError:
        raise UsageError(f"unknown figure {name!r}; known: {', '.join(sorted(figures.FIGURES))}") from None


def cmd_aggregate(args) -> int:
    from . import figures, io

    if args.figure == "fv":  # per-load isotonic files -> one F-V dataset
        from . import ensemble

        ds = ensemble.concat_loads([io.read_netcdf(p) for p in args.inputs])
        # the aggregate's own provenance; parameters and seeds stay the inputs'
        ds.attrs.update(io.provenance(None, None, inputs=[str(p) for p in args.inputs]))
    else:
        builder = _figure(figures, args.figure)[0]
        try:
            kwargs = json.loads(args.options) if args.options else {}
        except json.JSONDecodeError as exc:
            raise UsageError(f"--options is not valid JSON: {exc}") from None
        if args.window_ms is not None:
            kwargs["window_ms"] = args.window_ms
        ds = builder(args.inputs, **kwargs)
    ds.attrs["command"] = " ".join(["myofiber"] + sys.argv[1:])
    io.write_netcdf(ds, args.out)
    return 0


def cmd_figure(args) -> int:
    from . import figures, io

    try:
        style = json.loads(args.style) if args.style else {}
    except json.JSONDecodeError as exc:
        raise UsageError(f"--style is not valid JSON: {exc}") from None
    data = [io.read_netcdf(p) for p in args.inputs]
    _figure(figures, args.figure)[1](*data, args.out, style=style)
    return 0


def _json_option(name: str, text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(f"{name} is not valid JSON: {exc}") from None


def _check_outputs(*paths) -> None:
    """Before computing: each output is not a directory and its nearest
    existing parent directory is writable."""
    import os
    from pathlib import Path

    for p in paths:
        if not p:
            continue
        path = Path(p)
        if path.is_dir():
            raise UsageError(f"output {path} is a directory")
        parent = path.parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir() or not os.access(parent, os.W_OK):
            raise UsageError(f"output {path}: {parent} is not a writable directory")


def _write_texts(outputs) -> None:
    """Write [(path, text)] atomically (temp name with the PID, then rename),
    after checking every directory first: all or nothing."""
    import os
    from pathlib import Path

    outputs = [(Path(p), t) for p, t in outputs if p]
    _check_outputs(*(p for p, _ in outputs))
    for path, text in outputs:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
        try:
            tmp.write_text(text)
            tmp.replace(path)
        finally:
            if tmp.exists():
                tmp.unlink()


def cmd_validate(args) -> int:
    from . import io, validation

    _check_outputs(args.out_md, args.out_json)
    columns = _json_option("--columns", args.columns)
    try:
        validation.check_columns(columns)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    targets = validation.load_targets(args.targets)
    report = validation.build(args.inputs, targets, columns, seed=args.seed)
    command = " ".join(["myofiber"] + sys.argv[1:]) if args.command_note is None else args.command_note
    prov = io.provenance(None, command, inputs=[str(p) for p in args.inputs], targets=str(args.targets))
    md = validation.to_markdown(report, command)
    _write_texts([(args.out_md, md), (args.out_json, validation.to_json(report, prov))])
    if not args.out_md and not args.out_json:
        print(md)
    return 0


def cmd_attribution(args) -> int:
    from pathlib import Path

    from . import attribution, io

    _check_outputs(args.out_json, args.out_md, *args.out_figure)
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
    command = " ".join(["myofiber"] + sys.argv[1:]) if args.command_note is None else args.command_note
    doc["provenance"] = io.provenance(None, command, inputs=[str(p) for p in args.inputs])
    texts = [(args.out_json, attribution.to_json(doc)), (args.out_md, attribution.to_markdown(doc, command))]
    if args.out_figure:
        for out in args.out_figure:
            Path(out).parent.mkdir(parents=True, exist_ok=True)
        attribution.draw_matrix(doc, args.out_figure, doc["provenance"])
    _write_texts(texts)
    return 0


def cmd_bench(args) -> int:
    from . import engine

    return engine.bench_main(args.rest) or 0


def cmd_provenance(args) -> int:
    from . import io

    print(json.dumps(io.lineage(args.file), indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="myofiber", description="Energetics of a single muscle fibre "
                                 "(Xu & Chen 2026): simulations, figure data, figures, validation.")
    sub = ap.add_subparsers(dest="command", required=True)

    sp = sub.add_parser("excitation", help="excitation ODE alone (MODEL.md §1-4); Fig. 2")
    _add_params(sp)
    sp.add_argument("--frequency", type=float, required=True, help="stimulation frequency, Hz (<= 0: none)")
    sp.add_argument("--duration-ms", type=float, required=True)
    sp.add_argument("--sample-ms", type=float, default=0.1)
    sp.add_argument("--t-off-ms", type=float, default=None, help="end of the train (default: the duration)")
    sp.add_argument("--out", required=True)
    sp.set_defaults(func=cmd_excitation)

    def ensemble_args(sp):
        _add_params(sp)
        sp.add_argument("--replicates", type=int, default=100)
        sp.add_argument("--seed", type=int, default=0, help="base seed (replicate seeds derive from it)")
        sp.add_argument("--jobs", type=int, default=1, help="worker processes for the replicates")
        sp.add_argument("--wildcards", default="", help=argparse.SUPPRESS)
        sp.add_argument("--condition", default="", help="condition name recorded in the file (pipeline)")
        sp.add_argument("--out", required=True)

    sp = sub.add_parser("isotonic", help="force-velocity ensemble at one frequency (MODEL.md §8)")
    ensemble_args(sp)
    sp.add_argument("--frequency", type=float, required=True)
    sp.add_argument("--load-pN", type=float, nargs="+", required=True)
    sp.set_defaults(func=cmd_isotonic)

    sp = sub.add_parser("isometric", help="isometric steady state (length clamp) at one frequency")
    ensemble_args(sp)
    sp.add_argument("--frequency", type=float, required=True)
    sp.set_defaults(func=cmd_isometric)

    for name, text in (("twitch", "single twitch (Fig. S1a)"), ("tetanus", "200 Hz tetanus (Fig. S1b)")):
        sp = sub.add_parser(name, help=text)
        ensemble_args(sp)
        sp.set_defaults(func=cmd_series)

    sp = sub.add_parser("aggregate", help="collect simulation files into one figure dataset")
    sp.add_argument("figure", help="figure name, e.g. fig2")
    sp.add_argument("inputs", nargs="+")
    sp.add_argument("--window-ms", type=float, default=None)
    sp.add_argument("--options", default="", help="JSON keyword options of the figure's data builder")
    sp.add_argument("--out", required=True)
    sp.set_defaults(func=cmd_aggregate)

    sp = sub.add_parser("figure", help="draw a figure from its dataset(s)")
    sp.add_argument("figure", help="figure name, e.g. fig2")
    sp.add_argument("inputs", nargs="+")
    sp.add_argument("--style", default="", help="JSON style options (dpi, width_in, height_in, font_size, cmap)")
    sp.add_argument("--out", nargs="+", required=True, help="output file(s); format from the suffix")
    sp.set_defaults(func=cmd_figure)

    sp = sub.add_parser("validate", help="validation report against the paper (MODEL.md §12)")
    sp.add_argument("inputs", nargs="+", help="ensemble files (twitch, tetanus, isometric, F-V aggregates)")
    sp.add_argument("--targets", required=True, help="targets file (config/validation_targets.yaml)")
    sp.add_argument("--columns", required=True, metavar="JSON",
                    help='report columns: {"<column>": {"<role>": "<condition>", ...}, ...}; files are matched '
                         'by their condition attribute')
    sp.add_argument("--out-md", default=None)
    sp.add_argument("--out-json", default=None)
    sp.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    sp.add_argument("--command-note", default=None, help="command to record in the report (default: this one)")
    sp.set_defaults(func=cmd_validate)

    sp = sub.add_parser("attribution", help="attribution study: paper vs reference, factor by factor (issue 9)")
    sp.add_argument("inputs", nargs="+", help="F-V aggregates, isometric clamps and twitch files of every variant")
    sp.add_argument("--variants", required=True, metavar="JSON",
                    help='{"paper": C, "reference": C, "one_in": {factor: C}, "one_out": {factor: C}} (C: condition)')
    sp.add_argument("--factors", required=True, metavar="JSON",
                    help='{factor: {"settings": {...}, "description": "..."}}')
    sp.add_argument("--fv-frequencies", type=float, nargs="+", required=True, help="F-V frequencies, Hz")
    sp.add_argument("--clamp-frequencies", type=float, nargs="+", required=True, help="length-clamp frequencies, Hz")
    sp.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    sp.add_argument("--resamples", type=int, default=400, help="bootstrap resamples")
    sp.add_argument("--out-json", required=True)
    sp.add_argument("--out-md", required=True)
    sp.add_argument("--out-figure", nargs="+", default=[], help="matrix figure(s): .png, .pdf, .svg")
    sp.add_argument("--command-note", default=None, help="command to record (default: this one)")
    sp.set_defaults(func=cmd_attribution)

    sp = sub.add_parser("bench", help="engine benchmark: one isotonic replicate")
    sp.add_argument("rest", nargs=argparse.REMAINDER)
    sp.set_defaults(func=cmd_bench)

    sp = sub.add_parser("provenance", help="print a file's lineage")
    sp.add_argument("file")
    sp.set_defaults(func=cmd_provenance)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ParameterError, UsageError, ValueError) as exc:
        # ValueError: the library's own checks of its inputs (e.g. a load
        # that leaves no analysis window); the message names the culprit
        print(f"myofiber {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
