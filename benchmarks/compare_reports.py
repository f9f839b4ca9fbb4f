"""Two runs' validation reports, or attributions, row by row: did the numbers
move by more than their noise?  The acceptance checks of a changed engine
(benchmarks/NOTES-engine.md):

    python benchmarks/compare_reports.py report OLD.json NEW.json \
        [--pair paper-text=baseline --pair authors-code=reference]
    python benchmarks/compare_reports.py attribution OLD.json NEW.json

`report`: per row of each paired column (NEW's column = OLD's column; by
default the columns of the same name), z = (new - old) / sqrt(sem_new^2 +
sem_old^2) and the sem ratio new / old.  The criteria: |z| <= 3 in all rows
but at most one; a sem more than 15% wider in at most 5 rows and more than
30% wider in none.  Rows without a value or a sem on either side are left
out (so is a sem within round-off of zero); status changes are listed.
Exit 0 when all criteria hold, 1 when one fails (a comparison, not a usage
error).

`attribution`: z per (target, variant) entry of two attribution.json files,
with the counts beyond 2 and 3 that chance gives (4.55% and 0.27%).

The sem of a sem is itself noisy (a bootstrap sem from n replicates has a
relative error near 1/sqrt(2(n - 1)) for a mean, more for a peak location),
so the sem criterion can fail for two runs of the same engine with other
seeds; the ratios' summary (median, the counts narrower by the same
margins, and the geometric mean with its one-sided 95% upper bound over the
rows) tells that from a loss of precision.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys

Z_MAX, Z_BEYOND_ALLOWED = 3.0, 1
WIDE, WIDE_ALLOWED, WIDER = 1.15, 5, 1.30
SEM_ROUNDOFF = 1e-12  # relative to the value: a smaller sem is no sem


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _spread(row: dict) -> bool:
    """A sem above round-off of the value: reports made before the bootstrap
    gave draws without spread a sem of 0 carry ~1e-17 there (a statistic on
    a grid, such as a motor-unit bound)."""
    return row["sem"] > SEM_ROUNDOFF * abs(row["value"])


def _load(path: str) -> dict:
    try:
        with open(path) as fh:
            return json.load(fh)
    except (OSError, ValueError) as exc:
        raise SystemExit(f"compare_reports: {path}: {exc}") from None


def report_rows(old: dict, new: dict, pairs: dict[str, str]) -> tuple[list[dict], list[tuple]]:
    """The rows with a value and a positive sem on both sides, and the status
    changes, for each NEW column paired with an OLD one."""
    rows, changes = [], []
    for nc, oc in pairs.items():
        for side, doc, col in (("new", new, nc), ("old", old, oc)):
            if col not in doc.get("columns", {}):
                raise SystemExit(f"compare_reports: the {side} report has no column {col!r}")
        orow = {r["id"]: r for r in old["columns"][oc]["rows"]}
        for r in new["columns"][nc]["rows"]:
            o = orow.get(r["id"])
            if o is None:
                continue
            if r.get("status") != o.get("status"):
                changes.append((nc, r["id"], o.get("status"), r.get("status")))
            vals = (r.get("value"), r.get("sem"), o.get("value"), o.get("sem"))
            if not all(_number(v) for v in vals) or not (_spread(o) and _spread(r)):
                continue
            z = (r["value"] - o["value"]) / math.hypot(r["sem"], o["sem"])
            rows.append({"column": nc, "id": r["id"], "old": o["value"], "old_sem": o["sem"],
                         "new": r["value"], "new_sem": r["sem"], "z": z, "ratio": r["sem"] / o["sem"]})
    return rows, changes


def column_pairs(ap: argparse.ArgumentParser, given: list[str], old: dict, new: dict) -> dict[str, str]:
    """NEW column -> OLD column from the --pair NEW=OLD arguments (a malformed
    one is a usage error); without any, the columns both reports have."""
    pairs = {}
    for p in given:
        nc, sep, oc = p.partition("=")
        if not sep or not nc or not oc:
            ap.error(f"--pair wants NEW=OLD, got {p!r}")
        pairs[nc] = oc
    return pairs or {c: c for c in new.get("columns", {}) if c in old.get("columns", {})}


def report_verdict(rows: list[dict]) -> dict:
    beyond = [x for x in rows if abs(x["z"]) > Z_MAX]
    wide = [x for x in rows if x["ratio"] > WIDE]
    wider = [x for x in rows if x["ratio"] > WIDER]
    ratios = [x["ratio"] for x in rows]
    logs = [math.log(r) for r in ratios]
    # the geometric mean of the sem ratios and its one-sided 95% upper bound
    # (t over the rows): a loss of precision moves the whole distribution,
    # where the noise of each sem spreads it both ways
    g_mean = g_high = math.nan
    if len(logs) >= 2:
        from scipy import stats

        m, se = statistics.fmean(logs), statistics.stdev(logs) / math.sqrt(len(logs))
        g_mean, g_high = math.exp(m), math.exp(m + stats.t.ppf(0.95, len(logs) - 1) * se)
    return {
        "rows": len(rows), "beyond": len(beyond), "wide": len(wide), "wider": len(wider),
        "narrow": sum(r < 1 / WIDE for r in ratios), "narrower": sum(r < 1 / WIDER for r in ratios),
        "median_ratio": statistics.median(ratios) if ratios else math.nan,
        "geomean_ratio": g_mean, "geomean_ratio_upper95": g_high,
        "values_ok": len(beyond) <= Z_BEYOND_ALLOWED,
        "sems_ok": len(wide) <= WIDE_ALLOWED and not wider,
    }


def attribution_z(old: dict, new: dict) -> list[tuple]:
    """(z, key, old value, new value) per (target, variant) entry on both sides."""
    def entries(doc):
        out = {}
        for r in doc.get("rows", []):
            for k in ("paper", "reference"):
                out[(r["target"], k)] = r[k]
            for grp in ("one_in", "one_out"):
                for f, e in r[grp].items():
                    out[(r["target"], grp, f)] = e
        return out
    o, n = entries(old), entries(new)
    zs = []
    for k, a in o.items():
        b = n.get(k)
        if b is None or not all(_number(x.get(f)) for x in (a, b) for f in ("value", "sem")):
            continue
        if a["sem"] > 0 and b["sem"] > 0:
            zs.append(((b["value"] - a["value"]) / math.hypot(a["sem"], b["sem"]), k, a["value"], b["value"]))
    return sorted(zs, key=lambda x: -abs(x[0]))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="what", required=True)
    rp = sub.add_parser("report", help="two validation reports (report.json)")
    rp.add_argument("old")
    rp.add_argument("new")
    rp.add_argument("--pair", action="append", default=[], metavar="NEW=OLD",
                    help="compare NEW's column with OLD's (default: the columns both have)")
    at = sub.add_parser("attribution", help="two attribution.json files")
    at.add_argument("old")
    at.add_argument("new")
    a = ap.parse_args(argv)
    old, new = _load(a.old), _load(a.new)
    if a.what == "attribution":
        zs = attribution_z(old, new)
        n = len(zs)
        print(f"{n} entries; |z| > 2: {sum(abs(z[0]) > 2 for z in zs)} (chance: {0.0455 * n:.0f}); "
              f"|z| > 3: {sum(abs(z[0]) > 3 for z in zs)} (chance: {0.0027 * n:.1f})")
        for z, k, va, vb in zs[:6]:
            print(f"  z {z:+.2f}  {k}: {va:.4g} -> {vb:.4g}")
        return 0
    pairs = column_pairs(ap, a.pair, old, new)
    rows, changes = report_rows(old, new, pairs)
    if not rows:
        print("compare_reports: no row has a value and a sem on both sides", file=sys.stderr)
        return 1
    v = report_verdict(rows)
    print(f"{v['rows']} rows with a value and a sem on both sides")
    print(f"|z| > {Z_MAX:g}: {v['beyond']} (allowed {Z_BEYOND_ALLOWED}); max |z| {max(abs(x['z']) for x in rows):.2f}")
    print(f"sem > {WIDE}x: {v['wide']} (allowed {WIDE_ALLOWED}); > {WIDER}x: {v['wider']} (allowed 0); "
          f"< 1/{WIDE}: {v['narrow']}, < 1/{WIDER}: {v['narrower']}; median ratio {v['median_ratio']:.3f}")
    print(f"sem ratio, geometric mean over the rows: {v['geomean_ratio']:.3f} "
          f"(one-sided 95% upper bound {v['geomean_ratio_upper95']:.3f}; not one of the criteria)")
    for x in sorted(rows, key=lambda x: -abs(x["z"]))[:8]:
        print(f"  z {x['z']:+.2f}  sem x{x['ratio']:.3f}  {x['column']} {x['id']}: "
              f"{x['old']:.5g} +- {x['old_sem']:.3g} -> {x['new']:.5g} +- {x['new_sem']:.3g}")
    for x in rows:
        if x["ratio"] > WIDE:
            print(f"  wider: sem x{x['ratio']:.3f}  {x['column']} {x['id']}")
    print(f"status changes: {len(changes)}")
    for c in changes:
        print("  ", *c)
    ok = v["values_ok"] and v["sems_ok"]
    print("PASS" if ok else "FAIL" + ("" if v["values_ok"] else " (values)") + ("" if v["sems_ok"] else " (sems)"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
