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


def cmd_validate(args) -> int:
    from pathlib import Path

    from . import validation

    report = validation.build(args.inputs, seed=args.seed)
    command = " ".join(["myofiber"] + sys.argv[1:]) if args.command_note is None else args.command_note
    for path, text in ((args.out_md, validation.to_markdown(report, command)),
                       (args.out_json, validation.to_json(report))):
        if path:
            path = Path(path)
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_name(f".{path.name}.tmp")
            tmp.write_text(text)
            tmp.replace(path)
    if not args.out_md and not args.out_json:
        print(validation.to_markdown(report, command))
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
    sp.add_argument("inputs", nargs="+", help="ensemble files (twitch, tetanus, isometric, isotonic)")
    sp.add_argument("--out-md", default=None)
    sp.add_argument("--out-json", default=None)
    sp.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    sp.add_argument("--command-note", default=None, help="command to record in the report (default: this one)")
    sp.set_defaults(func=cmd_validate)

    sp = sub.add_parser("bench", help="engine benchmark: events/s of isotonic replicates, "
                        "whole and motors alone")
    sp.add_argument("--set", default="paper", help="parameter set (default paper)")
    sp.add_argument("--frequency", type=float, default=40.0, help="Hz (default 40)")
    sp.add_argument("--load", type=float, default=100.0, help="pN (default 100)")
    sp.add_argument("--seed", type=int, default=1, help="seed of the first replicate")
    sp.add_argument("--repeat", type=int, default=3, help="replicates (default 3)")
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
