"""What every command shares: the usage error, the help formatter, the
option groups (declared once here), parameter resolution, progress lines,
and the all-or-nothing writing of text reports."""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

from .. import limits

MAX_REPLICATES = limits.MAX_REPLICATES
PARAMETER_SETS = limits.PARAMETER_SETS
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
    from ..params import resolve

    base = None if args.config_dir is None else Path(args.config_dir) / "params"
    if base is not None and not (base / "paper.yaml").is_file():
        raise UsageError(f"--config-dir {args.config_dir}: no params/paper.yaml there")
    return resolve(args.set, args.overlay, args.param, base_dir=base)


def _command(args) -> str:
    """The real command line (main's argv, not sys.argv), shell-quoted."""
    import shlex

    return shlex.join(args.argv)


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
        # one write of the whole line: print writes the text and the newline
        # apart, and a SIGTERM between them left the stop message on its line
        sys.stderr.write(f"{self.what}{load} replicate {r + 1}/{self.n} (seed {self.seed}/{r}): "
                         f"{seconds:.2f} s{tail}\n")
        sys.stderr.flush()

    def summary(self, out):
        print(f"{self.what}: {self.total} run(s), {self.slipped} slipped, "
              f"{time.perf_counter() - self.t0:.1f} s wall -> {out}", file=sys.stderr, flush=True)


def _progress(args, what, loads=None):
    return None if sys.stderr.isatty() else _Progress(what, args.replicates, args.seed, loads)


def _figure_style(text: str) -> dict:
    """The --style option of every command that draws: a JSON object that
    passes figures.style.check_style."""
    from ..figures import style as fstyle

    try:
        style = json.loads(text) if text else {}
    except json.JSONDecodeError as exc:
        raise UsageError(f"--style is not valid JSON: {exc}") from None
    if not isinstance(style, dict):
        raise UsageError(f"--style must be a JSON object, got {text!r}")
    try:
        return fstyle.check_style(style)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def _json_option(name: str, text: str):
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise UsageError(f"{name} is not valid JSON: {exc}") from None


def _check_outputs(*pairs, inputs=()) -> None:
    """Before computing: the one output rule (io.check_outputs) for the
    (option, path) pairs of a report's outputs (paths None: not asked for)."""
    from .. import io

    io.check_outputs([(what, p) for what, p in pairs if p], inputs=inputs, size=1 << 20)


def _write_texts(outputs) -> None:
    """Write [(path, text)] atomically (io.write_text); the caller checked
    every output first (_check_outputs): all or nothing."""
    from .. import io

    for path, text in outputs:
        if path:
            io.write_text(path, text)


def _sub(sub, name, help, description, example):
    import textwrap

    return sub.add_parser(name, help=help, description=f"{textwrap.fill(description, 79)}\n\nexample:\n  {example}",
                          formatter_class=_Formatter)


def _add_ensemble(sp: argparse.ArgumentParser) -> None:
    """The options of every ensemble command: the parameters, replicates, seed, jobs, output."""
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
