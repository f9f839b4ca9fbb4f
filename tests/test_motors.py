"""The myosin cycle (docs/model/myosin-cycle.md, docs/model/reference-set.md): rate laws, transition rules, the
initial state, and one motor's stationary statistics against the analytic
solution of its Markov chain (generator built here, independently)."""

import math

import numpy as np
import pytest

from myofiber import engine
from myofiber import mechanics as mech
from myofiber import motors as mo
from myofiber.params import resolve


@pytest.fixture(scope="module")
def paper():
    return resolve("paper")


@pytest.fixture(scope="module")
def ref():
    return resolve("reference")


def test_rupture_laws_match_model_md(paper):
    p = paper.to_record()
    for f in (-3.0, 0.0, 2.0, 5.0):
        assert mo.k_break1(f, p) == pytest.approx(166 * math.exp(-f / 3) + 3.32 * math.exp(f / 1.2), rel=1e-12)
    for f in (5.0001, 8.0, 20.0):
        assert mo.k_break1(f, p) == pytest.approx(178.45 + 166 * math.exp(-f / 3) + 12.45 * math.exp(f / 5), rel=1e-12)
    for f in (-2.0, 0.0, 4.0, 15.0):
        assert mo.k_break2(f, p) == pytest.approx(199 * math.exp(-f / 1.5) + 8.3 * math.exp(f / 5), rel=1e-12)


def test_binding_law(paper, ref):
    for ps, q, beta_expected in ((paper, 2.0, 7.31), (ref, 3.0, 10.96)):
        p = ps.to_record()
        beta, pref = mo.bind_constants(p)
        assert beta == pytest.approx(q * 5.5 ** 2 / (2 * 4.14), rel=1e-12)
        assert beta == pytest.approx(beta_expected, abs=0.01)
        for u in (0.0, 2.0, -7.0):
            U = u / 5.5
            expect = math.sqrt(beta / math.pi) * 2 * 200 * math.exp(-beta * U * U) / (1 + math.erf(0.3 * math.sqrt(beta)))
            assert mo.k_bind(u, beta, pref, p) == pytest.approx(expect, rel=1e-12)


def test_pi_laws(paper, ref):
    assert mo.pi_rebind_rate(paper.to_record()) == 0.0
    assert mo.pi_release_rate(paper.to_record()) == 250.0
    p20 = resolve("paper", overrides=["Pi=20"]).to_record()
    assert mo.pi_rebind_rate(p20) == pytest.approx(1000 * 20 / (1.9 + 20), rel=1e-12)  # ~913 s^-1
    assert mo.pi_rebind_rate(p20) == pytest.approx(913, abs=1)
    pr = ref.to_record()
    assert mo.pi_release_rate(pr) == pytest.approx(250 * math.exp(-0.005 / 2.555), rel=1e-12)


def test_srx_and_swing_laws(paper):
    p = paper.to_record()
    assert mo.srx_on_rate(100.0, p) == pytest.approx(200 * math.exp(100 / 40))
    assert mo.srx_off_rate(100.0, p) == pytest.approx(1000 * math.exp(-100 / 40))
    assert mo.madppi_srx_rate(100.0, p) == 0.0
    assert mo.swing_rate(1.0, 0.0, p) == pytest.approx(1700 * math.exp(4 / 5))
    assert mo.swing_rate(5.0, 0.0, p) == 0.0
    assert mo.swing_rate(1.0, 6.0, p) == 0.0
    assert mo.swing_new_d(1.0, 0.0, p) == pytest.approx(2.0)
    assert mo.swing_new_d(-20.0, 1.0, p) == 6.0  # capped exactly at Ls
    assert mo.swing_new_d(-20.0, 5.999999, p) == 6.0


def test_transition_rules(paper, ref):
    p, r = paper.to_record(), ref.to_record()
    # AM*ADP.Pi at full stroke: paper releases Pi (-> AM.ADP) or ruptures (-> M.ADP.Pi, keeps d)
    out = mo.attached_rates(mo.AMDPI, 1.0, 6.0, 1.0, p)
    assert out[0] == 0.0 and out[1] == 250.0 and out[2] == pytest.approx(mo.k_break1(1.0, p))
    assert mo.attached_transition(mo.AMDPI, 1, 1.0, 6.0, p)[:2] == (mo.AMADP, 6.0)
    assert mo.attached_transition(mo.AMDPI, 2, 1.0, 6.0, p)[:2] == (mo.MADPPI, 6.0)
    assert mo.attached_transition(mo.AMDPI, 2, 1.0, 2.0, p)[:2] == (mo.MADPPI, 2.0)
    assert mo.attached_transition(mo.AMDPI, 1, 1.0, 2.0, p)[:2] == (mo.AMDP, 2.0)
    # reference: rupture only at full stroke, straight to M.ATP
    out = mo.attached_rates(mo.AMDPI, 1.0, 6.0, 1.0, r)
    assert out[1] == 0.0 and out[2] > 0
    assert mo.attached_transition(mo.AMDPI, 2, 1.0, 6.0, r)[:2] == (mo.MATP, 0.0)
    # AM*ADP swing that reaches Ls becomes AM.ADP
    assert mo.attached_transition(mo.AMDP, 0, -10.0, 3.0, p)[:2] == (mo.AMADP, 6.0)
    assert mo.attached_transition(mo.AMDP, 0, 4.0, 3.0, p)[:2] == (mo.AMDP, 3.5)
    assert mo.attached_transition(mo.AMDP, 2, 4.0, 3.0, p)[:2] == (mo.MATP, 0.0)
    # guard divides ruptures
    out = mo.attached_rates(mo.AMADP, 2.0, 6.0, 10.0, p)
    assert out[0] == 300.0 and out[1] == pytest.approx(mo.k_break2(2.0, p) / 10)


def test_initial_motors(paper, ref):
    for ps in (paper, ref):
        p = ps.to_record()
        n_thick, node = mech.geometry(ps)
        mint, mflt, owner = engine._fresh_motors(p, node, int(ps["N_sites"]))
        state, d, site, const = engine.motor_views(mint, mflt)
        na = int(ps["Na"])
        nm = node.shape[0]
        assert np.all(const[nm - na:]) and not np.any(const[: nm - na])
        assert np.all(state[nm - na:] == mo.AMDPI) and np.all(state[: nm - na] == mo.SRX)
        assert np.all(d == 0)
        for i in range(nm - na, nm):
            j = site[i]
            assert abs(j * ps["la"] - node[i] * ps["lm"]) <= ps["la"] / 2 + 1e-12
            assert owner[j] == i
        assert len(set(site[site >= 0])) == na and np.all(site[: nm - na] == -1)


# ---- one motor: analytic stationary Markov chain ---------------------------
MACRO = ["SRX", "M.ATP", "M.ADP.Pi", "AM*ADP.Pi", "AM*ADP", "AM.ADP", "SRX.ADP.Pi"]


def _chain(ps, R):
    """Generator of a single motor on rigid filaments under length control:
    its force is q (X_j - Y + d), F_thick = 0 while detached, the guard is
    on (fewer than guard_n attached).  Built from docs/model/myosin-cycle.md directly."""
    g = ps["guard_factor"] if ps["guard_n"] > 1 else 1.0
    q, la, Ls, fa = ps["q"], ps["la"], ps["Ls"], ps["fa"]
    n_thick, node = mech.geometry(ps)
    Y = node[0] * ps["lm"]
    beta = ps["q_bind"] * la ** 2 / (2 * ps["kBT"])
    pref = math.sqrt(beta / math.pi) * 2 * ps["xi"] / (1 + math.erf(0.3 * math.sqrt(beta)))
    sites = [j for j in range(int(ps["N_sites"])) if abs((j * la - Y) / la) <= ps["bind_cutoff_U"]]

    def kb1(f):
        if f <= ps["b1_f_switch"]:
            return ps["b1_catch_a"] * math.exp(-f / ps["b1_catch_f"]) + ps["b1_slip_lo_a"] * math.exp(f / ps["b1_slip_lo_f"])
        return ps["b1_hi_c"] + ps["b1_catch_a"] * math.exp(-f / ps["b1_catch_f"]) + ps["b1_slip_hi_a"] * math.exp(f / ps["b1_slip_hi_f"])

    def kb2(f):
        return ps["b2_catch_a"] * math.exp(-f / ps["b2_catch_f"]) + ps["b2_slip_a"] * math.exp(f / ps["b2_slip_f"])

    kpi = ps["kPi"] * math.exp(-ps["Pi"] / ps["kPi_Pi_scale"])
    kmpi = ps["kmax_Pi"] * ps["Pi"] / (ps["cM_Pi"] + ps["Pi"])
    ref_full = bool(ps["full_stroke_pi_rupture_only"])
    key = lambda d: round(d, 9)
    forces = []

    def out(s):
        name = s[0]
        res = []
        if name == "SRX":
            res.append((("M.ATP",), ps["k01"]))
        elif name == "SRX.ADP.Pi":
            res.append((("M.ADP.Pi", s[1]), ps["k01"]))
        elif name == "M.ATP":
            res.append((("SRX",), ps["k10"]))
            res.append((("M.ADP.Pi", 0.0), ps["kh"] * g))
        elif name == "M.ADP.Pi":
            d = s[1]
            for j in sites:
                U = (j * la - Y) / la
                res.append((("AM*ADP.Pi", j, d), pref * math.exp(-beta * U * U) * R * g))
            if ps["madppi_srx_factor"] > 0:
                res.append((("SRX.ADP.Pi", d), ps["madppi_srx_factor"] * ps["k10"]))
        else:
            j = s[1]
            d = s[2] if len(s) > 2 else Ls
            f = q * (j * la - Y + d)
            forces.append(f)
            if name in ("AM*ADP.Pi", "AM*ADP") and d < Ls and f < fa:
                nd = Ls if (fa - f) / q >= Ls - d else d + (fa - f) / q
                rate = ps["ks0"] * math.exp((fa - f) / fa)
                if name == "AM*ADP" and nd >= Ls:
                    res.append((("AM.ADP", j), rate))
                else:
                    res.append(((name, j, key(nd)), rate))
            if name == "AM*ADP.Pi":
                if d >= Ls and ref_full:
                    res.append((("M.ATP",), kb1(f) / g))
                else:
                    res.append(((("AM.ADP", j) if d >= Ls else ("AM*ADP", j, d)), kpi))
                    res.append((("M.ADP.Pi", d), kb1(f) / g))
            elif name == "AM*ADP":
                res.append((("AM*ADP.Pi", j, d), kmpi))
                res.append((("M.ATP",), kb2(f) / g))
            else:
                res.append((("M.ATP",), ps["kADP"]))
                res.append((("M.ATP",), kb2(f) / g))
        return [(t, r) for t, r in res if r > 0]

    idx, trans, todo = {("SRX",): 0}, {}, [("SRX",)]
    while todo:
        s = todo.pop()
        trans[s] = out(s)
        for t, _ in trans[s]:
            if t not in idx:
                idx[t] = len(idx)
                todo.append(t)
    n = len(idx)
    Q = np.zeros((n, n))
    for s, lst in trans.items():
        for t, r in lst:
            if t != s:
                Q[idx[s], idx[t]] += r
    np.fill_diagonal(Q, -Q.sum(axis=1))
    A = np.vstack([Q.T, np.ones(n)])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    pi = np.linalg.lstsq(A, b, rcond=None)[0]
    macro = np.array([MACRO.index(s[0]) for s in idx])
    occ = np.array([pi[macro == m].sum() for m in range(len(MACRO))])
    flux_out = np.zeros(len(MACRO))
    for s, k in idx.items():
        for t, r in trans[s]:
            if MACRO.index(t[0]) != macro[k]:
                flux_out[macro[k]] += pi[k] * r
    with np.errstate(divide="ignore", invalid="ignore"):
        dwell = occ / flux_out
    return occ, dwell, np.array(forces), n


@pytest.mark.parametrize("set_name,extra", [
    ("paper", ["Pi=20", "guard_n=0"]),   # Pi rebinding on, guard off
    # the reference's motor rules; its motor on the anchored node (Y = 0) has
    # no site at u < fa/q - Ls, so the motor is moved off the anchor here
    ("reference", ["k_anchor=1e9", "motor_on_anchor=false"]),
])
def test_single_motor_stationary_statistics(set_name, extra):
    overrides = ["Nm=1", "Na=0", "k_thin=1e9", "k_thick=1e9",
                 # motor at Y = 9.1 nm: a site at u = -3.6 nm, so full strokes
                 # (AM.ADP, the Ls cap) are frequent
                 "lm=9.1",
                 # move the k_break1 branch point off the chain's forces (the
                 # post-swing force is exactly fa = 5 pN, where the law jumps)
                 "b1_f_switch=7.77", "record_dt=0.01"] + extra
    ps = resolve(set_name, overrides=overrides)
    R = 0.6
    occ, dwell, forces, n_micro = _chain(ps, R)
    assert n_micro > 10
    assert np.all(occ[:5] > 1e-3)  # the cycle's states are visited
    if set_name == "paper":
        assert occ[5] > 1e-3          # full strokes (AM.ADP) too
    assert np.min(np.abs(forces - ps["b1_f_switch"])) > 1e-3
    n_rep, T = 16, 60.0
    occ_s = np.zeros((n_rep, len(MACRO)))
    dwell_s = np.full((n_rep, len(MACRO)), np.nan)
    y0 = np.zeros(35)
    ss = np.random.SeedSequence(7)
    for r, child in enumerate(ss.spawn(n_rep)):
        res = engine.run_phase(ps, y0, 0.0, T, np.empty(0), 0.0, "length", seed=child,
                               r_active_fixed=R)
        st = res.diagnostics["state_time"]
        en = res.diagnostics["state_entries"]
        for m, name in enumerate(MACRO):
            occ_s[r, m] = st[name] / T
            if en[name] > 0:
                dwell_s[r, m] = st[name] / en[name]
        assert res.diagnostics["guard_time"] == pytest.approx(T if ps["guard_n"] > 1 else 0.0)
    assert np.allclose(occ_s.sum(axis=1), 1.0)
    for m, name in enumerate(MACRO):
        if occ[m] < 1e-4:  # (nearly) unreachable: must stay (nearly) empty
            assert occ_s[:, m].mean() < 1e-3, name
            continue
        mean, se = occ_s[:, m].mean(), occ_s[:, m].std(ddof=1) / math.sqrt(n_rep)
        assert abs(mean - occ[m]) <= 3 * se + 1e-12, (name, mean, occ[m], se)
        ok = np.isfinite(dwell_s[:, m])
        if ok.sum() < n_rep // 2:  # too rarely entered for a dwell estimate
            continue
        dm, dse = dwell_s[ok, m].mean(), dwell_s[ok, m].std(ddof=1) / math.sqrt(ok.sum())
        assert abs(dm - dwell[m]) <= 3 * dse, (name, "dwell", dm, dwell[m], dse)


@pytest.mark.parametrize("set_name", ["paper", "reference"])
def test_rates_in_lanes_equal_rates_one_by_one(set_name):
    """The engine's refresh takes the attached motors' rate exponentials for
    all of them at once (motors.rate_exponentials_lanes, in SIMD lanes) and
    builds the rates from them; a single motor's update calls
    attached_rates_k.  Both must give the same bits, on both sides of every
    branch of the laws."""
    from myofiber import numerics as nu

    p = resolve(set_name).to_record()
    k_pi, k_reb = mo.pi_release_rate(p), mo.pi_rebind_rate(p)
    rng = np.random.default_rng(11)
    forces = np.concatenate([rng.uniform(-30.0, 30.0, 40), [p["fa"], p["b1_f_switch"], 0.0, -1e-9, 1e-9, 400.0]])
    cases = [(s, f, d, gr) for s in (mo.AMDPI, mo.AMDP, mo.AMADP) for f in forces
             for d in (0.0, 0.5 * p["Ls"], p["Ls"]) for gr in (1.0, 2.5)]
    n = len(cases)
    x = np.full((3, -(-n // nu.LANES) * nu.LANES), np.nan)  # the padding lanes are scratch
    for a, (s, f, d, gr) in enumerate(cases):
        x[0, a] = f
        x[1, a], x[2, a] = mo.rate_scales(s, f, p)
    mo.rate_exponentials_lanes(x[0], x[1], x[2], n, p["fa"])
    for a, (s, f, d, gr) in enumerate(cases):
        lanes = mo.rates_of_exponentials(s, f, d, gr, p, k_pi, k_reb, x[0, a], x[1, a], x[2, a])
        assert lanes == mo.attached_rates_k(s, f, d, gr, p, k_pi, k_reb), (s, f, d, gr)
