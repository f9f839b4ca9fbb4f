"""One point of a fit: its parameter recipe, the ensembles its targets need
(run in this process), and every target computed by the validation
statistics (validation.prepare / estimate: no second definition of any
observable) and scored."""

from __future__ import annotations

import math

import numpy as np

from .. import validation as val
from ..params import ParameterError, overlay_info, resolve
from .spec import DATA_KIND, EXCITATION_MS, EXCITATION_SAMPLE_MS, EXCITATION_WINDOW_MS, FitSpec

# the score of a target whose value is undefined at a point (every run
# slipped, no peak, ...): worse than any miss a point of the ranges makes
UNDEFINED_SCORE = 10.0
Z_MET = 2.0  # a target with a value and sd is met when |z| <= Z_MET


def _text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return f"{float(v):.12g}"


def recipe(spec: FitSpec, point: dict, role: str = "base") -> dict:
    """{"set", "overlays", "overrides"} of a point {key: value} under a role.
    An overlay off leaves the set's values (where the set or the fixed
    overlays changed one of its parameters, it is set back to `paper`'s);
    an overlay on that sets a fitted parameter gives that parameter its own
    value; the role's overlays (pi20, ...) come last."""
    on, off = [], []
    for p in spec.parameters:
        if p.kind == "overlay":
            (on if point[p.key] >= 0.5 else off).append(p)
    role_sets = {q for ov in spec.roles[role] for q in overlay_info(ov)["resolved"]}
    on_sets = {q for p in on for q in p.sets}
    overrides = []
    if off:
        paper = resolve("paper")
        base = resolve(spec.set, spec.overlays)
        for p in off:
            overrides += [f"{q}={_text(paper[q])}" for q in p.sets
                          if q not in role_sets and base[q] != paper[q]]
    for p in spec.parameters:
        if p.kind == "overlay" or p.name in on_sets:
            continue
        v = point[p.key]
        overrides.append(f"{p.name}*={float(v)!r}" if p.kind == "scale" else f"{p.name}={float(v)!r}")
    return {"set": spec.set, "overlays": list(spec.overlays) + [p.name for p in on] + list(spec.roles[role]),
            "overrides": overrides}


def params_at(spec: FitSpec, point: dict, role: str = "base"):
    r = recipe(spec, point, role)
    return resolve(r["set"], r["overlays"], r["overrides"])


def _excitation(ps, f):
    from .. import observables as obs
    from ..protocols.paper import excitation_trace

    ds = excitation_trace(ps, f, EXCITATION_MS, EXCITATION_SAMPLE_MS)
    t = ds["time"].values
    return ds.assign_attrs(r_active=obs.grid_mean(t, ds["R_active"].values, t[-1] - EXCITATION_WINDOW_MS, t[-1]))


def simulate(spec: FitSpec, point: dict, seed: int, factor: int = 1) -> dict:
    """{role: {(kind, frequency or None): Dataset}}: every ensemble the
    spec's targets need at a point, with `factor` x the budget's replicates;
    a data target's run under (its kind, its id): the model's rows (fit.data.run)."""
    from ..protocols import paper as ens
    from . import data

    roles: dict = {}
    ps_by_role = {}
    by_id = {t.id: t for t in spec.targets}
    for role, kind, f in spec.simulations:
        if role not in ps_by_role:
            ps_by_role[role] = params_at(spec, point, role)
        ps = ps_by_role[role]
        n = spec.replicates_for(kind, factor) if kind != "excitation" else 1
        if kind in DATA_KIND.values():  # after its normalisers' ensembles, which come first in the list
            roles.setdefault(role, {})[(kind, f)] = data.run(by_id[f].data, ps, roles, n, seed,
                                                             np.random.default_rng(0))
            continue
        if kind == "isotonic":
            T0 = float(ps["T0_ref"])
            ds = ens.isotonic_ensemble(ps, f, [round(tb * T0, 6) for tb in spec.loads_TB], n, seed)
        elif kind == "isometric":
            ds = ens.isometric_ensemble(ps, f, n, seed)
        elif kind in ("twitch", "tetanus"):
            ds = ens.series_ensemble(kind, ps, n, seed)
        elif kind == "twitch_control":
            ds = ens.series_ensemble("twitch", ps, n, seed, stimulate=False)
        else:
            ds = _excitation(ps, f)
        ds.attrs["_path"] = f"{role}/{kind}" + ("" if f is None else f"@{f:g}Hz")
        roles.setdefault(role, {})[(kind, None if f is None else float(f))] = ds
    return roles


def score(t, value: float) -> tuple[float, bool]:
    """(score, met): z = (value - target) / sd for a target given with a
    value; else the distance outside the band in half-widths (a one-sided
    band: in units of its edge's magnitude), 0 inside."""
    if not math.isfinite(value):
        return UNDEFINED_SCORE, False
    if t.rule == "z":
        z = (value - t.value) / t.sd
        return z, abs(z) <= Z_MET
    lo, hi = val.band_limits(t.spec.get("band"))
    if lo <= value <= hi:
        return 0.0, True
    if math.isfinite(lo) and math.isfinite(hi):
        half = (hi - lo) / 2
    else:
        half = abs(lo if math.isfinite(lo) else hi) or 1.0
    return ((value - hi) if value > hi else (value - lo)) / half, False


def estimate_targets(spec: FitSpec, roles: dict, rng, n_boot: int) -> dict:
    """{target id: {"value", "sem", "n", "bound", "score", "met"}} at a point."""
    from . import data

    out = {}
    for t in spec.targets:
        if t.data is not None:
            mean, sem, _, _ = roles[t.spec["role"]][(DATA_KIND[t.data.kind], t.id)]
            out[t.id] = data.score(t.data, mean, sem)
            continue
        if t.spec["statistic"] == "excitation":
            ds = roles[t.spec.get("role", "base")][("excitation", float(t.spec["frequency"]))]
            est = {"value": float(ds.attrs["r_active"]), "sem": 0.0, "n": 1, "bound": ""}
        else:
            try:
                e = val.estimate(val.prepare(t.spec, roles), rng, n_boot)
            except val.NotRun as exc:  # cannot happen for a checked spec: every need is simulated
                raise RuntimeError(f"target {t.id}: {exc}") from None
            est = {"value": float(e["value"]), "sem": float(e["sem"]), "n": int(e["n"]), "bound": e.get("bound", "")}
        s, met = score(t, est["value"])
        out[t.id] = dict(est, score=float(s), met=bool(met))
    return out


def objective(spec: FitSpec, est: dict) -> float:
    """sum of weight x score^2 over the targets."""
    return float(sum(t.weight * est[t.id]["score"] ** 2 for t in spec.targets))


def group_objectives(spec: FitSpec, est: dict) -> dict:
    groups: dict = {}
    for t in spec.targets:
        if t.group:
            groups[t.group] = groups.get(t.group, 0.0) + t.weight * est[t.id]["score"] ** 2
    return groups


def evaluate(spec: FitSpec, point: dict, seed: int, factor: int = 1, n_boot: int = 0,
             boot_seed: int = 0) -> dict:
    """{"objective", "targets", "groups", "error"} of a point.  A point the
    model refuses (a parameter out of its declared range) scores as every
    target undefined, with the reason."""
    try:
        roles = simulate(spec, point, seed, factor)
    except ParameterError as exc:
        est = {t.id: {"value": math.nan, "sem": math.nan, "n": 0, "bound": "",
                      "score": UNDEFINED_SCORE * (math.sqrt(t.data.n) if t.data is not None else 1.0),
                      "met": False} for t in spec.targets}
        return {"objective": objective(spec, est), "targets": est, "groups": group_objectives(spec, est),
                "error": str(exc)}
    est = estimate_targets(spec, roles, np.random.default_rng(boot_seed), n_boot)
    return {"objective": objective(spec, est), "targets": est, "groups": group_objectives(spec, est), "error": ""}
