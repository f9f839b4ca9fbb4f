"""The attribution study (docs/attribution.md): which of the
differences between the `paper` set and the authors' program (docs/model/reference-set.md) moves which result.

Variants: `paper`, `reference`, per factor "one in" (paper + the factor)
and "one out" (reference - the factor).  Each variant is a condition; its
files are matched by their `condition` attribute and `protocol` kind.  The
targets (ids `vb_peak_f<F>`, `eta_peak_f<F>`, `vvmax_peak_f<F>`,
`hill_vmax_f<F>`, `hill_a_over_t0_f<F>`, `hill_b_f<F>` (the Hill fit behind
v/Vmax), `zero_velocity_load_f<F>`, `clamp_force_f<F>`, `twitch_time_to_peak`,
`twitch_t50`, `twitch_return`, `resting_force`) are computed by the
statistics of myofiber.validation.

Uncertainty: bootstrap over replicates (validation.boot_draws).  Every
variant is simulated with the same seeds (common random numbers, made sure
of by the workflow); where two variants' files have the same base seed and
replicate count, the sem of their *difference* (`shift_sem`) comes from a
paired bootstrap (replicate r of both resampled together), else from
independent resamples.  Matrix figure (figures.attribution): colour = the shift as a fraction of
the paper->reference difference; cells with |shift| > 3 shift_sem marked."""

from __future__ import annotations

import json
import math

import numpy as np

from . import validation as val

N_BOOT = 400
FV_TARGETS = ("vb_peak", "eta_peak", "vvmax_peak", "hill_vmax", "hill_a_over_t0", "hill_b")
CLAMP_TARGETS = ("zero_velocity_load", "clamp_force")
PLAIN_TARGETS = ("twitch_time_to_peak", "twitch_t50", "twitch_return", "resting_force")


def target_ids(fv_frequencies, clamp_frequencies) -> list[str]:
    ids = [f"{p}_f{float(f):g}" for p in FV_TARGETS for f in fv_frequencies]
    ids += [f"{p}_f{float(f):g}" for p in CLAMP_TARGETS for f in clamp_frequencies]
    return ids + list(PLAIN_TARGETS)


def schema() -> dict:
    from .yamlio import schema

    return schema("attribution.schema.json")


def check_variants(variants, factors) -> None:
    """ValueError naming the culprit for a malformed --variants / --factors."""
    if not isinstance(factors, dict) or not factors:
        raise ValueError("--factors must be a JSON object {factor: {settings: {...}, description: ...}}")
    for name, f in factors.items():
        if not isinstance(f, dict) or not isinstance(f.get("settings"), dict) or not isinstance(f.get("description"), str):
            raise ValueError(f"--factors: factor {name!r} needs 'settings' (object) and 'description' (string)")
    if not isinstance(variants, dict):
        raise ValueError("--variants must be a JSON object")
    for key in ("paper", "reference"):
        if not isinstance(variants.get(key), str) or not variants[key]:
            raise ValueError(f"--variants: {key!r} must name a condition")
    for key in ("one_in", "one_out"):
        group = variants.get(key, {})
        if not isinstance(group, dict):
            raise ValueError(f"--variants: {key!r} must map factors to conditions")
        unknown = sorted(set(group) - set(factors))
        if unknown:
            raise ValueError(f"--variants: {key} names factors not in --factors: {unknown}")
        bad = [k for k, v in group.items() if not isinstance(v, str) or not v]
        if bad:
            raise ValueError(f"--variants: {key} factors without a condition name: {bad}")
    if not variants.get("one_in") and not variants.get("one_out"):
        raise ValueError("--variants: neither one_in nor one_out lists a factor")


def _columns(variants) -> dict:
    cols = {"paper": {"base": variants["paper"]}, "reference": {"base": variants["reference"]}}
    for key in ("one_in", "one_out"):
        for f, c in variants.get(key, {}).items():
            cols[f"{key}:{f}"] = {"base": c}
    return cols


def _base_seeds(prep: val.Prepared, roles) -> set:
    seeds = set()
    for ds in (d for g in roles.values() for d in g.values()):
        if ds.attrs["_path"] in prep.files:
            s = json.loads(ds.attrs.get("seeds", "{}"))
            for x in (s if isinstance(s, list) else [s]):
                seeds.add(x.get("base_seed") if isinstance(x, dict) else None)
    return seeds


def _shift(pa, pb, roles_a, roles_b, rng, n_boot):
    """(sem of stat_a - stat_b, paired?) by bootstrap; paired when both use
    the same base seed and replicate counts (common random numbers)."""
    sa, sb = _base_seeds(pa, roles_a), _base_seeds(pb, roles_b)
    shapes_match = [a.shape[-1] for a in pa.arrays] == [b.shape[-1] for b in pb.arrays]
    paired = shapes_match and sa == sb and None not in sa and len(sa) == 1
    ta = pa.tags or [""] * len(pa.arrays)
    tb = pb.tags or [""] * len(pb.arrays)
    tags = ([f"{t}:{a.shape[-1]}" if paired else f"a{t}:{a.shape[-1]}" for t, a in zip(ta, pa.arrays)]
            + [f"{t}:{b.shape[-1]}" if paired else f"b{t}:{b.shape[-1]}" for t, b in zip(tb, pb.arrays)])
    k = len(pa.arrays)

    def diff(*arrs):
        return pa.stat(*arrs[:k])["value"] - pb.stat(*arrs[k:])["value"]
    value, draws = val.boot_draws(diff, pa.arrays + pb.arrays, rng, n_boot, tags)
    n = min(val._nrep(pa.arrays), val._nrep(pb.arrays))
    sem, _, _ = val.summarize_draws(value, draws, n)
    return sem, paired


def _num(x):
    return float(x) if x is not None and math.isfinite(x) else None


def build(paths, variants, factors, fv_frequencies, clamp_frequencies, seed: int = 0, n_boot: int = N_BOOT) -> dict:
    """The attribution document (schemas/attribution.schema.json)."""
    check_variants(variants, factors)
    cols = _columns(variants)
    idx, ignored = val.index(paths, cols)
    rows = []
    for tid in target_ids(fv_frequencies, clamp_frequencies):
        spec = val.spec_from_id(tid)
        rng = np.random.default_rng(seed)
        preps, ests = {}, {}
        for col, roles in idx.items():
            try:
                preps[col] = val.prepare(spec, roles)
            except val.NotRun:
                continue
            ests[col] = val.estimate(preps[col], rng, n_boot)

        def entry(col, base=None):
            if col not in ests:
                return {"value": None, "sem": None, "n": 0}
            e = ests[col]
            out = {"value": _num(e["value"]), "sem": _num(e["sem"]), "n": int(e["n"])}
            if e.get("bound"):
                out["bound"] = e["bound"]
            if base is not None and base in preps:
                sem, paired = _shift(preps[col], preps[base], idx[col], idx[base], rng, n_boot)
                out.update(shift_sem=_num(sem), paired=bool(paired))
            return out
        rows.append({"target": tid, "unit": spec["unit"], "paper": entry("paper"), "reference": entry("reference"),
                     "one_in": {f: entry(f"one_in:{f}", "paper") for f in variants.get("one_in", {})},
                     "one_out": {f: entry(f"one_out:{f}", "reference") for f in variants.get("one_out", {})}})
    return {"factors": {k: {"settings": v["settings"], "description": v["description"]} for k, v in factors.items()},
            "variants": variants, "rows": rows, "ignored": ignored, "seed": seed, "bootstrap_resamples": n_boot}


def validate_against(doc: dict, sch: dict, what: str) -> None:
    """ValueError naming where `doc` fails the JSON schema `sch`."""
    import jsonschema

    try:
        jsonschema.validate(doc, sch)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path)
        raise ValueError(f"{what} fails its schema at {where or 'top level'}: {exc.message}") from None


def validate_document(doc: dict) -> None:
    validate_against(doc, schema(), "attribution document")


def to_json(doc: dict) -> str:
    validate_document(doc)
    return json.dumps(doc, indent=2, allow_nan=False)


# ---- shifts ------------------------------------------------------------------------------
def shift_fraction(row, kind, factor):
    """one_in: (v - paper) / (reference - paper); one_out: (v - reference) /
    (paper - reference): the share of the paper<->reference difference this
    factor carries (1 = all of it).  None where undefined."""
    p, r = row["paper"]["value"], row["reference"]["value"]
    v = row[kind][factor]["value"]
    if p is None or r is None or v is None or p == r:
        return None
    return (v - p) / (r - p) if kind == "one_in" else (v - r) / (p - r)


def significant(row, kind, factor) -> bool:
    """|shift| > 3 sem of the shift (paired bootstrap under common random numbers)."""
    e = row[kind][factor]
    base = row["paper" if kind == "one_in" else "reference"]["value"]
    if e["value"] is None or base is None or e.get("shift_sem") is None:
        return False
    return abs(e["value"] - base) > 3 * e["shift_sem"]


def _fmt(e):
    if e["value"] is None:
        return "—"
    return val.fmt_value(e["value"], e["sem"] if e["sem"] is not None else math.nan, e.get("bound", ""))


def to_markdown(doc: dict, command: str = "") -> str:
    lines = ["# Attribution: paper set vs the authors' program, factor by factor", "",
             "Value ± bootstrap sem per variant; in brackets the shift as a fraction of the",
             "paper→reference difference (one in: paper + factor; one out: reference − factor);",
             "**bold**: |shift| > 3 sem of the shift (paired bootstrap under common random numbers).", ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    lines += ["Factors:", ""] + [f"* `{k}`: {v['description']}" for k, v in doc["factors"].items()] + [""]
    for kind, title in (("one_in", "One in (paper + factor)"), ("one_out", "One out (reference − factor)")):
        factors = list(doc["rows"][0][kind]) if doc["rows"] else []
        if not factors:
            continue
        lines += [f"## {title}", "", "| target | unit | paper | reference | " + " | ".join(factors) + " |",
                  "|" + "---|" * (4 + len(factors))]
        for row in doc["rows"]:
            cells = [row["target"], row["unit"], _fmt(row["paper"]), _fmt(row["reference"])]
            for f in factors:
                s = _fmt(row[kind][f])
                fr = shift_fraction(row, kind, f)
                if fr is not None:
                    s += f" ({fr:+.2f})"
                cells.append(f"**{s}**" if significant(row, kind, f) else s)
            lines.append("| " + " | ".join(cells) + " |")
        lines.append("")
    if doc.get("ignored"):
        lines += ["## Ignored inputs", ""] + [f"* `{x['file']}`: {x['reason']}" for x in doc["ignored"]] + [""]
    return "\n".join(lines)
