"""The fit command: `myofiber fit SPEC.yaml --out DIR` (the library is
myofiber.fit; its figures are myofiber.figures.fit)."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from .common import _command, _sub

FORMATS = ("png", "pdf", "svg")  # as the Morris figures'


def register(sub) -> None:
    text = ("Fit the parameters of a spec file to its targets with optuna (ask and tell), the study stored in "
            "DIR: the same command continues it up to its budget. The best few trials are evaluated again at a "
            "fresh seed; DIR gets fit.json, best.yaml (an overlay file: --overlay DIR/best.yaml), trials.csv, "
            "fit.md and figures.")
    sp = _sub(sub, "fit", "fit parameters to validation targets (docs/fitting.md)", text,
              "myofiber fit spec.yaml --out fit/ --jobs 2")
    sp.add_argument("spec", help="the fit spec (YAML, docs/fitting.md)")
    sp.add_argument("--out", required=True, metavar="DIR", help="the study's directory (created; holds the journal and outputs)")
    sp.add_argument("--jobs", type=int, default=1, metavar="N", help="worker processes evaluating trials")
    sp.add_argument("--trials", type=int, default=None, metavar="N", help="trials to complete (default: the spec's budget)")
    sp.add_argument("--seed", type=int, default=None, metavar="S", help="base seed (default: the spec's)")
    sp.add_argument("--restart", action="store_true", help="discard the study in DIR and start again")
    sp.add_argument("--no-figures", action="store_true", help="skip the figures")
    sp.add_argument("--formats", nargs="+", default=["png"], help="figure formats: png, pdf, svg")
    sp.set_defaults(func=cmd_fit)


class _Progress:
    """A tqdm bar in a terminal; one line per trial otherwise (a job log)."""

    def __init__(self, name, total, initial):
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


def cmd_fit(args) -> int:
    from .. import ensemble as ens
    from ..fit.run import run
    from ..fit.spec import SpecError, load

    def error(msg):
        print(f"myofiber fit: error: {' '.join(str(msg).split())}", file=sys.stderr)
        return 2

    if args.jobs < 1 or args.jobs > (os.cpu_count() or 1):
        return error(f"--jobs must be in [1, {os.cpu_count() or 1}], got {args.jobs}")
    if args.trials is not None and args.trials < 1:
        return error(f"--trials must be >= 1, got {args.trials}")
    if args.seed is not None and args.seed < 0:
        return error(f"--seed must be >= 0, got {args.seed}")
    bad = [f for f in args.formats if f not in FORMATS]
    if bad and not args.no_figures:  # before the study, not after it has run
        return error(f"--formats: {bad[0]!r} is not {', '.join(FORMATS[:-1])} or {FORMATS[-1]}")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return error(f"--out {out}: not a directory")
    try:
        spec = load(args.spec, args.seed)
    except SpecError as exc:
        return error(exc)
    command = _command(args)
    try:
        doc = run(spec, out, args.jobs, args.trials, args.restart, command,
                  progress=lambda total, initial: _Progress(spec.name, total, initial))
        if doc is not None and not args.no_figures:
            from ..figures import fit as fit_figures

            fit_figures.draw(doc, out / "trials.csv", out / "figures", args.formats)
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
