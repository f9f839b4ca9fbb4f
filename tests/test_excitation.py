"""Excitation kernel (docs/model/excitation.md; issue 2 acceptance)."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from myofiber import excitation as E
from myofiber import params as P


def test_action_potential_shape(paper, reference):
    rec = paper.to_record()
    sp = np.array([10.0])
    V = lambda t, r=rec: E.membrane_potential(t, r, sp, 1e9)[0]
    assert V(5.0) == paper.V0
    assert V(10.5) == pytest.approx(35.0)
    assert V(10.0) == pytest.approx(115 * np.exp(-3) - 80)
    assert V(12.5) == pytest.approx(115 * np.exp(-3) - 80)
    assert V(50.0) == pytest.approx(115 * np.exp(-1.5 * 39.5) - 80)
    rr = reference.to_record()
    assert V(10.0, rr) == pytest.approx(35.0)            # no rising phase
    assert V(13.9, rr) == pytest.approx(115 * np.exp(-1.5 * 3.9) - 80)
    assert V(14.1, rr) == reference.V0                    # outside the 4 ms window
    # the train stops at t_off
    assert E.membrane_potential(10.5, rec, sp, 10.2)[0] == paper.V0
    # dV/dt is the derivative of V
    for t in (10.2, 11.3, 20.0):
        h = 1e-6
        num = (V(t + h) - V(t - h)) / (2 * h)
        assert E.membrane_potential(t, rec, sp, 1e9)[1] == pytest.approx(num, rel=1e-5, abs=1e-6)


def test_spike_train():
    assert E.spike_train(0.0, 0, 100).size == 0
    assert E.spike_train(-5.0, 0, 100).size == 0
    sp = E.spike_train(40, 0, 100)
    np.testing.assert_allclose(sp, [0, 25, 50, 75])
    assert E.spike_train(100, 0, 200).size == 20


def test_ryr_generator_conserves_and_obeys_detailed_balance(paper):
    rec = paper.to_record()
    M = np.empty((10, 10))
    for V in (-80.0, -20.0, 35.0):
        E.ryr_matrix(V, rec, M)
        np.testing.assert_allclose(M.sum(axis=0), 0, atol=1e-12)
        # Kolmogorov criterion on every square C_m, C_m+1, O_m+1, O_m
        for m in range(4):
            c, c1, o, o1 = m, m + 1, 5 + m, 6 + m
            fwd = M[c1, c] * M[o1, c1] * M[o, o1] * M[c, o]
            bwd = M[o, c] * M[o1, o] * M[c1, o1] * M[c, c1]
            assert fwd == pytest.approx(bwd, rel=1e-12)


def test_jacobian_matches_finite_differences(reference):
    rec = reference.to_record()
    sp = E.spike_train(40, 0, 100)
    _, S, _ = E.simulate(reference, 40, 30, 1.0)
    y = S[-2] * (1 + 0.1 * np.random.default_rng(1).random(E.N_STATE))
    J = np.empty((35, 35))
    E.jacobian(26.0, y, rec, sp, 100.0, J)
    Jn = np.empty((35, 35))
    for j in range(35):
        h = 1e-6 * max(abs(y[j]), 1e-3)
        yp, ym = y.copy(), y.copy()
        yp[j] += h
        ym[j] -= h
        fp, fm = np.empty(35), np.empty(35)
        E.rhs(26.0, yp, rec, sp, 100.0, fp)
        E.rhs(26.0, ym, rec, sp, 100.0, fm)
        Jn[:, j] = (fp - fm) / (2 * h)
    scale = np.abs(Jn) + 1e-6 * np.abs(Jn).max()
    assert np.max(np.abs(J - Jn) / scale) < 1e-6


def test_conservation_over_100hz_train(paper):
    y0 = E.rest_state(paper)
    before = E.conserved_totals(y0, paper)
    _, S, _ = E.simulate(paper, 100, 200, 0.5, y0=y0)
    assert before["ryr"] == pytest.approx(1.0, abs=1e-12)
    assert before["Tn"] == pytest.approx(paper.Tn_tot, rel=1e-12)
    for y in S[::20]:
        # calsequestrin and parvalbumin totals are structural (free = total -
        # bound); what can fail is the bound amount leaving [0, total]
        for i in (E.TSR_CSCA, E.GSR_CSCA):
            assert 0.0 <= y[i] <= paper.Cs_tot
        after = E.conserved_totals(y, paper)
        for k, v in before.items():
            assert after[k] == pytest.approx(v, rel=1e-9, abs=1e-12), k
    # the train really moved calcium around (the test is not vacuous)
    assert S[:, E.TSR_CA].min() < 0.9 * y0[E.TSR_CA]


def test_rest_state_is_fixed_point_and_matches_model_md(paper):
    rec = paper.to_record()
    y = E.rest_state(paper)
    dy = np.empty(35)
    E.rhs(0.0, y, rec, np.empty(0), -1.0, dy)
    assert np.all(np.abs(dy) < 1e-8 * np.maximum(np.abs(y), 1e-300) + 1e-300)
    d = E.derived_outputs(y[None], paper)
    # docs/model/excitation.md#dhpr-ryr-coupling, docs/model/protocols.md: C0 ~ 0.87, C1 ~ 0.12, r ~ 4.2e-5, Ca_MP ~ 0.5, R_active ~ 0.07
    assert y[0] == pytest.approx(0.87, abs=0.005) and y[1] == pytest.approx(0.12, abs=0.005)
    assert d["r_open"][0] == pytest.approx(4.2e-5, rel=0.02)
    assert d["Ca_MP"][0] == pytest.approx(0.49, rel=0.02)
    assert d["R_active"][0] == pytest.approx(0.068, rel=0.02)


def test_reference_set_reproduces_authors_program(reference):
    """Issue 2: the authors' program at 40 Hz from t = 0 (section-10 state)."""
    t, S, _ = E.simulate(reference, 40, 100, 1.0)
    d = E.derived_outputs(S, reference)
    for ms, target in ((10, 0.18867), (50, 0.22387), (100, 0.27635)):
        assert d["R_active"][ms] == pytest.approx(target, rel=3e-3), ms
    assert S[10, E.TMP + E.CA] == pytest.approx(1.5123, rel=3e-3)


def _scipy_solve(ps, frequency, duration, t_off=None):
    """Independent tight solve: LSODA, rtol 1e-9, piecewise between the
    breakpoints of V(t) (spike onsets, peaks, window ends)."""
    rec = ps.to_record()
    t_off = duration if t_off is None else t_off
    sp = E.spike_train(frequency, 0.0, t_off)
    f = lambda t, y: (lambda d: (E.rhs(t, y, rec, sp, t_off, d), d)[1])(np.empty(35))
    bps = {0.0, duration}
    for s in sp:
        bps.update(b for b in (s, s + ps.ap_t_peak, s + ps.ap_window) if b < duration)
    bps = sorted(bps)
    teval = np.arange(0, duration + 1e-9, 0.1)
    y = E.rest_state(ps)
    out = np.empty((teval.size, 35))
    for a, b in zip(bps[:-1], bps[1:]):
        sel = (teval >= a) & (teval <= b)
        sol = solve_ivp(f, (a, b), y, method="LSODA", rtol=1e-9, atol=1e-12, t_eval=teval[sel], first_step=1e-6)
        assert sol.success
        out[sel] = sol.y.T
        y = sol.y[:, -1] if sol.t.size and sol.t[-1] == b else solve_ivp(
            f, (a, b), y, method="LSODA", rtol=1e-9, atol=1e-12, first_step=1e-6).y[:, -1]
    return teval, out


@pytest.mark.parametrize("frequency, duration, t_off", [(1.0, 150.0, 150.0), (100.0, 200.0, 200.0)],
                         ids=["twitch", "100Hz"])
def test_agrees_with_tight_scipy_solve(paper, frequency, duration, t_off):
    t, ref = _scipy_solve(paper, frequency, duration, t_off)
    _, S, _ = E.simulate(paper, frequency, duration, 0.1, t_off)
    a, b = E.derived_outputs(S, paper), E.derived_outputs(ref, paper)
    for k in ("R_active", "Ca_MP"):
        err = np.max(np.abs(a[k] - b[k])) / np.max(np.abs(b[k]))
        assert err < 5e-3, (k, err)


def test_c_avail_scales_troponin_calcium(paper):
    """c_avail multiplies [Ca]_BMP in the troponin binding rates only."""
    low = P.resolve(overrides=["c_avail=0.71"])
    y = E.rest_state(paper)
    d1, d2 = np.empty(35), np.empty(35)
    E.rhs(0.0, y, paper.to_record(), np.empty(0), -1.0, d1)
    E.rhs(0.0, y, low.to_record(), np.empty(0), -1.0, d2)
    on = paper.kon_Tn * y[E.BMP + E.CA]
    assert d1[E.T0] - d2[E.T0] == pytest.approx(-on * (1 - 0.71) * y[E.T0], rel=1e-9)
    np.testing.assert_array_equal(d1[E.TMP:E.BMP], d2[E.TMP:E.BMP])


def test_ryr_flux_is_the_generator_applied(paper):
    """ryr_flux (the step's M y, built as flows) encodes the same scheme as
    the generator of ryr_matrix."""
    rec = paper.to_record()
    rng = np.random.default_rng(3)
    M = np.empty((10, 10))
    for V in (-80.0, -20.0, 35.0):
        E.ryr_matrix(V, rec, M)
        kD, kmD = E.sensor_rates(V, rec)
        for _ in range(5):
            y = rng.random(E.N_STATE)
            out = np.full(E.N_STATE, 7.0)
            E.ryr_flux(y, kD, kmD, rec["kR"], rec["kmR"], rec["gamma"], out)
            np.testing.assert_allclose(out[:10], M @ y[:10], rtol=1e-12, atol=1e-12 * np.abs(M).max())
            assert abs(out[:10].sum()) < 1e-12 * np.abs(M).max()  # probability is conserved
            assert np.all(out[10:] == 7.0)  # only the RyR states are written


def _train(rec, y0, straight, t_end=60.0):
    """A 100 Hz train from rest with the straight-line LU on or off."""
    ws = list(E.make_workspace(rec))
    fits = ws[-1]
    ws[-1] = straight
    y = y0.copy()
    E.advance(y, 0.0, t_end, rec, E.spike_train(100.0, 0.0, 1e3), 1e3, tuple(ws))
    return y, fits


@pytest.mark.parametrize("name", ["paper", "reference"])
def test_straight_line_lu_is_bit_identical_to_the_plan(name):
    """lu_generated fits both sets' plan and gives the plan's loops' results
    bit for bit (same operations, same order) through a 100 Hz train."""
    ps = P.resolve(name)
    rec, y0 = ps.to_record(), E.rest_state(ps)
    y_loops, fits = _train(rec, y0, False)
    y_straight, _ = _train(rec, y0, True)
    assert fits
    assert np.array_equal(y_loops, y_straight)


def test_other_pattern_falls_back_to_the_plan(paper):
    """A set whose Jacobian has another pattern (parvalbumin on) does not
    use the straight-line LU, and its loops still solve the step: the same
    result as with parvalbumin rates so small that they change nothing."""
    ps = P.resolve("paper", overrides=["kon_PaCa=1e-300", "koff_PaCa=1e-300"])
    rec = ps.to_record()
    y, fits = _train(rec, E.rest_state(ps), False, t_end=20.0)
    assert not fits
    y_ref, _ = _train(paper.to_record(), E.rest_state(paper), True, t_end=20.0)
    np.testing.assert_allclose(y, y_ref, rtol=1e-9, atol=1e-12)


def test_generated_lu_module_is_current():
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "workflow/scripts/make_lu.py", "--check"], cwd=root,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_restep_is_a_step_from_the_same_start(paper):
    """ros2_stages(fresh=False) reuses the start of the latest step on its
    workspace and gives ros2_step's result bit for bit, inside an AP and
    between APs."""
    rec = paper.to_record()
    sp = E.spike_train(100.0, 0.0, 1e3)
    y0 = E.rest_state(paper)
    E.advance(y0, 0.0, 20.2, rec, sp, 1e3, E.make_workspace(rec))  # inside the 3rd AP
    for t0 in (20.2, 26.0):
        ws = E.make_workspace(rec)
        ahead = y0.copy()
        E.ros2_step(t0, ahead, 0.01, rec, sp, 1e3, ws)
        for h in (0.003, 0.0071, 0.01):
            a, b = y0.copy(), y0.copy()
            E.ros2_stages(t0, a, h, rec, sp, 1e3, *ws, False)
            E.ros2_step(t0, b, h, rec, sp, 1e3, E.make_workspace(rec))
            assert np.array_equal(a, b)
        assert not np.array_equal(ahead, y0)


def test_restart_keeps_the_jacobian_and_the_conservation_laws(paper):
    """ros2_restart, the engine's step taken again after a binding or
    detachment: from the start whose Jacobian is on the workspace it is
    ros2_step bit for bit; from another start (a regulatory unit moved from
    D2 to A, 0.05 ms = five AP steps after the Jacobian's, inside an AP) it
    keeps every conserved total to round-off and stays within a few times
    the step's own error (a fresh step against two half steps) of a fresh
    step."""
    rec = paper.to_record()
    sp = E.spike_train(100.0, 0.0, 1e3)
    y0 = E.rest_state(paper)
    E.advance(y0, 0.0, 20.2, rec, sp, 1e3, E.make_workspace(rec))  # inside the 3rd AP
    h = rec["h_ap"]
    ws = E.make_workspace(rec)
    a = y0.copy()
    E.ros2_step(20.2, a, h, rec, sp, 1e3, ws)  # leaves its Jacobian on ws
    c = y0.copy()
    E.ros2_restart(20.2, c, h, rec, sp, 1e3, *ws)
    assert np.array_equal(a, c)
    y1 = y0.copy()
    E.advance(y1, 20.2, 20.25, rec, sp, 1e3, E.make_workspace(rec))
    du = 0.5 * min(y1[E.D2], rec["Tn_tot"] / rec["N_sites"])
    y1[E.D2] -= du
    y1[E.A] += du
    before = E.conserved_totals(y1, paper)
    r, f, g = y1.copy(), y1.copy(), y1.copy()
    E.ros2_restart(20.25, r, h, rec, sp, 1e3, *ws)
    E.ros2_step(20.25, f, h, rec, sp, 1e3, E.make_workspace(rec))
    E.ros2_step(20.25, g, h / 2, rec, sp, 1e3, E.make_workspace(rec))
    E.ros2_step(20.25 + h / 2, g, h / 2, rec, sp, 1e3, E.make_workspace(rec))
    after = E.conserved_totals(r, paper)
    for k, v in before.items():
        assert after[k] == pytest.approx(v, rel=1e-12, abs=1e-14), k
    scale = np.maximum(np.abs(f), 1e-12)
    own = np.max(np.abs(f - g) / scale)
    assert 0.0 < own and np.max(np.abs(r - f) / scale) < 10.0 * own
