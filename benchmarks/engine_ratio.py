"""The engine's speed against a reference commit's (b1752cd by default), the
two benches alternately on this machine: the ratio that benchmarks/NOTES-engine.md
and the README quote.

    python benchmarks/engine_ratio.py [--reference b1752cd] [--rounds 4] [--repeat 15]

Each round runs the reference commit's bench (`myofiber.engine.bench_main`,
exported from git into --workdir once) and then this tree's `myofiber bench`,
each in a fresh process with `--repeat` replicates of the benchmark case
(paper set, 40 Hz, 100 pN), and takes each one's median events per wall
second: the reference's over its replicates' lines, this tree's from its
"whole coupled replicate" line.  It prints both and their ratio per round,
then the median of the rounds' ratios.  These machines change speed from one
minute to the next, so only the two benches of one round are compared with
each other; quote a time with the reference's events/s beside it.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = "b1752cd"


def reference_rate(text: str) -> float:
    """Median events/s over the reference bench's replicate lines."""
    rates = [float(m.replace(",", "")) for m in re.findall(r"^replicate \d+:.*?events/s ([\d,]+)", text, re.M)]
    if not rates:
        raise ValueError("no replicate line with events/s in the reference bench's output")
    return statistics.median(rates)


def current_rate(text: str) -> float:
    """Events per wall second of the whole coupled replicate (the median
    `myofiber bench` prints)."""
    m = re.search(r"^events/s, whole coupled replicate\s+([\d,]+)", text, re.M)
    if m is None:
        raise ValueError("no 'events/s, whole coupled replicate' line in `myofiber bench`'s output")
    return float(m.group(1).replace(",", ""))


def _fail(msg: str):
    print(f"engine_ratio: {msg}", file=sys.stderr)
    raise SystemExit(2)


def _last_line(text: str) -> str:
    lines = text.strip().splitlines()
    return lines[-1] if lines else "(no output)"


def export(commit: str, workdir: Path) -> Path:
    """The reference commit's src/ and config/ (its parameter files), exported
    once into workdir/commit; returns its src."""
    dest = workdir / commit
    done = dest / ".exported"
    if not done.exists():
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", commit, "src", "config"], capture_output=True)
        if archive.returncode != 0:
            _fail(f"commit {commit!r} is not in this clone's history ({_last_line(archive.stderr.decode())})")
        dest.mkdir(parents=True, exist_ok=True)
        subprocess.run(["tar", "-x", "-C", str(dest)], input=archive.stdout, check=True)
        done.touch()
    return dest / "src"


def _bench(src: Path, code: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(src)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if out.returncode != 0:
        _fail(f"the bench in {src} failed: {_last_line(out.stderr)}")
    return out.stdout


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reference", default=REFERENCE, help="the commit to compare with (default %(default)s)")
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=15, help="replicates per bench")
    ap.add_argument("--workdir", type=Path, default=Path(tempfile.gettempdir()) / "myofiber-engine-ratio",
                    help="where the reference commit is exported (kept for the next run)")
    a = ap.parse_args(argv)
    if a.rounds < 1 or a.repeat < 1:
        ap.error("--rounds and --repeat must be at least 1")
    ref_src = export(a.reference, a.workdir)
    ref_code = f"from myofiber.engine import bench_main; bench_main(['--repeat', '{a.repeat}'])"
    cur_code = f"from myofiber.cli import main; main(['bench', '--repeat', '{a.repeat}'])"
    # a first run of each compiles or loads its kernels; not timed
    _bench(ref_src, ref_code.replace(f"'{a.repeat}'", "'1'"))
    _bench(ROOT / "src", cur_code.replace(f"'{a.repeat}'", "'1'"))
    ratios = []
    print(f"{'round':>5} {a.reference + ' events/s':>18} {'this tree':>12} {'ratio':>7}")
    for r in range(a.rounds):
        ref = reference_rate(_bench(ref_src, ref_code))
        cur = current_rate(_bench(ROOT / "src", cur_code))
        ratios.append(cur / ref)
        print(f"{r + 1:5d} {ref:18,.0f} {cur:12,.0f} {cur / ref:7.2f}", flush=True)
    print(f"median ratio over {a.rounds} rounds: {statistics.median(ratios):.2f} "
          f"(range {min(ratios):.2f}-{max(ratios):.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
