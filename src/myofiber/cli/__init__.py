"""The `myofiber` command line.  Thin: parses, resolves parameters, calls the
library, writes a NetCDF with provenance.  Bad input exits with status 2 and
a one-line message naming the culprit, writes nothing, and prints no
traceback; an interrupt exits with 130 (docs/reliability.md).

One module per command family, each with `register(subparsers)`:
`simulations`, `figures`, `reports`, `tools` and `fit`; `common` holds the
option groups and what the commands share.  The checks made before a run are
the library's (myofiber.checks, shared with the Python API and the workflow's
plan): their ValueError is the exit 2 and one line of `main`.
Importing this package loads neither NumPy's dependants (xarray, Numba)
nor matplotlib: each command imports what it needs when it runs, so
`myofiber --help` and every job start quickly."""

from __future__ import annotations

import argparse
import os
import sys
import time

from .. import __version__
from . import figures, fit, reports, simulations, tools
from .common import UsageError, _Formatter, _sub

__all__ = ["main", "build_parser", "batch_commands", "UsageError"]

# the BLAS thread counts the command sets when the user has not (`run`)
BLAS_THREADS = ("OPENBLAS_NUM_THREADS",)
# the families in the order of `myofiber --help`
FAMILIES = (simulations, figures, reports, tools, fit)


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="myofiber", formatter_class=_Formatter,
                                 description="Energetics of a single muscle fibre (Xu & Chen 2026): "
                                             "simulations, figure data, figures, validation.",
                                 epilog="Bad input exits with status 2 and a one-line message; an "
                                        "interrupt exits with 130. See docs/reliability.md.")
    ap.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for family in FAMILIES:
        family.register(sub)
    _register_batch(sub)
    return ap


# ---- myofiber batch: several commands in one process (it runs the others, so it lives here)
THEN = "--then"  # the separator of `myofiber batch`'s commands


def batch_commands(tokens) -> list[argparse.Namespace]:
    """The commands of `myofiber batch` (its arguments split at --then),
    parsed by one parser before any runs, so that a mistake in the last one
    stops the batch before the first writes anything."""
    commands, cur = [], []
    for tok in list(tokens) + [THEN]:
        if tok != THEN:
            cur.append(tok)
            continue
        if not cur:
            raise UsageError(f"batch: an empty command (nothing before or after a {THEN})")
        if cur[0] == "batch":
            raise UsageError("batch: a batch cannot hold another batch")
        commands.append(cur)
        cur = []
    parser = build_parser()
    return [_parse(parser, cmd) for cmd in commands]  # a bad one exits 2 with argparse's message


def cmd_batch(args) -> int:
    commands = batch_commands(args.commands)
    for i, cmd in enumerate(commands):
        rc = _dispatch(cmd)
        if rc != 0:
            if i + 1 < len(commands):
                print(f"myofiber batch: command {i + 1} of {len(commands)} ({cmd.command}) exited {rc}; "
                      f"the {len(commands) - i - 1} after it did not run", file=sys.stderr)
            return rc
    return 0


def _register_batch(sub) -> None:
    sp = _sub(sub, "batch", "run several commands in one process, one after the other",
              "Each command runs as it would alone and writes the same file (its own command line in its "
              "history), but the interpreter, the libraries and the compiled kernels load once: a job of "
              "several short runs saves a start-up per run. Commands are separated by --then; all are "
              "parsed before the first runs; the batch stops at the first that fails, with its exit code.",
              "myofiber batch isotonic --frequency 20 --out f20.nc --then isotonic --frequency 40 --out f40.nc")
    sp.add_argument("commands", nargs=argparse.REMAINDER, metavar="COMMAND ...",
                    help=f"a myofiber command and its arguments; {THEN} starts the next")
    sp.set_defaults(func=cmd_batch)


def _one_line(text) -> str:
    return " ".join(str(text).split()) or "(no message)"


def _error(command, text) -> int:
    print(f"myofiber {command}: error: {_one_line(text)}", file=sys.stderr)
    return 2


def _parse(parser, argv) -> argparse.Namespace:
    args = parser.parse_args(argv)
    args.argv = ["myofiber", *argv]  # the real command line, for the files' history
    return args


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    return _dispatch(_parse(build_parser(), argv))


def _dispatch(args) -> int:
    """Run a parsed command: its exit code, bad input as exit 2 and one line."""
    from concurrent.futures import BrokenExecutor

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
    except _input_errors() as exc:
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


def run() -> None:
    """The `myofiber` command: `main`, then an exit that skips the
    interpreter's teardown of its modules, about 0.3 s of a simulation job
    once Numba, SciPy and xarray are loaded (benchmarks/startup.py).  The
    exit handlers still run and the streams are flushed first; with another
    thread alive the ordinary exit is kept, which waits for it."""
    import atexit
    import threading

    # no command calls a BLAS of any size, but each OpenBLAS that NumPy and
    # SciPy load starts a thread for every further core, which spins before it
    # sleeps: about 0.13 s of CPU per process, taken from the job beside it.
    # A value the user set is kept.
    for var in BLAS_THREADS:
        os.environ.setdefault(var, "1")
    rc = main()
    if threading.active_count() > 1 or not hasattr(atexit, "_run_exitfuncs"):
        sys.exit(rc)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe: nothing more can reach it
            pass
    os._exit(rc)


def _input_errors() -> tuple:
    """The library's bad-input errors, from the modules this run loaded
    (one not loaded raised none; importing it here would cost start-up)."""
    errors = [UsageError]
    for module, name in (("myofiber.params", "ParameterError"), ("myofiber.io", "InputError"),
                         ("myofiber.yamlio", "YAMLInputError")):
        if module in sys.modules:
            errors.append(getattr(sys.modules[module], name))
    return tuple(errors)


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
