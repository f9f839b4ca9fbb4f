"""Where a workflow run's time went, per rule family: the table of the README's
"Measured full run".

    python benchmarks/dag_profile.py results [--wall SECONDS] [--cores 2]

Reads every job's Snakemake benchmark file (`<root>/benchmarks/**.tsv`: wall
seconds `s` and `cpu_time`, the job's processes included) and its log
(`<root>/logs/**.log`, the same path), where a simulation command prints one
line per replicate with the replicate's own seconds.  Per family (the first
folder under benchmarks/, with a figure's or protocol's `.fig`/`.plot` jobs
apart):

* jobs, CPU seconds and their share of the run's CPU;
* the wall seconds the family's jobs took together, and that over the cores
  as a share of the run's wall time (`--wall`, the whole `snakemake` command's);
* simulation: the replicates' own seconds (zero for a job that simulates
  nothing: the excitation ODE and the gathers count as "the rest"), and
  start-up and the rest as a share of the family's job wall time (Python
  and the packages' imports, the cached kernels' load, the parameters, the
  protocol, the NetCDF write).

A replicate's seconds are wall seconds of one worker process, so the rest
is set against wall time, not CPU: on a loaded machine both stretch alike.
A job whose replicates ran on w processes shows about w replicate-seconds
per second of wall; w is taken as the smallest whole number that keeps
its replicates' seconds within w times its wall.  Snakemake's `cpu_time`
samples the job's processes, so it can miss short-lived workers."""

from __future__ import annotations

import argparse
import csv
import math
import re
import sys
from collections import defaultdict
from pathlib import Path

REPLICATE = re.compile(r"replicate \d+/\d+ \(seed [^)]*\): ([0-9.]+) s")


def family(rel: Path) -> str:
    parts = rel.parts
    fam = parts[0] if len(parts) > 1 else rel.stem
    for kind in (".plot", ".fig"):
        if rel.name.endswith(kind + ".tsv"):
            return f"{fam} ({'plot' if kind == '.plot' else 'data'})"
    if fam == "figures":
        return "figures (data)"
    return fam


def simulated_seconds(log: Path) -> float:
    if not log.is_file():
        return 0.0
    return sum(float(m.group(1)) for m in REPLICATE.finditer(log.read_text(errors="replace")))


def profile(root: Path) -> dict:
    fams: dict = defaultdict(lambda: {"jobs": 0, "cpu": 0.0, "wall": 0.0, "sim": 0.0, "busy": 0.0})
    bench = root / "benchmarks"
    for tsv in sorted(bench.rglob("*.tsv")):
        rel = tsv.relative_to(bench)
        with tsv.open() as fh:
            rows = list(csv.DictReader(fh, delimiter="\t"))
        if not rows:
            continue
        row = rows[-1]
        f = fams[family(rel)]
        f["jobs"] += 1
        f["wall"] += float(row["s"])
        f["cpu"] += float(row.get("cpu_time") or 0.0)
        sim = simulated_seconds((root / "logs" / rel).with_suffix(".log"))
        wall = float(row["s"])
        workers = max(1, math.ceil(sim / wall - 1e-9)) if wall > 0 else 1
        f["sim"] += sim
        f["busy"] += wall * workers  # the wall seconds its processes had
    return dict(fams)


def table(fams: dict, wall: float | None, cores: int) -> str:
    cpu_all = sum(f["cpu"] for f in fams.values()) or 1.0
    head = ("| family | jobs | CPU s | share of CPU | job wall s | share of run wall | simulation s | "
            "start-up and rest, share of its wall |")
    lines = [head, "|" + "---|" * 8]
    order = sorted(fams.items(), key=lambda kv: -kv[1]["cpu"])
    tot = {"jobs": 0, "cpu": 0.0, "wall": 0.0, "sim": 0.0, "busy": 0.0}
    for name, f in order:
        for k in tot:
            tot[k] += f[k]
        lines.append(_row(name, f, cpu_all, wall, cores))
    lines.append(_row("**all**", tot, cpu_all, wall, cores))
    return "\n".join(lines)


def _row(name, f, cpu_all, wall, cores):
    share_wall = f"{f['wall'] / cores / wall:.0%}" if wall else "-"
    rest = f"{(f['busy'] - f['sim']) / f['busy']:.0%}" if f["busy"] > 0 else "-"
    return (f"| {name} | {f['jobs']} | {f['cpu']:.0f} | {f['cpu'] / cpu_all:.0%} | {f['wall']:.0f} | {share_wall} | "
            f"{f['sim']:.0f} | {rest} |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="the run's output root (config output_root)")
    ap.add_argument("--wall", type=float, help="the whole snakemake command's wall seconds")
    ap.add_argument("--cores", type=int, default=2)
    a = ap.parse_args(argv)
    if not (a.root / "benchmarks").is_dir():
        print(f"dag_profile: {a.root}/benchmarks: no such directory (run the workflow first)", file=sys.stderr)
        return 2
    print(table(profile(a.root), a.wall, a.cores))
    return 0


if __name__ == "__main__":
    sys.exit(main())
