"""Global sensitivity of the paper's central claim
(docs/sensitivity.md): a Morris screening (SALib) of the coupled stochastic
model around a figure set.

Factors: a parameter of config/params/paper.yaml scaled over a range
(`{param: q_bind, scale: [0.7, 1.3]}`), or an overlay switched off and on
(`{overlay: ref_full_stroke}`).  Every factor is a Morris factor on [0, 1]:
a scale maps linearly onto its range; an overlay is on at u >= 0.5 (with 4
levels, u in {0, 1/3} is off and {2/3, 1} on, and every Morris step of
2/3 flips it).  "Off" sets the overlay's parameters to their `paper` values.

Outputs: validation target ids, computed by the statistics of myofiber.validation
from one sample point's files (its F-V curves and length clamps), plus two
derived ones: `vvmax_spread` (max - min over the frequencies of v/Vmax at
the efficiency peak) and `claim_holds` (1 when every frequency's peak
v/Vmax is within 0.25 +- 0.1 and the spread is < 0.1, else 0).

Noise: every output is an ensemble estimate, so an elementary effect holds
replicate noise.  Two floors, each the `conf_level` quantile of mu* of a
factor without effect: (1) the set's own point repeated with independent
seeds, the mean |difference of two repeats| / delta over as many steps as
the factor has, bootstrapped from the repeats; (2) per factor, from the
bootstrap draws over replicates of the two points of each of its steps
(the noise where the factor was stepped: it varies over the region).  A
(factor, output) is `significant` only when the lower end of SALib's mu*
interval lies above both.  Seeds: point i (design points first, then the repeats) runs
with base seed SeedSequence(seed, spawn_key=(i,))."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np

from . import validation as val

THRESHOLD = 0.5  # an overlay factor is on at u >= THRESHOLD
CLAIM_CENTER, CLAIM_HALF_WIDTH, CLAIM_MAX_SPREAD = 0.25, 0.1, 0.1
DERIVED = ("vvmax_spread", "claim_holds")
FAIL_REASONS = ("band", "spread", "at_bound")  # the keys of claim()'s "why it fails", counted per set
# statistics a sample point's files (F-V curves, length clamps) can give: the registry's
POINT_STATISTICS = tuple(val.POINT_STATISTICS)


def schema(targets: dict | None = None) -> dict:
    """The morris document's schema; given the targets file, the outputs'
    names are checked against the ids it gives (output_ids)."""
    from .yamlio import schema

    doc = schema("morris.schema.json")
    if targets is not None:
        doc["properties"]["outputs"]["propertyNames"] = {"enum": output_ids(targets)}
    return doc


def _base_role(t) -> bool:
    return t.get("role", "base") == "base" and t.get("t1", {}).get("role", "base") == "base"


def output_ids(targets: dict) -> list[str]:
    """The ids of the targets file a sample point can give (read only the
    base role's F-V curves and clamps), then the derived outputs: the enum
    of the morris schema."""
    ids = [t["id"] for t in targets["targets"] if t["statistic"] in POINT_STATISTICS and _base_role(t)]
    return ids + list(DERIVED)


def figure_names(outputs) -> list[str]:
    """Stems of the figures of a document (figures.morris.draw), in order."""
    return [f"mu_sigma_{o}" for o in outputs] + ["claim_robustness"]


def factor_name(f: dict) -> str:
    return f.get("param") or f.get("overlay")


def check_factors(factors) -> list[dict]:
    """ValueError naming the culprit for a malformed factor list."""
    if not isinstance(factors, list) or len(factors) < 2:
        raise ValueError("factors: a list of at least two factors ({param, scale} or {overlay})")
    names = []
    for i, f in enumerate(factors):
        if not isinstance(f, dict) or ("param" in f) == ("overlay" in f):
            raise ValueError(f"factors[{i}]: needs exactly one of 'param' (with 'scale') or 'overlay', got {f!r}")
        extra = sorted(set(f) - {"param", "scale", "overlay", "why"} - ({"scale"} if "param" in f else set()))
        if extra or ("overlay" in f and "scale" in f):
            raise ValueError(f"factors[{i}] ({factor_name(f)}): unknown key(s) {extra or ['scale']}")
        if "param" in f:
            sc = f.get("scale")
            if (not isinstance(sc, list) or len(sc) != 2 or not all(isinstance(x, (int, float)) for x in sc)
                    or not 0 < sc[0] < sc[1] < math.inf):
                raise ValueError(f"factors[{i}] ({f['param']}): 'scale' must be [lo, hi] with 0 < lo < hi, got {sc!r}")
        names.append(factor_name(f))
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ValueError(f"factors: {dup} listed twice")
    return factors


def problem(factors) -> dict:
    """SALib's problem: every factor on the unit interval."""
    return {"num_vars": len(factors), "names": [factor_name(f) for f in factors],
            "bounds": [[0.0, 1.0]] * len(factors)}


def design(factors, trajectories: int, levels: int, seed: int) -> np.ndarray:
    """The Morris design, (trajectories * (factors + 1), factors) in [0, 1]."""
    from SALib.sample import morris as morris_sample

    check_factors(factors)
    if trajectories < 2 or levels < 2 or levels % 2:
        raise ValueError(f"trajectories must be >= 2 and levels even >= 2, got {trajectories}, {levels}")
    return morris_sample.sample(problem(factors), int(trajectories), num_levels=int(levels), seed=int(seed))


def _text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return f"{float(v):.6g}" if math.isfinite(float(v)) else str(float(v))


def off_settings(overlay_name: str, base_dir=None) -> dict[str, str]:
    """{parameter: its `paper` value as override text} for every setting of
    an overlay: what "off" means around any set."""
    from .params import overlay_info, resolve

    paper = resolve("paper", base_dir=base_dir)
    return {p: _text(paper[p]) for p in overlay_info(overlay_name, base_dir=base_dir)["resolved"]}


def point_recipe(factors, u, off: dict) -> dict:
    """{"overlays", "overrides"} that put the factors at the unit levels u,
    to append to the set's own recipe; `off` = {overlay: off_settings}."""
    overlays, overrides = [], []
    for f, x in zip(factors, u):
        if "param" in f:
            lo, hi = f["scale"]
            overrides.append(f"{f['param']}*={lo + float(x) * (hi - lo):.6g}")
        elif x >= THRESHOLD:
            overlays.append(f["overlay"])
        else:
            overrides += [f"{p}={v}" for p, v in off[f["overlay"]].items()]
    return {"overlays": overlays, "overrides": overrides}


def point_seed(base_seed: int, index: int) -> int:
    """Base seed of sample point `index` (design rows first, then the repeats)."""
    return int(np.random.SeedSequence(int(base_seed), spawn_key=(int(index),)).generate_state(1)[0])


def point_names(n_points: int, repeats: int) -> list[str]:
    return [f"p{i}" for i in range(n_points)] + [f"base{j}" for j in range(repeats)]


def required_files(outputs, targets: dict, frequencies) -> tuple[list[float], list[float]]:
    """(F-V frequencies, clamp frequencies) a point must simulate; ValueError
    for an output a point cannot give or whose frequency is not simulated."""
    by_id = {t["id"]: t for t in targets["targets"]}
    allowed = set(output_ids(targets))
    fv = sorted({float(f) for f in frequencies})
    clamp = set()
    for oid in outputs:
        if oid not in allowed:
            raise ValueError(f"output {oid!r} is not a target a sample point can give; choose from {sorted(allowed)}")
        if oid in DERIVED:
            continue
        sims = simulations(by_id[oid], fv)
        clamp |= {f for _, kind, f in sims if kind == "isometric"}
        missing = sorted({f for _, kind, f in sims if kind == "isotonic"} - set(fv))
        if missing:
            raise ValueError(f"output {oid!r} needs F-V curves at {missing} Hz, not in the frequencies {fv}")
    return fv, sorted(clamp)


# the statistics that read a series (force against time) rather than F-V curves or clamps
SERIES_STATISTICS = {"twitch": "twitch", "resting_force": "twitch", "tetanus_half_time": "tetanus"}


def simulations(target: dict, frequencies) -> list[tuple[str, str, float | None]]:
    """(role, protocol kind, frequency or None) of every ensemble a target's
    statistic reads: its own frequency (or frequencies, and its T1's), or
    every F-V frequency of the study where it names none (the peak at the
    frequency of the largest peak, the Fenn effect, ...); a paired twitch
    also its no-stimulus control."""
    role = target.get("role", "base")
    stat = target["statistic"]
    if stat in SERIES_STATISTICS:
        out = [(role, SERIES_STATISTICS[stat], None)]
        if target.get("paired_control"):
            out.append((target.get("control_role", role), "twitch_control", None))
        return out
    if stat == "clamp_force":
        return [(role, "isometric", float(target["frequency"]))]
    own = [float(f) for f in [target.get("frequency"), *target.get("frequencies", [])] if f is not None]
    out = [(role, "isotonic", f) for f in (own or sorted({float(f) for f in frequencies}))]
    if "t1" in target:
        out.append((target["t1"].get("role", role), "isotonic", float(target["t1"]["frequency"])))
    return out


# ---- one point's outputs ---------------------------------------------------------------
def claim(vvmax: list[float], bounds=()) -> tuple[float, float, dict]:
    """(spread, holds (1/0, NaN if undefined), why it fails).  `bounds`: per
    frequency, the bound flag of its peak; a failure with any peak at the end
    of the load grid is marked `at_bound` (the grid did not bracket that peak,
    so its v/Vmax, and the failure, rest on an end point)."""
    v = np.asarray(vvmax, float)
    if v.size == 0 or not np.isfinite(v).all():
        return math.nan, math.nan, {}
    spread = float(v.max() - v.min())
    band = bool(np.all(np.abs(v - CLAIM_CENTER) <= CLAIM_HALF_WIDTH))
    holds = band and spread < CLAIM_MAX_SPREAD
    return spread, float(holds), {"band": not band, "spread": not spread < CLAIM_MAX_SPREAD,
                                  "at_bound": not holds and any(bool(b) for b in bounds)}


def _claim_draws(vv):
    """spread and claim of every bootstrap draw; vv: (frequencies, draws)."""
    with np.errstate(invalid="ignore"):
        spread = vv.max(axis=0) - vv.min(axis=0)
        holds = (np.all(np.abs(vv - CLAIM_CENTER) <= CLAIM_HALF_WIDTH, axis=0) & (spread < CLAIM_MAX_SPREAD))
    undefined = ~np.isfinite(vv).all(axis=0)
    return np.where(undefined, np.nan, spread), np.where(undefined, np.nan, holds.astype(float))


def point_outputs(roles, outputs, targets: dict, frequencies, rng, n_boot: int) -> dict:
    """{output: {"value", "bound"}} of one point (the statistics of
    myofiber.validation on its full data), the per-frequency peak v/Vmax, why the
    claim fails, and `draws`: {output: n_boot bootstrap draws over the
    point's replicates} (the point's own noise)."""
    by_id = {t["id"]: t for t in targets["targets"]}
    vv_ids = [f"vvmax_peak_f{float(f):g}" for f in frequencies]
    res, draws = {}, {}
    for oid in dict.fromkeys([o for o in outputs if o not in DERIVED] + vv_ids):
        spec = by_id.get(oid) or val.spec_from_id(oid)
        est = val.estimate(val.prepare(spec, roles), rng, n_boot)
        res[oid] = {"value": _num(est["value"]), "bound": est.get("bound", "") or ""}
        draws[oid] = est["draws"]
    vv = [res[i]["value"] for i in vv_ids]
    spread, holds, fails = claim([math.nan if v is None else v for v in vv], [res[i]["bound"] for i in vv_ids])
    draws["vvmax_spread"], draws["claim_holds"] = _claim_draws(np.array([draws[i] for i in vv_ids]))
    res["vvmax_spread"] = {"value": _num(spread), "bound": ""}
    res["claim_holds"] = {"value": _num(holds), "bound": ""}
    keep = [o for o in outputs if o not in DERIVED] + list(DERIVED)
    return {"outputs": {o: res[o] for o in keep}, "vvmax": vv, "fails": fails,
            "draws": {o: draws[o] for o in keep}}


def _num(x):
    return float(x) if x is not None and math.isfinite(x) else None


# ---- the analysis ---------------------------------------------------------------------
def noise_floor(base, n_steps: int, delta: float, rng, n_boot: int, conf_level: float):
    """(floor, sd of the repeats): the conf_level quantile of mu* of a factor
    without effect, bootstrapped: n_steps differences of two distinct
    repeats of the set's own point, |.| / delta, averaged."""
    y = np.asarray([b for b in base if b is not None and math.isfinite(b)], float)
    if y.size < 2 or n_steps < 1:
        return math.nan, math.nan
    a = rng.integers(0, y.size, (n_boot, n_steps))
    b = (a + rng.integers(1, y.size, (n_boot, n_steps))) % y.size  # another repeat than a
    null = np.abs(y[a] - y[b]).mean(axis=1) / delta
    return float(np.quantile(null, conf_level)), float(y.std(ddof=1))


def step_floor(X, k, y, draws, ok, delta: float, conf_level: float) -> list[float]:
    """Per factor: the conf_level quantile of mu* under no effect, from the
    bootstrap draws of the two points of each of its steps (the noise where
    the factor was stepped: it varies over the region)."""
    y, draws = np.asarray(y, float), np.asarray(draws, float)
    per = [[] for _ in range(k)]
    for t, j, i in _steps(X, k):
        if ok[t]:
            a = t * (k + 1) + j
            per[i].append((draws[a + 1] - y[a + 1]) - (draws[a] - y[a]))
    out = []
    for d in per:
        if not d:
            out.append(math.nan)
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # a step with every draw undefined
            null = np.nanmean(np.abs(np.array(d)), axis=0) / delta
        out.append(float(np.nanquantile(null, conf_level)) if np.isfinite(null).sum() >= 3 else math.nan)
    return out


def _steps(X, k):
    """(trajectory, step, factor index) of each Morris step of the design."""
    T = X.reshape(-1, k + 1, k)
    return [(t, j, int(np.argmax(np.abs(T[t, j + 1] - T[t, j])))) for t in range(T.shape[0]) for j in range(k)]


def analyze(factors, X, Y: dict, base: dict, levels: int, n_boot: int = 1000, conf_level: float = 0.95,
            seed: int = 0, draws: dict | None = None) -> dict:
    """Morris statistics (SALib) per output and factor, the noise floors,
    and `significant`.  Y: {output: values at the design rows (None or NaN
    where undefined)}; base: {output: values at the repeats}; draws:
    {output: (design rows, draws) bootstrap draws of each row}, optional.
    The floor of a (factor, output) is the larger of the repeats' floor
    and, with draws, the floor of the factor's own steps.  A trajectory
    where an output is undefined is left out of that output."""
    from SALib.analyze import morris as morris_analyze
    from SALib.util import _compute_delta

    k = len(factors)
    X = np.asarray(X, float)
    r = X.shape[0] // (k + 1)
    delta = _compute_delta(levels)
    prob = problem(factors)
    names = prob["names"]
    out = {}
    for oid, y in Y.items():
        yt = np.array([math.nan if v is None else v for v in y], float).reshape(r, k + 1)
        ok = np.isfinite(yt).all(axis=1)
        rng = np.random.default_rng(seed)
        floor, sd = noise_floor(base.get(oid, []), int(ok.sum()), delta, rng, n_boot, conf_level)
        entry = {"trajectories": int(ok.sum()), "noise": {"floor": _num(floor), "sd": _num(sd),
                                                          "repeats": int(sum(b is not None for b in base.get(oid, [])))}}
        own = (step_floor(X, k, yt.ravel(), draws[oid], ok, delta, conf_level) if draws and oid in draws
               else [math.nan] * k)
        per = {}
        if ok.sum() >= 2:
            Si = morris_analyze.analyze(prob, X.reshape(r, k + 1, k)[ok].reshape(-1, k), yt[ok].ravel(),
                                        num_resamples=n_boot, conf_level=conf_level, num_levels=levels, seed=seed)
            for i, name in enumerate(names):
                ms, mc = float(Si["mu_star"][i]), float(Si["mu_star_conf"][i])
                fl = max(floor, own[i]) if math.isfinite(own[i]) else floor
                per[name] = {"mu": _num(float(Si["mu"][i])), "mu_star": _num(ms), "mu_star_conf": _num(mc),
                             "sigma": _num(float(Si["sigma"][i])), "step_floor": _num(own[i]),
                             "significant": bool(math.isfinite(fl) and ms - mc > fl)}
        else:  # too few defined trajectories to say anything
            per = {name: {"mu": None, "mu_star": None, "mu_star_conf": None, "sigma": None, "step_floor": None,
                          "significant": False} for name in names}
        entry["factors"] = per
        out[oid] = entry
    return {"delta": delta, "outputs": out}


def robustness(factors, X, holds, fails, conf_level: float = 0.95) -> dict:
    """The fraction of design points where the claim holds, its Wilson
    interval, why it fails, and per factor how often a step of it flips
    the claim."""
    from scipy.stats import binomtest

    h = np.array([math.nan if v is None else v for v in holds], float)
    ok = np.isfinite(h)
    n, kk = int(ok.sum()), int((h[ok] == 1).sum())
    ci = binomtest(kk, n).proportion_ci(conf_level, method="wilson") if n else None
    flips = {factor_name(f): {"flips": 0, "steps": 0} for f in factors}
    names = list(flips)
    k = len(factors)
    for t, j, i in _steps(np.asarray(X, float), k):
        a, b = h[t * (k + 1) + j], h[t * (k + 1) + j + 1]
        if math.isfinite(a) and math.isfinite(b):
            flips[names[i]]["steps"] += 1
            flips[names[i]]["flips"] += int(a != b)
    why = {w: sum(bool(f.get(w)) for f in fails) for w in FAIL_REASONS}
    return {"fraction": kk / n if n else None, "ci": [float(ci.low), float(ci.high)] if ci else None,
            "holds": kk, "points": n, "undefined": int((~ok).sum()), "interval": "Wilson", "conf_level": conf_level,
            "fails": why, "flips": flips}


# ---- from files -------------------------------------------------------------------------
def condition_name(set_name: str, point: str) -> str:
    return f"gsa-{set_name}-{point}"


def build(paths, set_name: str, factors, trajectories: int, levels: int, base_seed: int, repeats: int,
          outputs, frequencies, targets: dict, n_boot: int = 1000, conf_level: float = 0.95,
          boot_seed: int = 0, point_boot: int = 100) -> dict:
    """The morris document of one set from its points' files (matched by
    their `condition` attribute, checked against the points' seeds)."""
    check_factors(factors)
    X = design(factors, trajectories, levels, base_seed)
    required_files(outputs, targets, frequencies)
    names = point_names(X.shape[0], repeats)
    conds = {condition_name(set_name, p): p for p in names}
    rng = np.random.default_rng(boot_seed)
    idx, ignored = val.index(paths, {c: {"base": c} for c in conds})
    pts = []
    for i, (cond, pname) in enumerate(conds.items()):
        roles = idx[cond]
        seed = point_seed(base_seed, i)
        for ds in roles["base"].values():
            got = json.loads(ds.attrs.get("seeds", "{}")).get("base_seed")
            if got != seed:
                raise ValueError(f"{ds.attrs['_path']}: base seed {got}, but point {pname} of set {set_name!r} "
                                 f"runs with {seed} (a stale file or another design)")
        try:
            res = point_outputs(roles, outputs, targets, frequencies, rng, point_boot)
        except val.NotRun as exc:
            raise ValueError(f"point {pname} of set {set_name!r}: {exc}") from None
        res.update(point=pname, seed=seed, u=[float(x) for x in X[i]] if i < X.shape[0] else None)
        pts.append(res)
    design_pts, base_pts = pts[:X.shape[0]], pts[X.shape[0]:]
    all_out = list(dict.fromkeys([o for o in outputs if o not in DERIVED] + list(DERIVED)))
    Y = {o: [p["outputs"][o]["value"] for p in design_pts] for o in all_out}
    B = {o: [p["outputs"][o]["value"] for p in base_pts] for o in all_out}
    D = {o: np.array([p["draws"][o] for p in design_pts]) for o in all_out}
    for p in pts:
        del p["draws"]  # not in the document: n_boot numbers per point and output
    res = analyze(factors, X, Y, B, levels, n_boot, conf_level, boot_seed, draws=D)
    for o, e in res["outputs"].items():
        e["bound_points"] = sum(bool(p["outputs"][o]["bound"]) for p in design_pts)
        e["undefined_points"] = sum(p["outputs"][o]["value"] is None for p in design_pts)
        e["unit"] = "1" if o in DERIVED else next(t.get("unit", "") for t in targets["targets"] if t["id"] == o)
    rob = robustness(factors, X, Y["claim_holds"], [p["fails"] for p in design_pts], conf_level)
    base_holds = [v for v in B["claim_holds"] if v is not None]
    rob["base_repeats_holding"] = [int(sum(base_holds)), len(base_holds)]
    return {"set": set_name, "factors": factors,
            "design": {"method": "Morris (SALib)", "trajectories": int(trajectories), "levels": int(levels),
                       "delta": res["delta"], "points": int(X.shape[0]), "repeats": int(repeats),
                       "overlay_threshold": THRESHOLD, "seed": int(base_seed), "frequencies": [float(f) for f in frequencies],
                       "bootstrap_resamples": int(n_boot), "point_resamples": int(point_boot),
                       "conf_level": conf_level},
            "outputs": res["outputs"], "claim": rob, "points": pts, "ignored": ignored}


def validate_document(doc: dict, targets: dict | None = None) -> None:
    from .attribution import validate_against

    validate_against(doc, schema(targets), "morris document")


def to_json(doc: dict, targets: dict | None = None) -> str:
    validate_document(doc, targets)
    return json.dumps(doc, indent=2, allow_nan=False)


def _f(x, digits=3):
    return "—" if x is None else f"{x:.{digits}g}"


def to_markdown(doc: dict, command: str = "") -> str:
    d, c = doc["design"], doc["claim"]
    lines = [f"# Global sensitivity (Morris), set `{doc['set']}`", "",
             f"{d['trajectories']} trajectories × {len(doc['factors']) + 1} points, {d['levels']} levels "
             f"(step Δ = {d['delta']:.3g} of each factor's range), F–V at "
             + ", ".join(f"{f:g}" for f in d["frequencies"]) + f" Hz; the set's own point repeated {d['repeats']}×",
             "with independent seeds for the noise floor. μ* ± its bootstrap half-width (SALib, "
             f"{d['bootstrap_resamples']} resamples, {d['conf_level']:.0%}); **bold**: significant (the whole",
             "μ* interval above both the repeats' floor and the floor of the factor's own steps, from the",
             "bootstrap over each point's replicates). Effects are per unit of a factor's range.", ""]
    if command:
        lines += ["Made by:", "", f"    {command}", ""]
    lines += ["Factors:", ""]
    for f in doc["factors"]:
        what = f"× {f['scale'][0]:g}–{f['scale'][1]:g}" if "param" in f else "overlay off / on"
        lines.append(f"* `{factor_name(f)}`: {what}" + (f" — {f['why']}" if f.get("why") else ""))
    lines += ["", "## Claim", "",
              f"Peak v/Vmax within {CLAIM_CENTER} ± {CLAIM_HALF_WIDTH} at every frequency and spread < "
              f"{CLAIM_MAX_SPREAD}: holds at {c['holds']} of {c['points']} design points"
              + (f" ({c['fraction']:.2f}, {c['conf_level']:.0%} {c['interval']} interval "
                 f"{c['ci'][0]:.2f}–{c['ci'][1]:.2f})" if c["ci"] else "")
              + f"; {c['undefined']} undefined. Fails on the band at {c['fails']['band']}, on the spread at "
              f"{c['fails']['spread']}; {c['fails']['at_bound']} of the failing points have a peak at the end of "
              "the load grid (a bound: the grid does not bracket it). The set's own point holds in "
              f"{c['base_repeats_holding'][0]} of {c['base_repeats_holding'][1]} repeats.", "",
              "| factor | steps that flip the claim |", "|---|---|"]
    for name, fl in sorted(c["flips"].items(), key=lambda kv: -kv[1]["flips"]):
        lines.append(f"| `{name}` | {fl['flips']} / {fl['steps']} |")
    lines.append("")
    names = [factor_name(f) for f in doc["factors"]]
    for oid, e in doc["outputs"].items():
        n = e["noise"]
        lines += [f"## `{oid}` ({e['unit']})", "",
                  f"Noise floor {_f(n['floor'])} (sd of {n['repeats']} repeats {_f(n['sd'])}); "
                  f"{e['trajectories']} trajectories defined, {e['undefined_points']} points undefined, "
                  f"{e['bound_points']} a bound (peak at the end of the load grid).", "",
                  "| factor | μ* | μ | σ | floor of its steps |", "|---|---|---|---|---|"]
        for name in sorted(names, key=lambda m: -(e["factors"][m]["mu_star"] or 0)):
            s = e["factors"][name]
            ms = "—" if s["mu_star"] is None else f"{_f(s['mu_star'])} ± {_f(s['mu_star_conf'], 2)}"
            lines.append(f"| `{name}` | {'**' + ms + '**' if s['significant'] else ms} | {_f(s['mu'])} | "
                         f"{_f(s['sigma'])} | {_f(s['step_floor'])} |")
        lines.append("")
    if doc.get("ignored"):
        lines += ["## Ignored inputs", ""] + [f"* `{x['file']}`: {x['reason']}" for x in doc["ignored"]] + [""]
    return "\n".join(lines)
