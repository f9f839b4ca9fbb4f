"""The simulation commands: excitation, isotonic, isometric, series, twitch,
tetanus and simulate.  Each writes one NetCDF with provenance."""

from __future__ import annotations

import math
from pathlib import Path

from .. import checks, limits
from .common import UsageError, _add_ensemble, _add_params, _command, _finite, _params, _progress, _sub


def cmd_excitation(args) -> int:
    from .. import io
    from ..protocols import paper

    ps = _params(args)
    checks.records(args.duration_ms, args.sample_ms)
    checks.frequency(args.frequency, ps, allow_zero=True)
    if args.t_off_ms is not None and args.t_off_ms < 0:
        raise UsageError(f"--t-off-ms must be >= 0, got {args.t_off_ms!r}")
    records = checks.run_size("excitation", ps, frequency_hz=args.frequency, duration_ms=args.duration_ms,
                              sample_ms=args.sample_ms, t_off_ms=args.t_off_ms)
    io.check_outputs([("--out", args.out)], size=limits.NETCDF_OVERHEAD + records * limits.VARIABLE_BYTES * 40)
    ds = paper.excitation_trace(ps, args.frequency, args.duration_ms, args.sample_ms, args.t_off_ms)
    checks.finite_results(ds, [v for v in ds.data_vars], "excitation")
    ds.attrs.update(io.provenance(ps, _command(args), workdir=args.workdir_git, protocol=ds.attrs["protocol"]))
    io.write_netcdf(ds, args.out, command=args.argv)
    return 0


def _write_ensemble(ds, ps, args, progress=None):
    from .. import io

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


def _ensemble_checks(args, ps, work_items, compiled=None):
    from .. import io

    checks.replicates(args.replicates)
    checks.jobs(args.jobs, work_items)
    # `series twitch_control` runs the twitch's record without its spike
    kind = args.command if args.command != "series" else args.protocol.removesuffix("_control")
    records = checks.run_size(kind, ps, compiled, frequency_hz=getattr(args, "frequency", 0.0))
    inputs = [args.protocol] if compiled is not None and Path(args.protocol).is_file() else []
    io.check_outputs([("--out", args.out)], inputs=inputs, size=limits.ensemble_bytes(kind, records, work_items))


def cmd_isotonic(args) -> int:
    from ..protocols import paper

    ps = _params(args)
    checks.frequency(args.frequency, ps)
    checks.loads(args.load_pN)
    _ensemble_checks(args, ps, args.replicates * len(args.load_pN))
    prog = _progress(args, f"isotonic {args.frequency:g} Hz", list(args.load_pN))
    ds = paper.isotonic_record(ps, args.frequency, args.load_pN, args.replicates, args.seed, args.jobs,
                                  progress=prog)
    checks.finite_results(ds, ["velocity"], "isotonic")
    return _write_ensemble(ds, ps, args, prog)


def cmd_isometric(args) -> int:
    from ..protocols import paper

    ps = _params(args)
    checks.frequency(args.frequency, ps)
    _ensemble_checks(args, ps, args.replicates)
    prog = _progress(args, f"isometric {args.frequency:g} Hz")
    ds = paper.isometric_record(ps, args.frequency, args.replicates, args.seed, args.jobs, progress=prog)
    checks.finite_results(ds, ["isometric_force", "force"], "isometric")
    return _write_ensemble(ds, ps, args, prog)


def cmd_series(args) -> int:
    from ..protocols import paper

    ps = _params(args)
    _ensemble_checks(args, ps, args.replicates)
    name = getattr(args, "protocol", None) or args.command
    control = name.endswith("_control") or getattr(args, "no_stimulus", False)
    kind = name.removesuffix("_control")
    prog = _progress(args, name)
    ds = paper.series_record(kind, ps, args.replicates, args.seed, args.jobs, stimulate=not control,
                                progress=prog)
    checks.finite_results(ds, ["force"], name)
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
    from ..protocols import schedule, simulate

    ps = _params(args)
    try:
        spec = schedule.load(args.protocol)
        c = schedule.compile_protocol(spec, ps, _variables(args.var))
        simulate.check_size(c, checks.replicates(args.replicates))
    except schedule.ProtocolError as exc:
        raise UsageError(str(exc)) from None
    _ensemble_checks(args, ps, args.replicates, compiled=c)
    prog = _progress(args, f"protocol {c.name}")
    ds = simulate.simulate(c, ps, args.replicates, args.seed, args.jobs, progress=prog)
    checks.finite_results(ds, ["force"], f"protocol {c.name}")
    return _write_ensemble(ds, ps, args, prog)


def register(sub) -> None:
    sp = _sub(sub, "excitation", "excitation ODE alone (docs/model/excitation.md); Fig. 2",
              "Integrate the excitation ODE (membrane, RyR, calcium, regulatory units) under a "
              "stimulus train and write the states.",
              "myofiber excitation --frequency 40 --duration-ms 500 --out e40.nc")
    _add_params(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (0: none; at most 1000/(100 h_ap[ms]) Hz)")
    sp.add_argument("--duration-ms", type=_finite, required=True, help="length of the run, ms")
    sp.add_argument("--sample-ms", type=_finite, default=0.1, help="record interval, ms (<= the duration)")
    sp.add_argument("--t-off-ms", type=_finite, default=None,
                    help="end of the stimulus train, ms (default: the duration)")
    sp.add_argument("--out", required=True, help="output NetCDF file")
    sp.set_defaults(func=cmd_excitation)

    sp = _sub(sub, "isotonic", "force-velocity ensemble at one frequency (docs/model/protocols.md)",
              "Isotonic (afterloaded) contractions at one stimulation frequency: per load and "
              "replicate the velocity, powers, efficiency and the rest of docs/model/observables.md.",
              "myofiber isotonic --frequency 40 --load-pN 50 100 --replicates 20 --jobs 2 --out fv.nc")
    _add_ensemble(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (> 0; at most 1000/(100 h_ap[ms]) Hz)")
    sp.add_argument("--load-pN", type=_finite, nargs="+", required=True, help="load(s), pN (> 0, distinct)")
    sp.set_defaults(func=cmd_isotonic)

    sp = _sub(sub, "isometric", "isometric steady state (length clamp) at one frequency",
              "Length-clamped fibre at one stimulation frequency: force(t) and the steady isometric force.",
              "myofiber isometric --frequency 40 --replicates 20 --out iso40.nc")
    _add_ensemble(sp)
    sp.add_argument("--frequency", type=_finite, required=True,
                    help="stimulation frequency, Hz (> 0; at most 1000/(100 h_ap[ms]) Hz)")
    sp.set_defaults(func=cmd_isometric)

    from ..protocols import registry

    sp = _sub(sub, "series", "an isometric time series: " + ", ".join(registry.SERIES),
              "Force(t) of a built-in isometric series under a length clamp, per replicate, with summaries: "
              + "; ".join(f"{n}: {registry.entry(n).help}" for n in registry.SERIES) + ".",
              "myofiber series twitch_control --replicates 20 --out control.nc")
    _add_ensemble(sp)
    sp.add_argument("protocol", choices=registry.SERIES, help="the series")
    sp.set_defaults(func=cmd_series)

    for name in ("twitch", "tetanus"):
        text = registry.entry(name).help
        sp = _sub(sub, name, text, f"Force(t) of a {text} under a length clamp, per replicate, with summaries "
                                   f"(the built-in protocol {name}).",
                  f"myofiber {name} --replicates 20 --out {name}.nc")
        _add_ensemble(sp)
        sp.add_argument("--no-stimulus", action="store_true",
                        help="paired control: same pre-stimulation phase, record and seeds, no spike")
        sp.set_defaults(func=cmd_series)

    sp = _sub(sub, "simulate", "run a protocol file (or a built-in protocol) as an ensemble",
              "Run the phases of a protocol file (docs/protocols.md): per replicate and record time the force, "
              "the loaded end's position, R_active, the attached motors and the cumulative ATP, their "
              "summaries, and the observables of the protocol's analysis. Built-in protocols: "
              + ", ".join(f"{e.name} ({e.help})" for e in registry.REGISTRY) + ".",
              "myofiber simulate config/protocols/doublet.yaml --replicates 20 --jobs 2 --out doublet.nc")
    _add_ensemble(sp)
    sp.add_argument("protocol", help="protocol file (.yaml) or the name of a built-in protocol")
    sp.add_argument("--var", action="append", default=[], metavar="NAME=VALUE",
                    help="set a variable of the protocol file, in the unit of its name's suffix (repeatable)")
    sp.set_defaults(func=cmd_simulate)
