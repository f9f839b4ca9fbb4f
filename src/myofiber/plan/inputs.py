"""The inputs of the validation report and of the attribution study.

The validation inputs derive from the targets file: every (role, kind,
frequency) a target's statistic reads is simulated for every figure set,
beside the studies' own simulations of the set (which the statistics that
read every frequency of a role take in).  A target at a frequency or a
variant no study simulates thus gets its job instead of reading "not run"."""

from __future__ import annotations

import json

from .conditions import attribution_names
from .names import fail, union

SERIES_KINDS = ("twitch", "twitch_control", "tetanus")
KINDS = ("isotonic", "isometric", "series")  # the order of the report's inputs
ALL = None  # an isotonic need at every frequency the studies simulate


def target_needs(t) -> list[tuple]:
    """[(role, kind, frequency or None)] the statistic of target `t` reads
    (validation.STATISTICS; a frequency None: no particular one).  Inputs a
    statistic reads only when given (the length clamp beside a
    zero-velocity load) are not needs."""
    role, stat = t.get("role", "base"), t["statistic"]
    if stat in ("twitch", "resting_force"):
        needs = [(role, "twitch", None)]
        if stat == "twitch" and t.get("paired_control"):
            # in the workflow's columns no role is named twitch_control: the control is the role's own
            needs.append((t.get("control_role") or role, "twitch_control", None))
        return needs
    if stat == "tetanus_half_time":
        return [(role, "tetanus", None)]
    if stat == "clamp_force":
        return [(role, "isometric", float(t["frequency"]))]
    if stat in ("zero_velocity_load", "hill"):
        return [(role, "isotonic", float(t["frequency"]))]
    if stat in ("power_ratio", "efficiency_gap"):
        return [(role, "isotonic", float(f)) for f in t["frequencies"]]
    if stat in ("eta_peak", "vb_peak", "vvmax_peak"):
        return [(role, "isotonic", None if t.get("frequency") is None else float(t["frequency"]))]
    if stat in ("efficiency_vs_frequency", "rf_above", "fenn"):
        return [(role, "isotonic", ALL)]
    if stat == "motor_unit":
        t1 = t["t1"]
        return [(role, "isotonic", float(t["frequency"])), (t1.get("role", role), "isotonic", float(t1["frequency"]))]
    fail(f"validation.targets: target {t['id']!r} has statistic {stat!r}, whose inputs the plan does not know")


def _merge(first, more):
    """`first` in its order, then the values of `more` not in it, sorted."""
    have = {float(x) for x in first}
    return list(first) + sorted({float(x) for x in more} - have)


def validation_files(config, targets, files, s, roles):
    """A figure set's simulations the validation report reads, by kind then role."""
    ST = config["studies"]
    MU = ST["motor_units"]
    by_role = {"base": s, "phosphate": roles["phosphate"], "ca_precipitation": roles["ca_precipitation"]}
    by_role.update(roles)
    studies = {  # what the studies simulate of each role
        ("base", "isotonic"): union(ST["frequency"]["frequencies"], MU["frequencies"], [MU["t1_frequency"]]),
        ("phosphate", "isotonic"): list(MU["frequencies"]),
        ("ca_precipitation", "isotonic"): [ST["ca_precipitation"]["frequency"]],
        ("base", "isometric"): list(ST["isometric"]["frequencies"]),
        ("base", "series"): list(ST["series"]["protocols"]),
    }
    needs = {}
    for t in targets["targets"]:
        for role, kind, f in target_needs(t):
            if role not in by_role:  # a role the figure sets do not map: the report says so
                continue
            key = (role, "series" if kind in SERIES_KINDS else kind)
            extra = needs.setdefault(key, [])
            if kind in SERIES_KINDS:
                extra.append(kind)
            elif f is not ALL:
                extra.append(f)
    out = []
    for kind in KINDS:
        for role, cond in by_role.items():
            have, more = studies.get((role, kind), []), needs.get((role, kind), [])
            if kind == "series":
                out += [files.series(cond, p) for p in have + sorted(set(more) - set(have))]
            elif kind == "isotonic":
                freqs = union(have, more) if role == "base" else _merge(have, more)
                out += [files.fv(cond, f) for f in freqs]
            else:
                out += [files.isometric(cond, f) for f in _merge(have, more)]
    return out


def validation_inputs(config, targets, files):
    return [p for s, roles in config["figure_sets"].items()
            for p in validation_files(config, targets, files, s, roles)]


def validation_columns(config):
    return json.dumps({s: {"base": s, "phosphate": r["phosphate"], "ca_precipitation": r["ca_precipitation"]}
                       for s, r in config["figure_sets"].items()}, sort_keys=True)


def attribution_conditions(factors):
    v = attribution_names(factors)
    return [v["paper"], v["reference"]] + [v[k][f] for f in factors for k in ("one_in", "one_out")]


def attribution_inputs(att, files):
    conds = attribution_conditions(att["factors"])
    return ([files.fv(c, f) for c in conds for f in att["frequencies"]]
            + [files.isometric(c, f) for c in conds for f in att["clamp_frequencies"]]
            + [files.series(c, "twitch") for c in conds])
