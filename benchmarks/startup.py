"""Where one job's start-up goes: `myofiber isotonic --replicates 1`, the
smallest simulation job of the workflow, split into its phases.

    python benchmarks/startup.py [--repeats 5] [--json OUT]

Each repeat is a fresh interpreter (as each workflow job is).  Phases, in the
order the CLI meets them, timed by wrapping the functions the CLI calls:

* interpreter: `python -c pass` (the floor no code of ours can lower);
* import: `import myofiber.cli` and the argument parsing;
* parameters: the parameter set's resolution (`cli.common._params`);
* engine import: the protocols, the engine and their Python layers;
* ensemble: the ensemble call, of which
  - simulation: the replicate itself (the engine's own time, as the CLI's
    progress line reports it);
  - the rest: loading the compiled kernels from Numba's cache (and
    importing Numba), compiling the protocol;
* write: writing the NetCDF file (netCDF4; xarray too before 2026-12-24);
* the interpreter's exit: from the exit handlers to the process's end;
* the process's whole wall time, measured from outside.

The median over the repeats is printed per phase.  Run it on a quiet
machine, with b1752cd's `myofiber bench` beside it (README)."""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DRIVER = r"""
import json, sys, time
t = {}
t0 = time.perf_counter()
import myofiber.cli as cli
from myofiber.cli import common, simulations
t["import"] = time.perf_counter() - t0
sim = []

def timed(owner, name, key):
    fn = getattr(owner, name)
    def wrapper(*a, **k):
        s = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            t[key] = t.get(key, 0.0) + time.perf_counter() - s
    setattr(owner, name, wrapper)

timed(simulations, "_params", "parameters")
timed(simulations, "_write_ensemble", "write")
s = time.perf_counter()
import myofiber.protocols.paper as paper  # the command imports it: the engine and its Python layer
t["engine_import"] = time.perf_counter() - s
# what the command calls: the Record builder (from 2026-12-24 on), else the Dataset one
_name = "isotonic_record" if hasattr(paper, "isotonic_record") else "isotonic_ensemble"
_ens = getattr(paper, _name)
def ensemble(*a, progress=None, **k):
    def prog(i, row, seconds):
        sim.append(seconds)
        if progress is not None:
            progress(i, row, seconds)
    s = time.perf_counter()
    try:
        return _ens(*a, progress=prog, **k)
    finally:
        t["ensemble"] = time.perf_counter() - s
setattr(paper, _name, ensemble)
import atexit
def report():  # at the exit handlers: after the command, before the interpreter's exit
    t["simulation"] = sum(sim)
    print(json.dumps({"exit_stamp": time.time(), **t}), flush=True)  # the parent checks the exit code
atexit.register(report)
if hasattr(cli, "run"):  # the console script's own exit (commits from 2026-12-21 on)
    cli.run()
sys.exit(cli.main(sys.argv[1:]))
"""


def one(out: Path) -> dict:
    args = ["isotonic", "--frequency", "40", "--load-pN", "100", "--replicates", "1", "--jobs", "1",
            "--seed", "1", "--out", str(out)]
    s = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", DRIVER, *args], capture_output=True, text=True)
    wall, end = time.perf_counter() - s, time.time()
    if p.returncode != 0:
        sys.exit(f"startup: the job failed: {p.stderr.strip().splitlines()[-1:]}")
    rec = json.loads(p.stdout.strip().splitlines()[-1])
    rec["process"] = wall
    rec["exit"] = end - rec.pop("exit_stamp")  # the interpreter's exit, as the parent sees it end
    return rec


def interpreter() -> float:
    s = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    return time.perf_counter() - s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--json", help="write the medians here too")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as d:
        one(Path(d) / "warm.nc")  # a first run may compile the kernels into the cache: not start-up
        runs = [one(Path(d) / f"r{i}.nc") for i in range(a.repeats)]
    floor = statistics.median(interpreter() for _ in range(a.repeats))
    med = {k: statistics.median(r[k] for r in runs) for k in ("import", "engine_import", "parameters", "ensemble",
                                                              "simulation", "write", "exit", "process")}
    rows = [
        ("interpreter (python -c pass)", floor),
        ("import myofiber.cli, parse", med["import"]),
        ("parameter resolution", med["parameters"]),
        ("engine import (protocols, engine, numpy layers)", med["engine_import"]),
        ("cached kernels' load, protocol compile", med["ensemble"] - med["simulation"]),
        ("simulation (one replicate)", med["simulation"]),
        ("dataset and NetCDF write", med["write"]),
    ]
    rows.append(("interpreter exit", med["exit"]))
    accounted = sum(v for _, v in rows)
    rows.append(("other (unwrapped code: pre-run checks, the summary line)", med["process"] - accounted))
    print(f"| phase | median s ({a.repeats} runs) |\n|---|---|")
    for name, v in rows:
        print(f"| {name} | {v:.3f} |")
    print(f"| **process wall** | **{med['process']:.3f}** |")
    print(f"| start-up (process wall - simulation) | {med['process'] - med['simulation']:.3f} |")
    if a.json:
        Path(a.json).write_text(json.dumps({"interpreter": floor, **med}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
