"""How likely is an engine of unchanged precision to pass the sem criterion
of `compare_reports.py report` (at most 5 rows with a sem more than 15%
wider than the old report's, none more than 30% wider), and how many more
replicates would it need?

    python benchmarks/sem_criterion.py OLD.json SAME1.json SAME2.json [...] \
        --pair paper-text=baseline --pair authors-code=reference

OLD is the report the criterion compares with; SAME1, SAME2, ... are full
reports of one engine with other seeds (the same replicate counts).  Each
row's sampling spread of log(sem), sigma_i, is estimated from all the
reports together (their log sems' variance about each report's own mean
shift, so a uniform change of precision between the engines does not count
as noise).  Then, for replicate counts scaled by c (the sem by 1/sqrt(c),
its own relative noise by 1/sqrt(c) too), the Monte Carlo draws

    log ratio_i = -log(c)/2 + sigma_i Z_new / sqrt(c) - sigma_i Z_old

and counts the draws that pass.  "Unconditional" draws Z_old as well: the
chance that the criterion, as a procedure, passes an engine of the old
precision.  "Given OLD" keeps OLD's sems as they came out and takes each
row's true sem from the SAME reports (their geometric mean): the chance for
this comparison.  A property of the criterion, not of any engine.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_reports import WIDE, WIDE_ALLOWED, WIDER, _load, column_pairs, report_rows  # noqa: E402


def log_sems(old: dict, same: list[dict], pairs: dict[str, str]) -> tuple[list, np.ndarray]:
    """The (column, id) keys and the (rows, 1 + len(same)) log sems of the
    rows that have a value and a sem in every report (OLD first); SAME's
    columns are NEW's names."""
    tables = []
    for doc in same:
        rows, _ = report_rows(old, doc, pairs)
        tables.append({(r["column"], r["id"]): (r["old_sem"], r["new_sem"]) for r in rows})
    keys = sorted(set.intersection(*(set(t) for t in tables)))
    if not keys:
        raise SystemExit("sem_criterion: no row has a value and a sem in every report")
    return keys, np.log([[tables[0][k][0]] + [t[k][1] for t in tables] for k in keys])


def spread(logs: np.ndarray, prior_dof: float = 0.0) -> np.ndarray:
    """Per-row sigma of log(sem): the residuals after each report's mean
    shift (a uniform precision change), pooled over the reports of a row.
    With few reports each row's estimate has few degrees of freedom, and the
    largest of many such estimates overstates its row's spread; prior_dof > 0
    shrinks each variance towards the rows' median with that weight."""
    res = logs - logs.mean(axis=0, keepdims=True)
    res -= res.mean(axis=1, keepdims=True)
    dof = logs.shape[1] - 1 - (logs.shape[1] - 1) / logs.shape[0]
    var = (res ** 2).sum(axis=1) / dof
    var = (dof * var + prior_dof * np.median(var)) / (dof + prior_dof)
    return np.sqrt(var)


def pass_rate(log_ratio: np.ndarray) -> float:
    """Share of draws (rows along axis 1) that meet the criterion."""
    wide = (log_ratio > math.log(WIDE)).sum(axis=1)
    wider = (log_ratio > math.log(WIDER)).sum(axis=1)
    return float(np.mean((wide <= WIDE_ALLOWED) & (wider == 0)))


def simulate(logs: np.ndarray, sigma: np.ndarray, c, draws: int, rng) -> tuple[float, float]:
    """(unconditional, given OLD) pass rates at replicate counts scaled by c
    (a number, or one per row)."""
    n = sigma.size
    c = np.broadcast_to(np.asarray(c, float), (n,))
    z_new, z_old = rng.standard_normal((draws, n)), rng.standard_normal((draws, n))
    shrink = -0.5 * np.log(c)
    uncond = shrink + sigma * z_new / np.sqrt(c) - sigma * z_old
    true_new = logs[:, 1:].mean(axis=1)
    given = true_new - logs[:, 0] + shrink + sigma * z_new / np.sqrt(c)
    return pass_rate(uncond), pass_rate(given)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("old")
    ap.add_argument("same", nargs="+", help="reports of one engine with other seeds")
    ap.add_argument("--pair", action="append", default=[], metavar="NEW=OLD")
    ap.add_argument("--scale", type=float, nargs="+", default=[1, 1.5, 2, 3, 4, 6, 8],
                    help="replicate counts scaled by these factors")
    ap.add_argument("--fix", action="append", default=[], metavar="TEXT=C",
                    help="rows whose id contains TEXT keep the scale C (e.g. twitch=4)")
    ap.add_argument("--shrink", type=float, default=0.0, metavar="DOF",
                    help="shrink each row's variance towards the median with this many degrees of freedom")
    ap.add_argument("--draws", type=int, default=20000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args(argv)
    if len(a.same) < 2:
        ap.error("give at least two reports of the same engine (other seeds)")
    if any(c <= 0 for c in a.scale) or a.draws < 1 or a.shrink < 0:
        ap.error("--scale values and --draws must be positive, --shrink not negative")
    old, same = _load(a.old), [_load(p) for p in a.same]
    pairs = column_pairs(ap, a.pair, old, same[0])
    fixed = []
    for f in a.fix:
        text, sep, c = f.partition("=")
        try:
            fixed.append((text, float(c)))
        except ValueError:
            ap.error(f"--fix wants TEXT=C, got {f!r}")
        if not sep or not text or fixed[-1][1] <= 0:
            ap.error(f"--fix wants TEXT=C with C > 0, got {f!r}")
    keys, logs = log_sems(old, same, pairs)
    sigma = spread(logs, a.shrink)
    q = np.quantile(sigma, [0.5, 0.9])
    print(f"{logs.shape[0]} rows in all {logs.shape[1]} reports; sigma of log(sem): "
          f"median {q[0]:.3f}, 90th percentile {q[1]:.3f}, largest {sigma.max():.3f}")
    rng = np.random.default_rng(a.seed)
    print(f"{'replicates x':>12} {'pass, unconditional':>20} {'pass, given OLD':>16}")
    for c in a.scale:
        per_row = [next((fc for text, fc in fixed if text in k[1]), c) for k in keys]
        u, g = simulate(logs, sigma, per_row, a.draws, rng)
        print(f"{c:12g} {u:20.3f} {g:16.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
