"""The report commands: validate (the validation report), attribution (paper
vs reference, factor by factor) and morris (global sensitivity)."""

from __future__ import annotations

from pathlib import Path

from .common import (UsageError, _check_outputs, _command, _figure_style, _finite, _json_option, _nonneg_int, _sub,
                     _write_texts)


def cmd_validate(args) -> int:
    from .. import io, validation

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
    from .. import attribution, io
    from ..figures.attribution import draw_matrix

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
    style = _figure_style(args.style)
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
        draw_matrix(doc, args.out_figure, style)
    _write_texts(texts)
    return 0


def cmd_morris(args) -> int:
    from .. import io, morris, validation
    from ..figures import morris as morris_figures

    formats = list(dict.fromkeys(args.formats))
    for fmt in formats:
        if fmt not in ("png", "pdf", "svg"):
            raise UsageError(f"--formats: {fmt!r} is not png, pdf or svg")
    outs = [o for o in args.outputs if o not in morris.DERIVED] + list(morris.DERIVED)
    figs = [("--figure-dir", Path(args.figure_dir) / f"{stem}.{fmt}") for stem in morris.figure_names(outs)
            for fmt in formats] if args.figure_dir else []
    _check_outputs(("--out-json", args.out_json), ("--out-md", args.out_md), *figs, inputs=[*args.inputs, args.targets])
    factors = _json_option("--factors", args.factors)
    style = _figure_style(args.style)
    for name in ("resamples", "point_resamples"):
        if getattr(args, name) < 10:
            raise UsageError(f"--{name.replace('_', '-')} must be >= 10, got {getattr(args, name)}")
    if not 0 < args.conf_level < 1:
        raise UsageError(f"--conf-level must be in (0, 1), got {args.conf_level}")
    if args.repeats < 2:
        raise UsageError(f"--repeats must be >= 2 (the noise floor needs two repeats), got {args.repeats}")
    targets = validation.load_targets(args.targets)
    try:
        morris.check_factors(factors)
        morris.required_files(args.outputs, targets, args.frequencies)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    doc = morris.build(args.inputs, args.set_name, factors, args.trajectories, args.levels, args.seed,
                            args.repeats, args.outputs, args.frequencies, targets, n_boot=args.resamples,
                            conf_level=args.conf_level, boot_seed=args.bootstrap_seed,
                            point_boot=args.point_resamples)
    command = _command(args) if args.command_note is None else args.command_note
    doc["provenance"] = io.provenance(None, command, inputs=[str(p) for p in args.inputs], targets=str(args.targets))
    texts = [(args.out_json, morris.to_json(doc, targets)), (args.out_md, morris.to_markdown(doc, command))]
    if args.figure_dir:
        morris_figures.draw(doc, args.figure_dir, formats, style)
    _write_texts(texts)
    return 0


def register(sub) -> None:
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

    sp = _sub(sub, "attribution", "attribution study: paper vs reference, factor by factor (docs/attribution.md)",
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
    sp.add_argument("--style", default="", help="JSON style options of the matrix figure, as for 'figure'")
    sp.add_argument("--command-note", default=None, help="command to record (default: this one)")
    sp.set_defaults(func=cmd_attribution)

    sp = _sub(sub, "morris", "global sensitivity: Morris screening around a figure set (docs/sensitivity.md)",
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
