"""`myofiber fit SPEC.yaml --out DIR`: the command (register + cmd_fit)."""

from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path


def register(sub) -> None:
    import argparse
    import textwrap

    class Formatter(argparse.ArgumentDefaultsHelpFormatter, argparse.RawDescriptionHelpFormatter):
        def _get_help_string(self, action):  # no "(default: None)"
            d = action.default
            if d is None or d is False or action.required or "default" in (action.help or ""):
                return action.help
            return super()._get_help_string(action)

    text = ("Fit the parameters of a spec file to its targets with optuna (ask and tell), the study stored in "
            "DIR: the same command continues it up to its budget. The best few trials are evaluated again at a "
            "fresh seed; DIR gets fit.json, best.yaml (an overlay file: --overlay DIR/best.yaml), trials.csv, "
            "fit.md and figures.")
    sp = sub.add_parser("fit", help="fit parameters to validation targets (docs/fitting.md)",
                        formatter_class=Formatter,
                        description=f"{textwrap.fill(text, 79)}\n\nexample:\n  myofiber fit spec.yaml --out fit/ "
                                    "--jobs 2")
    sp.add_argument("spec", help="the fit spec (YAML, docs/fitting.md)")
    sp.add_argument("--out", required=True, metavar="DIR", help="the study's directory (created; holds the journal and outputs)")
    sp.add_argument("--jobs", type=int, default=1, metavar="N", help="worker processes evaluating trials")
    sp.add_argument("--trials", type=int, default=None, metavar="N", help="trials to complete (default: the spec's budget)")
    sp.add_argument("--seed", type=int, default=None, metavar="S", help="base seed (default: the spec's)")
    sp.add_argument("--restart", action="store_true", help="discard the study in DIR and start again")
    sp.add_argument("--no-figures", action="store_true", help="skip the figures")
    sp.add_argument("--formats", nargs="+", default=["png"], help="figure formats")
    sp.set_defaults(func=cmd_fit)


class _Progress:
    """A tqdm bar in a terminal; one line per trial otherwise (a job log)."""

    def __init__(self, total, initial, name):
        self.bar = None
        if sys.stderr.isatty():
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, initial=initial, desc=f"fit {name}", file=sys.stderr, unit="trial")
        self.best = None
        self.t0 = time.perf_counter()

    def __call__(self, number, point, res):
        self.best = res["objective"] if self.best is None else min(self.best, res["objective"])
        if self.bar is not None:
            self.bar.set_postfix(best=f"{self.best:.3g}")
            self.bar.update()
        else:
            pts = ", ".join(f"{k} {v:.4g}" for k, v in point.items())
            print(f"fit: trial {number}: objective {res['objective']:.4g} ({pts}); best so far {self.best:.4g}; "
                  f"{time.perf_counter() - self.t0:.0f} s", file=sys.stderr, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _write(path: Path, text: str) -> None:
    from .. import io

    tmp = io.temp_path(path)
    try:
        tmp.write_text(text)
        tmp.replace(path)
    finally:
        tmp.unlink(missing_ok=True)


def run(spec, out: Path, jobs: int = 1, trials: int | None = None, restart: bool = False, command: str = "",
        figures: bool = True, formats=("png",), quiet: bool = False) -> dict | None:
    """The whole fit: the study, the re-evaluation, the outputs.  Returns
    the fit document, or None when other workers still run trials (their
    last one writes the outputs)."""
    from .. import io
    from . import report
    from . import study as st

    budget = spec.trials if trials is None else trials
    with st._Guard() as guard:
        s = st.open_study(spec, out, restart)
        st._fail_stale(s, guard)
        done, _ = st._count(s)
        s.sampler = st.sampler(spec, len(done))
        prog = None if quiet else _Progress(budget, min(len(done), budget), spec.name)
        try:
            st.optimize(spec, s, out, budget, jobs, prog, guard)
        finally:
            prog and prog.close()
        with st._locked(out / st.LOCK):
            done, running = st._count(s)
            if running or len(done) < budget:
                return None
            cands = st.reevaluate(spec, s, jobs, guard, _boot(spec))
            unc = st.uncertainty(spec, done, cands)
            best = min(cands, key=lambda c: (c["objective"], c["trial"]))
            text, ps = st.best_overlay(spec, best["point"])
            failed = sum(t.state.name == "FAIL" for t in s.get_trials(deepcopy=False))
            prov = io.provenance(ps, command or "myofiber.fit", spec_sha256=spec.hash(), spec_text=spec.text,
                                 spec_path=str(spec.path))
            prov = {k: v for k, v in prov.items() if k != "parameters"}
            prov["software_versions"] = json.loads(prov["software_versions"])
            prov["parameter_recipe"] = json.loads(prov["parameter_recipe"])
            doc = report.document(spec, done, failed, cands, unc, prov, budget)
            outputs = {"fit.json": report.to_json(doc), "trials.csv": report.trials_csv(spec, done),
                       "fit.md": report.to_markdown(doc, command)}
            # best.yaml: written to a temp name, checked to reproduce the best point, then renamed
            tmp = io.temp_path(out / "best.yaml")
            try:
                tmp.write_text(text)
                st.check_overlay_file(tmp, spec, ps)
                with guard.write():
                    for name, body in outputs.items():
                        _write(out / name, body)
                    tmp.replace(out / "best.yaml")
            finally:
                tmp.unlink(missing_ok=True)
    if figures:
        from .. import fit_figures

        fit_figures.draw(doc, out / "trials.csv", out / "figures", formats)
    return doc


def _boot(spec) -> int:
    from .. import validation as val

    return int(val.load_targets(spec.targets_file).get("bootstrap", {}).get("resamples", val.N_BOOT))


def cmd_fit(args) -> int:
    import shlex

    from .. import ensemble as ens
    from .spec import SpecError, load

    def error(msg):
        print(f"myofiber fit: error: {' '.join(str(msg).split())}", file=sys.stderr)
        return 2

    if args.jobs < 1 or args.jobs > (os.cpu_count() or 1):
        return error(f"--jobs must be in [1, {os.cpu_count() or 1}], got {args.jobs}")
    if args.trials is not None and args.trials < 1:
        return error(f"--trials must be >= 1, got {args.trials}")
    if args.seed is not None and args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return error(f"--out {out}: not a directory")
    try:
        spec = load(args.spec, args.seed)
    except SpecError as exc:
        return error(exc)
    command = shlex.join(getattr(args, "argv", None) or ["myofiber", "fit", args.spec, "--out", args.out])
    try:
        doc = run(spec, out, args.jobs, args.trials, args.restart, command, not args.no_figures, args.formats)
    except SpecError as exc:
        return error(exc)
    except ens.Terminated as exc:
        print(f"myofiber fit: terminated by {exc}; the study in {out} is kept (its running trials "
              "marked failed): run the same command to continue", file=sys.stderr)
        return 128 + int(exc.signum)
    except KeyboardInterrupt:
        print(f"myofiber fit: interrupted; the study in {out} is kept", file=sys.stderr)
        return 130
    if doc is None:
        print(f"myofiber fit: trials of other workers still run; the last one writes {out}/fit.json",
              file=sys.stderr)
        return 0
    b = doc["best"]
    print(f"myofiber fit: {doc['trials']['completed']} trials; best trial {b['trial']}, objective "
          f"{b['objective']:.4g}; every target met: {'yes' if b['all_met'] else 'no'} -> {out}/fit.json, "
          f"{out}/best.yaml", file=sys.stderr)
    return 0
