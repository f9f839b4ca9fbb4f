"""Estimating and scoring the targets, building the report and writing it
(Markdown, JSON)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np

from .bootstrap import COVERAGE, N_BOOT, _nrep, boot_draws, summarize_draws
from .inputs import NotRun, index
from .statistics import STATISTICS, Prepared
from .targets import band_limits, band_text, check_columns, check_roles


@dataclass
class Row:
    id: str
    target: str
    paper: str
    where: str
    band: str
    unit: str = ""
    value: float = math.nan
    sem: float = math.nan
    interval: tuple = (math.nan, math.nan)
    n: int = 0
    bound: str = ""          # "lower" / "upper": the value is a bound, not bracketed
    status: str = "not run"
    note: str = ""
    extra: dict = field(default_factory=dict)


def prepare(target: dict, roles: dict) -> Prepared:
    return STATISTICS[target["statistic"]](target, roles)


def _nrep(arrays):
    return int(min(a.shape[-1] for a in arrays))


def estimate(prep: Prepared, rng, n_boot=N_BOOT, coverage=COVERAGE) -> dict:
    """The point statistic (full dict) plus sem, interval, n, undefined fraction."""
    point = prep.stat(*prep.arrays)
    tags = prep.tags
    value, draws = boot_draws(lambda *a: prep.stat(*a)["value"], prep.arrays, rng, n_boot,
                              None if tags is None else [f"{t}:{a.shape[-1]}" for t, a in zip(tags, prep.arrays)])
    n = _nrep(prep.arrays)
    sem, interval, undefined = summarize_draws(value, draws, n, coverage)
    return dict(point, value=value, sem=sem, interval=interval, n=n, undefined=undefined, draws=draws)


def score(target: dict, est: dict, coverage: float = COVERAGE) -> str:
    """pass / miss / 'not decided ...' / 'reported' for an estimate;
    `coverage`: that of the interval (the targets file's)."""
    v = est["value"]
    lim = band_limits(target.get("band"))
    if lim is None:
        if target.get("check"):
            if "check" not in est or not math.isfinite(v):
                return "miss (undefined)"
            return "pass" if est["check"] else "miss"
        return "reported"
    if not math.isfinite(v):
        return "miss (undefined)"
    lo, hi = lim
    bound = est.get("bound", "")
    if bound == "lower":
        if v > hi:
            return "miss"
        return "pass" if math.isinf(hi) and v >= lo else "not decided (lower bound)"
    if bound == "upper":
        if v < lo:
            return "miss"
        return "pass" if math.isinf(lo) and v <= hi else "not decided (upper bound)"
    if bound:
        return "not decided (not bracketed)"
    if target.get("decide") == "interval":
        a, b = est["interval"]
        if not (math.isfinite(a) and math.isfinite(b)) or est["undefined"] > (1 - coverage) / 2:
            return f"not decided at n = {est['n']}"
        if lo <= a and b <= hi:
            return "pass"
        if b < lo or a > hi:
            return "miss"
        return f"not decided at n = {est['n']}"
    return "pass" if lo <= v <= hi else "miss"


def evaluate(target: dict, roles: dict, rng, n_boot=N_BOOT, coverage=COVERAGE) -> Row:
    row = Row(target["id"], target.get("label", target["id"]), target.get("paper", ""), target.get("where", ""),
              band_text(target.get("band"), target.get("check")), target.get("unit", ""))
    try:
        prep = prepare(target, roles)
    except NotRun as exc:
        row.note = str(exc)
        return row
    est = estimate(prep, rng, n_boot, coverage)
    row.value, row.sem, row.interval, row.n = est["value"], est["sem"], est["interval"], est["n"]
    row.bound = est.get("bound", "")
    row.status = score(target, est, coverage)
    notes = [x for x in (prep.note, est.get("note", "")) if x]
    if est["undefined"] > 0:
        notes.append(f"undefined in {est['undefined']:.0%} of the bootstrap resamples")
    if target.get("decide") == "interval" and math.isfinite(est["interval"][0]):
        notes.append(f"{coverage:.0%} interval [{est['interval'][0]:.1f}, {est['interval'][1]:.1f}] at n = {est['n']}")
    if "hill" in est:
        h = est["hill"]
        notes.append(f"Hill fit at {est['frequency']:g} Hz: a/T0 = {h['a_over_T0']:.3f}, b = {h['b']:.0f} nm/s, "
                     f"Vmax = {h['Vmax']:.0f} nm/s, T0 = {h['T0']:.0f} pN")
    if "baseline_force" in est:
        notes.append(f"baseline {est['baseline_force']:.1f} pN, peak amplitude {est['peak_amplitude']:.1f} pN "
                     f"(mean trace of {est['n']} replicates)")
    if row.status.startswith("miss") and target.get("known_miss"):
        row.status = "miss (known)"
        notes.append(f"known miss: see {target['known_miss']}")
    row.note = "; ".join(notes)
    row.extra = {k: v for k, v in est.items() if k not in ("value", "sem", "interval", "n", "bound", "note", "draws")}
    row.extra["inputs"] = prep.files
    return row


def build(paths, targets: dict, columns: dict, seed: int = 0) -> dict:
    """The report: {"columns": {column: {"rows", "inputs", "roles",
    "parameters_hash"}}, "ignored": [...]}.  Every column starts its
    bootstrap from the same seed."""
    columns = check_columns(columns)
    check_roles(columns, targets)
    idx, ignored = index(paths, columns)
    boot = targets.get("bootstrap", {})
    n_boot, coverage = int(boot.get("resamples", N_BOOT)), float(boot.get("interval", COVERAGE))
    report = {"columns": {}, "ignored": ignored, "seed": seed, "bootstrap": {"resamples": n_boot, "interval": coverage}}
    for col, roles in idx.items():
        rng = np.random.default_rng(seed)
        rows = [evaluate(t, roles, rng, n_boot, coverage) for t in targets["targets"]]
        files = {ds.attrs["_path"]: ds for g in roles.values() for ds in g.values()}
        report["columns"][col] = {
            "rows": rows, "roles": dict(columns[col]), "inputs": sorted(files),
            "parameters_hash": sorted({ds.attrs.get("parameters_hash", "?") for ds in files.values()})}
    return report


def fmt_value(v, se, bound="", unit=""):
    if not math.isfinite(v):
        return "—"
    digits = 3 if abs(v) < 10 else 1
    if bound in ("lower", "upper", "unbracketed"):
        sign = {"lower": "≥", "upper": "≤", "unbracketed": "≈"}[bound]
        u = f" {unit}" if unit and unit != "1" else ""
        return f"{sign} {v:.{digits}f}{u}, not bracketed"
    return f"{v:.{digits}f} ± " + (f"{se:.{digits}f}" if math.isfinite(se) else "n/a")


def _readings(report) -> list[str]:
    """Both readings of 'peak at VB ≈ 0.25': VB and v/Vmax per frequency."""
    lines = []
    for col, c in report["columns"].items():
        vb = [r for r in c["rows"] if r.id.startswith("vb_peak_f") and r.status != "not run"]
        vv = [r for r in c["rows"] if r.id.startswith("vvmax_peak_f") and r.status != "not run"]
        if not vb and not vv:
            continue
        def desc(rows):
            return ", ".join(f"{r.target.rsplit(', ', 1)[-1]} {fmt_value(r.value, r.sem, r.bound)} ({r.status})"
                             for r in rows)
        match = [name for name, rows in (("VB", vb), ("v/Vmax", vv)) if rows and all(r.status == "pass" for r in rows)]
        lines.append(f"* **{col}**: VB: {desc(vb) or 'not run'}; v/Vmax: {desc(vv) or 'not run'}. "
                     + (f"Matches the paper in the {' and the '.join(match)} reading."
                        if match else "Matches neither reading at every frequency."))
    if lines:
        lines = ["## Peak efficiency at “VB ≈ 0.25”: both readings", "",
                 "The paper's Fig. 3e axis is VB = v / 1000 nm/s; the Discussion compares the peak with the",
                 "experimental ≈ 0.2, which experiments report as v/Vmax (Vmax: zero-load velocity of a Hill fit",
                 "of each F-V curve). The peak is the vertex of the parabola through the three highest points of",
                 "the mean efficiency against the mean velocity (not refined at the end of the load grid:",
                 "then it is a bound).", ""] + lines + [""]
    return lines


def to_markdown(report: dict, command: str = "") -> str:
    cols = list(report["columns"])
    lines = ["# Validation report", "",
             "Model against the paper's reported values (docs/model/targets.md; targets in "
             "`config/validation_targets.yaml`).",
             "Values are the model's mean ± sem (bootstrap over replicates, "
             f"{report['bootstrap']['resamples']} resamples); slipped runs are excluded",
             "and counted. “≥ x, not bracketed”: no load of the grid brackets the quantity, x is a bound.",
             "“n/a”: fewer than 2 replicates. Twitch timings are scored only when their "
             f"{report['bootstrap']['interval']:.0%} interval lies",
             "wholly inside or outside the band.", ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    lines += ["Columns: " + "; ".join(f"**{c}** = " + ", ".join(f"{r}: `{k}`" for r, k in
                                                               report["columns"][c]["roles"].items()) for c in cols), ""]
    head = "| target | paper | where | band | " + " | ".join(f"{c} | {c} status" for c in cols) + " |"
    lines += [head, "|" + "---|" * (4 + 2 * len(cols))]
    rows0 = report["columns"][cols[0]]["rows"]
    for i, r0 in enumerate(rows0):
        cells = [r0.target, r0.paper, r0.where, r0.band]
        for c in cols:
            r = report["columns"][c]["rows"][i]
            cells += [fmt_value(r.value, r.sem, r.bound, r.unit), r.status]
        lines.append("| " + " | ".join(cells) + " |")
    lines += [""] + _readings(report)
    for c in cols:
        lines += [f"## Notes: {c}", ""]
        lines += [f"* **{r.target}**: {r.note}" for r in report["columns"][c]["rows"] if r.note]
        lines += ["", f"Parameter hashes: {', '.join(report['columns'][c]['parameters_hash'])}", "",
                  "Inputs: " + ", ".join(f"`{p}`" for p in report["columns"][c]["inputs"]), ""]
    lines += ["## Ignored inputs", ""]
    lines += [f"* `{x['file']}`: {x['reason']}" for x in report["ignored"]] or ["None."]
    lines.append("")
    return "\n".join(lines)


def _clean(x):
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return _clean(x.item())
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    return x


def to_json(report: dict, provenance: dict | None = None) -> str:
    """Strict JSON (NaN -> null)."""
    doc = {"columns": {c: dict(v, rows=[r.__dict__ for r in v["rows"]]) for c, v in report["columns"].items()},
           "ignored": report["ignored"], "seed": report["seed"], "bootstrap": report["bootstrap"]}
    if provenance:
        doc["provenance"] = provenance
    return json.dumps(_clean(doc), indent=2, allow_nan=False)
