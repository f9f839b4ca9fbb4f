"""The tools: bench (the engine's speed), export-sbml, crate (RO-Crate of a
run's outputs) and provenance (a file's lineage)."""

from __future__ import annotations

import json
import sys

from .. import checks
from .common import PARAMETER_SETS, UsageError, _add_params, _finite, _nonneg_int, _params, _sub


def cmd_bench(args) -> int:
    from .. import benchmark
    from ..params import ParameterError, resolve

    for name in ("frequency", "load"):
        if not getattr(args, name) > 0:
            raise ParameterError(f"--{name} must be > 0, got {getattr(args, name)!r}")
    if args.repeat < 1:
        raise ParameterError(f"--repeat must be >= 1, got {args.repeat!r}")
    benchmark.run(resolve(args.set), args.frequency, args.load, args.seed, args.repeat)
    return 0


def cmd_provenance(args) -> int:
    from .. import io

    print(json.dumps(io.lineage(args.file), indent=2))
    return 0


def cmd_export_sbml(args) -> int:
    from .. import io

    ps = _params(args)
    checks.frequency(args.frequency, ps, allow_zero=True)
    if args.t_off_ms is not None and not args.t_off_ms > 0:
        raise UsageError(f"--t-off-ms must be > 0, got {args.t_off_ms!r}")
    io.check_outputs([("--out", args.out)], size=1 << 20)
    try:
        from .. import sbml
        text = sbml.build_sbml(ps, args.frequency, args.t_off_ms)
    except ImportError as exc:
        raise UsageError(f"export-sbml needs python-libsbml ({exc.name} is not installed)") from None
    out = io.write_text(args.out, text)
    print(f"export-sbml: {ps.set_name} set, {args.frequency:g} Hz, parameters {ps.hash()} -> {out}",
          file=sys.stderr)
    return 0


def cmd_crate(args) -> int:
    from .. import crate

    out, skipped = crate.build_crate(args.root, args.workflow_dir)
    for link in skipped:
        print(f"crate: skipped {link}: a symbolic link that leaves the root", file=sys.stderr)
    print(f"crate: {args.root} is a Workflow Run RO-Crate -> {out}", file=sys.stderr)
    return 0


def register(sub) -> None:
    sp = _sub(sub, "bench", "engine benchmark: events/s of isotonic replicates, whole and motors alone",
              "One isotonic replicate (activation, then loading) timed per wall and CPU second: events/s of the "
              "whole coupled replicate, of the motors alone (R_active frozen), and their ratio.",
              "myofiber bench --repeat 1")
    sp.add_argument("--set", default="paper", choices=PARAMETER_SETS, help="parameter set")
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
