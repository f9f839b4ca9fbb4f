"""The fit's outputs: fit.json (schema `schemas/fit.schema.json`),
trials.csv, fit.md; best.yaml is written by `study.best_overlay`."""

from __future__ import annotations

import csv
import io as _io
import json
import math
from importlib import resources

from .. import validation as val
from .spec import FitSpec
from .study import _clean, _param_entry


def schema() -> dict:
    return json.loads(resources.files("myofiber").joinpath("schemas", "fit.schema.json").read_text())


def _target_entry(t, est: dict) -> dict:
    band = t.spec.get("band")
    lim = val.band_limits(band)
    return {"id": t.id, "label": t.spec.get("label", t.id), "unit": t.spec.get("unit", ""),
            "statistic": t.spec["statistic"], "rule": t.rule, "group": t.group or None, "weight": t.weight,
            "target": {"value": t.value, "sd": t.sd} if t.rule == "z" else None,
            "band": None if lim is None else {"lo": lim[0], "hi": lim[1], "text": val.band_text(band)},
            "value": est["value"], "sem": est["sem"], "n": est["n"], "bound": est.get("bound", "") or "",
            "score": est["score"], "met": est["met"], "data": _data_entry(t, est)}


def _data_entry(t, est: dict) -> dict | None:
    if t.data is None:
        return None
    d = t.data
    return {"kind": d.kind, "file": str(d.file), "sha256": d.sha256, "normalise": d.normalise,
            "frequency": d.frequency, "protocol": d.protocol,
            "units": {c.name: c.unit for c in d.columns.values()}, "rows": est.get("rows") or []}


def document(spec: FitSpec, done, failed: int, candidates: list, unc: dict, provenance: dict,
             budget: int) -> dict:
    from .evaluate import params_at

    best = min(candidates, key=lambda c: (c["objective"], c["trial"]))
    targets = [_target_entry(t, best["targets"][t.id]) for t in spec.targets]
    ps = params_at(spec, best["point"])
    on = {q: p.name for p in spec.parameters if p.kind == "overlay" and best["point"][p.key] >= 0.5 for q in p.sets}

    def entry(p):
        e = dict(_param_entry(p, best["point"][p.key]), uncertainty=unc[p.key]["uncertainty"])
        if p.kind != "overlay" and p.name in on:  # an overlay that is on gives this parameter its value
            e.update(value=float(ps[p.name]), factor=float(ps[p.name]) / p.base if p.base else None,
                     set_by=on[p.name])
        return e

    doc = {
        "name": spec.name, "set": spec.set, "overlays": spec.overlays,
        "space": [{"name": p.name, "key": p.key, "kind": p.kind, "lo": p.lo, "hi": p.hi,
                   "base": None if p.kind == "overlay" else p.base, "unit": p.unit} for p in spec.parameters],
        "best": {"trial": best["trial"], "objective": best["objective"], "trial_objective": best["trial_objective"],
                 "seed": best["seed"], "replicates_factor": best["factor"],
                 "parameters": {p.name: entry(p) for p in spec.parameters},
                 "all_met": all(t["met"] for t in targets)},
        "targets": targets,
        "groups": best["groups"] or None,
        "candidates": [{"trial": c["trial"], "seed": c["seed"], "trial_seed": c["trial_seed"],
                        "objective": c["objective"], "trial_objective": c["trial_objective"],
                        "parameters": {p.name: _param_entry(p, c["point"][p.key]) for p in spec.parameters},
                        "targets": {k: {"value": v["value"], "sem": v["sem"]} for k, v in c["targets"].items()}}
                       for c in candidates],
        "uncertainty": {p.name: unc[p.key] for p in spec.parameters},
        "trials": {"completed": len(done), "budget": budget, "failed": failed, "sampler": spec.sampler,
                   "seed": spec.seed, "trial_seeds": "trials.csv (column seed)",
                   "replicates": spec.replicates,
                   "reevaluation": {"candidates": len(candidates), "factor": spec.reevaluate["factor"],
                                    "seeds": [c["seed"] for c in candidates]}},
        "provenance": provenance,
    }
    return _clean(doc)


def validate_document(doc: dict) -> None:
    from ..attribution import validate_against

    validate_against(doc, schema(), "fit document")


def to_json(doc: dict) -> str:
    validate_document(doc)
    return json.dumps(doc, indent=2, allow_nan=False) + "\n"


def trials_csv(spec: FitSpec, done) -> str:
    """One row per completed trial: number, seed, the parameters, each
    target's value, each group's part of the objective, the objective (and an error, where the model refused
    the point)."""
    buf = _io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    keys = [p.key for p in spec.parameters]
    groups = sorted({t.group for t in spec.targets if t.group})
    w.writerow(["number", "seed", *keys, *spec_target_ids(spec), *[f"group:{g}" for g in groups], "objective",
                "error"])
    for t in sorted(done, key=lambda t: t.number):
        tv, gv = t.user_attrs.get("targets", {}), t.user_attrs.get("groups", {})
        # the parameters in full precision: a trial is run again from its row exactly
        w.writerow([t.number, t.user_attrs.get("seed"), *[repr(t.params[k]) for k in keys],
                    *[_g((tv.get(i) or {}).get("value")) for i in spec_target_ids(spec)],
                    *[_g(gv.get(g)) for g in groups], _g(t.value), t.user_attrs.get("error", "")])
    return buf.getvalue()


def spec_target_ids(spec):
    return [t.id for t in spec.targets]


def _g(x):
    if x is None:
        return ""
    if isinstance(x, float):
        return f"{x:.10g}" if math.isfinite(x) else ""
    return x


def _f(x, digits=4):
    return "—" if x is None else f"{x:.{digits}g}"


def to_markdown(doc: dict, command: str = "") -> str:
    b, tr = doc["best"], doc["trials"]
    lines = [f"# Fit `{doc['name']}`", "",
             f"Set `{doc['set']}`" + (f" with {', '.join(f'`{o}`' for o in doc['overlays'])}" if doc["overlays"] else "")
             + f"; {tr['completed']} trials ({tr['sampler']} sampler, seed {tr['seed']}; {tr['failed']} stopped "
             f"and not counted), the best {tr['reevaluation']['candidates']} evaluated again at fresh seeds with "
             f"{tr['reevaluation']['factor']}× the replicates. Best: trial {b['trial']}, objective "
             f"{_f(b['objective'])} (in its trial {_f(b['trial_objective'])}); "
             + ("**every target met**." if b["all_met"] else "not every target met."), ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    lines += ["## Parameters", "", "| parameter | value | factor | uncertainty (factor or value) | candidates |",
              "|---|---|---|---|---|"]
    for name, e in b["parameters"].items():
        u = doc["uncertainty"][name]
        c = u["candidates"]
        lines.append(f"| `{name}` | {_f(e['value'])} {e.get('unit', '') or ''} | {_f(e['factor'])} | "
                     f"± {_f(e['uncertainty'], 2)} | {_f(c['min'])}–{_f(c['max'])} (n = {c['n']}) |")
    lines += ["", "## Targets at the best point", "",
              "Value ± sem at the re-evaluation; `z`: scored by (value − target) / sd, met when |z| ≤ 2; "
              "`band`: by the distance outside the band in half-widths, met inside it; `wls`: a data file, "
              "by Σ((model − data)/sd)² over its rows (the value), met when every row is within 2 sd.", "",
              "| target | value | target or band | rule | score | met |", "|---|---|---|---|---|---|"]
    for t in doc["targets"]:
        if t["data"]:
            want = f"{len(t['data']['rows'])} rows of `{t['data']['file']}`"
        else:
            want = (f"{_f(t['target']['value'])} ± {_f(t['target']['sd'], 2)}" if t["target"]
                    else t["band"]["text"])
        got = (f"χ² = {_f(t['value'])}" if t["data"] else
               val.fmt_value(t['value'] if t['value'] is not None else math.nan,
                             t['sem'] if t['sem'] is not None else math.nan, t['bound']))
        lines.append(f"| {t['label']} | {got} | {want} | "
                     f"{t['rule']} | {_f(t['score'], 3)} | {'yes' if t['met'] else 'no'} |")
    lines += ["", "## Re-evaluated candidates", "", "| trial | objective (trial) | objective (again) | parameters |",
              "|---|---|---|---|"]
    for c in doc["candidates"]:
        ps = ", ".join(f"{k} {_f(v['factor'])}" for k, v in c["parameters"].items())
        lines.append(f"| {c['trial']} | {_f(c['trial_objective'])} | {_f(c['objective'])} | {ps} |")
    p = doc["provenance"]
    lines += ["", f"Spec sha256 `{p['spec_sha256'][:16]}`, parameters hash `{p['parameters_hash']}`, "
              f"commit `{p['git_commit'][:12]}`{' (dirty)' if p['git_dirty'] == 'true' else ''}.", ""]
    return "\n".join(lines)
