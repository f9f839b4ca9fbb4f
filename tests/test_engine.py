"""The event loop of docs/model/engine.md: reproducibility, agreement of the direct
method with a plain First Reaction Method, invariants, slips."""

import numpy as np
import pytest
from scipy import stats

from myofiber import engine
from myofiber import excitation as ex
from myofiber.params import resolve


@pytest.fixture(scope="module")
def paper():
    return resolve("paper")


@pytest.fixture(scope="module")
def activated(paper):
    """Excitation state after the 0.5 s, 40 Hz ODE-only activation (§8)."""
    rec = paper.to_record()
    t_act, t_off = 500.0, 1000.0
    spikes = ex.spike_train(40.0, 0.0, t_off)
    y = ex.rest_state(paper, rec)
    ex.advance(y, 0.0, t_act, rec, spikes, t_off, ex.make_workspace(rec))
    return y, t_act, spikes, t_off


def _run(ps, act, duration, control="force", load=100.0, seed=1, **kw):
    y, t_act, spikes, t_off = act
    return engine.run_phase(ps, y, t_act, duration, spikes, t_off, control, load, seed=seed, **kw)


def _arrays(res):
    return [res.t, res.x_load, res.force, res.R_active, res.Ca_MP, res.n_attached, res.n_active,
            res.atp_cum, res.f_mean_int, res.cycle_t_end, res.cycle_swing, res.y_exc_end]


def test_same_seed_bit_identical(paper, activated):
    a = _run(paper, activated, 0.1, seed=5)
    b = _run(paper, activated, 0.1, seed=np.random.SeedSequence(5))
    for x, y in zip(_arrays(a), _arrays(b)):
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True)
    assert a.diagnostics["events_by_type"] == b.diagnostics["events_by_type"]
    c = _run(paper, activated, 0.1, seed=6)
    assert not np.array_equal(a.x_load, c.x_load)
    assert a.diagnostics["n_events"] > 1000


def test_input_state_not_mutated(paper, activated):
    y0 = activated[0].copy()
    res = _run(paper, activated, 0.02)
    assert np.array_equal(activated[0], y0)
    assert not np.array_equal(res.y_exc_end, y0)


def test_direct_method_agrees_with_frm(paper, activated):
    """Dwell-time distributions (ATP cycle durations, hydrolysis to the next
    return to M.ATP) and cycle swings of the direct method and of a plain
    First Reaction Method: two-sample KS tests."""
    dur = {"direct": [], "frm": []}
    swing = {"direct": [], "frm": []}
    natt = {"direct": [], "frm": []}
    for method in dur:
        for r, child in enumerate(np.random.SeedSequence(77 if method == "direct" else 78).spawn(5)):
            res = _run(paper, activated, 0.3, seed=child, method=method)
            if res.slipped:  # early slips (a few % at this load) are part of the model
                continue
            dur[method].append(res.cycle_t_end - res.cycle_t_start)
            swing[method].append(res.cycle_swing)
            natt[method].append(res.n_attached[100:].mean())
    assert len(dur["direct"]) >= 3 and len(dur["frm"]) >= 3
    a, b = np.concatenate(dur["direct"]), np.concatenate(dur["frm"])
    assert a.size > 1000 and b.size > 1000
    assert stats.ks_2samp(a, b).pvalue > 0.01
    assert stats.ks_2samp(np.concatenate(swing["direct"]), np.concatenate(swing["frm"])).pvalue > 0.01
    # and the KS test has power here: a 20% slower process is rejected
    assert stats.ks_2samp(a, 1.2 * b).pvalue < 0.01
    assert abs(np.mean(natt["direct"]) - np.mean(natt["frm"])) < 0.15 * np.mean(natt["frm"])


def test_force_control_balance_and_ramp(paper, activated):
    res = _run(paper, activated, 0.2, load=120.0, seed=3)
    assert not res.slipped
    T = np.minimum(paper["load_rate"] * res.t, 120.0)
    np.testing.assert_allclose(res.force, T, rtol=1e-9, atol=1e-9)
    assert np.all(res.n_attached >= 1)


def test_length_control(paper, activated):
    res = _run(paper, activated, 0.2, control="length", seed=4)
    assert not res.slipped
    assert np.all(res.x_load == 0.0)
    assert np.all(np.isfinite(res.force)) and res.force[-50:].mean() > 50.0  # develops isometric force


def test_invariants(paper, activated):
    # an early slip (a few % of runs) would blank the records: take the first
    # seed whose run holds the load
    res = next(r for r in (_run(paper, activated, 0.3, load=80.0, seed=s) for s in range(9, 15))
               if not r.slipped)
    dg = res.diagnostics
    assert dg["site_violations"] == 0
    sites = res.motor_state_end["site"]
    att = sites[sites >= 0]
    assert len(set(att.tolist())) == att.size
    assert np.all(np.diff(res.atp_cum) >= 0)
    assert res.atp_cum[-1] == dg["n_hydrolyses"] == dg["events_by_type"]["hydrolysis"]
    assert np.all(res.n_active >= paper["Na"])
    assert np.all((res.cycle_swing >= 0) & (res.cycle_swing <= paper["Ls"]))
    assert np.all(np.diff(res.cycle_t_end) >= 0)
    assert len(res.t) == round(0.3 / paper["record_dt"]) + 1
    # f_mean_int: integral of the mean force of attached motors, = T/n_att dt
    assert np.all(res.f_mean_int >= 0)
    assert dg["n_events"] == sum(dg["events_by_type"].values())
    # A follows the attached motors (§4), troponin conserved
    y = res.y_exc_end
    n_end = int((sites >= 0).sum())
    assert y[ex.A] == pytest.approx(paper["Tn_tot"] * n_end / paper["N_sites"], rel=1e-12)
    assert y[ex.TN:ex.TN + 7].sum() == pytest.approx(paper["Tn_tot"], rel=1e-10)
    if dg["d2_clamps"] == 0:
        c0 = ex.conserved_totals(activated[0], paper)
        c1 = ex.conserved_totals(y, paper)
        assert c1["Ca"] == pytest.approx(c0["Ca"], rel=1e-9)


def test_slip_is_flagged_not_raised(paper, activated):
    res = _run(paper, activated, 0.3, load=2000.0, seed=2)
    assert res.slipped and 0 < res.t_slip < 0.3
    k = int(np.ceil(res.t_slip / paper["record_dt"]))
    assert np.all(np.isnan(res.x_load[k + 1:])) and np.all(res.atp_cum[k + 1:] == -1)
    assert np.all(np.isfinite(res.x_load[: int(res.t_slip / paper["record_dt"]) + 1]))
    # no motor attached at the start of a force-control phase: slip at t = 0
    st = {k: v.copy() if hasattr(v, "copy") else v for k, v in res.motor_state_end.items()}
    st["state"][:] = 0
    st["site"][:] = -1
    res2 = _run(paper, activated, 0.05, load=10.0, motor_state0=st)
    assert res2.slipped and res2.t_slip == 0.0


def test_chaining_phases(paper, activated):
    y, t_act, spikes, t_off = activated
    a = engine.run_phase(paper, y, t_act, 0.1, spikes, t_off, "length", seed=1)
    b = engine.run_phase(paper, a.y_exc_end, t_act + 100.0, 0.1, spikes, t_off, "length",
                         seed=2, motor_state0=a.motor_state_end)
    assert not b.slipped
    assert b.n_attached[0] == a.n_attached[-1]
    assert b.force[0] == pytest.approx(a.force[-1], rel=1e-9)


def test_early_slip_retry_helper(activated):
    ref = resolve("reference")
    y, t_act, spikes, t_off = activated
    res, n = engine.run_phase_retry(ref, y, t_act, 0.15, spikes, t_off, "force", 3000.0, seed=3)
    assert res.slipped and n == ref["early_slip_max_retries"]
    res, n = engine.run_phase_retry(resolve("paper"), y, t_act, 0.15, spikes, t_off, "force", 3000.0, seed=3)
    assert res.slipped and n == 0


def test_reference_set_runs(activated):
    ref = resolve("reference")
    y, t_act, spikes, t_off = activated
    res = engine.run_phase(ref, y, t_act, 0.15, spikes, t_off, "force", 100.0, seed=1)
    assert not res.slipped
    np.testing.assert_allclose(res.force, np.minimum(ref["load_rate"] * res.t, 100.0), rtol=1e-9, atol=1e-9)
    assert res.diagnostics["site_violations"] == 0


def test_binding_bound_holds(paper):
    """The thinning bound of binding (engine.bind_bound) is at least the sum
    of exp(-beta U^2) over any set of sites spaced >= s apart: random
    configurations and the worst case over offsets."""
    rec = paper.to_record()
    rng = np.random.default_rng(1)
    for q_bind in (0.5, 2.0, 3.0, 8.0):
        ps = paper.with_overrides(f"q_bind={q_bind}")
        p = ps.to_record()
        beta = q_bind * paper["la"] ** 2 / (2 * paper["kBT"])
        for sabs in (0.0, 500.0, 5000.0, 15000.0):
            B = engine.bind_bound(p, beta, sabs)
            s = 1.0 - sabs / (paper["k_thin"] * paper["la"])
            # worst case over the offset r of the nearest site
            n = np.arange(0, 60)
            worst = max(np.exp(-beta * (r + n * s) ** 2).sum() + np.exp(-beta * (s - r + n * s) ** 2).sum()
                        for r in np.linspace(0, s, 501))
            assert worst <= B * (1 + 1e-12)
            for _ in range(200):
                gaps = s + rng.exponential(0.05, 40) * (rng.random(40) < 0.5)
                U = np.cumsum(gaps) - rng.uniform(0, 40 * s)
                U = U[np.abs(U) <= paper["bind_cutoff_U"]]
                assert np.exp(-beta * U ** 2).sum() <= B * (1 + 1e-12)
    # far too much tension for any spacing bound: the trivial bound N_sites
    assert engine.bind_bound(rec, 7.3, 1e9) == paper["N_sites"]


def test_ode_advanced_only_where_needed(paper, activated):
    """§7 thinning of R_active: the ODE takes a partial step only at a
    binding, a detachment or a proposal that reached the R_active test, and
    the bound of R_active over each step held wherever the ODE was evaluated."""
    res = _run(paper, activated, 0.1, seed=5)
    dg = res.diagnostics
    ev = dg["events_by_type"]
    n_att_changes = ev["binding"] + ev["rupture1"] + ev["rupture2"] + ev["adp_release"] + ev["full_stroke_rupture"]
    assert dg["n_ode_partial_steps"] == n_att_changes + dg["n_r_rejections"]
    assert dg["n_ode_ahead_steps"] == n_att_changes
    assert dg["n_ode_partial_steps"] < dg["n_events"] / 3
    assert dg["r_bound_violations"] == 0
    assert 0 < dg["n_r_rejections"] < dg["n_null_events"]


def test_r_active_bound_holds_through_a_twitch(paper):
    """The bound of R_active over a step must hold where R_active moves
    fastest: the rise and fall of a twitch from rest (length control)."""
    from myofiber import protocols

    res, t_ms = protocols.prestimulated(paper, protocols.twitch_stimulus(paper), 3)
    dg = res.diagnostics
    assert dg["r_bound_violations"] == 0
    assert np.nanmax(res.R_active) > 2 * res.R_active[0]  # it did rise
    assert dg["n_ode_partial_steps"] > 0


def test_bench_cli_options(capsys):
    """`myofiber bench` takes its options directly; bad values exit 2 with a
    one-line error naming the option, before any simulation."""
    from myofiber import cli

    assert cli.main(["bench", "--repeat", "0"]) == 2
    err = capsys.readouterr().err
    assert "--repeat" in err and err.count("\n") == 1
    assert cli.main(["bench", "--load", "-5", "--repeat", "1"]) == 2
    assert "--load" in capsys.readouterr().err


# ---- progress and chunks (a run returns to Python at bounded intervals) -----------
def _schedule_run(ps, act, seed=3):
    """A run over a length hold, a length step and a force ramp (boundaries,
    a varying control value, refactorisations)."""
    y, t_act, spikes, t_off = act
    segs = [engine.Segment(t_act + 30.0, "length"), engine.Segment(t_act + 60.0, "length", step_nm=-4.0),
            engine.Segment(t_act + 120.0, "force", load_pN=150.0, ramp_pN_per_s=5000.0)]
    rec_ms, rec_s = engine.uniform_records(t_act, 0.12, ps["record_dt"])
    return engine.run_segments(ps, y, t_act, segs, rec_ms, spikes, t_off, seed, record_t_s=rec_s)


def test_chunked_kernel_is_bit_identical(paper, activated, monkeypatch):
    """The kernel returns to Python every CHUNK_WORK units of work and
    resumes with the same arithmetic: the same sample path for any chunk
    size (here about 200 calls against one)."""
    monkeypatch.setattr(engine, "CHUNK_WORK", 10 ** 12)
    whole = _schedule_run(paper, activated)
    monkeypatch.setattr(engine, "CHUNK_WORK", 37)
    chunked = _schedule_run(paper, activated)
    assert whole.diagnostics["n_events"] + whole.diagnostics["n_grid_steps"] > 100 * 37
    for x, y in zip(_arrays(whole) + [whole.cycle_t_start], _arrays(chunked) + [chunked.cycle_t_start]):
        assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=True)
    for k in ("n_events", "n_null_events", "n_updates", "n_refactor", "n_ode_partial_steps", "events_by_type",
              "state_time", "guard_time"):
        assert whole.diagnostics[k] == chunked.diagnostics[k], k
    for k, v in whole.motor_state_end.items():
        assert np.array_equal(v, chunked.motor_state_end[k]), k


_STALL_SCRIPT = """
import sys
import numpy as np
from myofiber import engine
from myofiber import excitation as ex
from myofiber.params import resolve
from myofiber.protocols import schedule
case = sys.argv[1]
if case == "overflow":
    # the runaway of a -4000 nm length step after 50 ms of a 100 Hz train:
    # the compressed motors' rates overflow, the total rate is inf
    ps = resolve("paper")
    c = schedule.compile_protocol(schedule.load_text(
        "name: pre\\nrecord_ms: 1\\nphases:\\n  - {name: pre, duration_ms: 50, control: {mode: length}, "
        "stimulus: {train: {frequency_hz: 100}}}\\n", "pre"), ps)
    pre, _ = schedule.run_replicate(c, ps, np.random.SeedSequence(0))
    t0 = pre.motor_state_end["t_end_ms"]
    segs, rec = [engine.Segment(t0 + 1.0, "length", step_nm=-4000.0)], np.array([t0, t0 + 1.0])
    y0, state0 = pre.y_exc_end, pre.motor_state_end
else:
    # finite rates so large (SRX <-> M.ATP at 1e13 /s) that a run would take days
    ps = resolve("paper", overrides={"k01": 1e13, "k10": 1e13})
    t0, segs, rec, state0 = 0.0, [engine.Segment(5.0, "length")], np.array([0.0, 5.0]), None
    y0 = ex.rest_state(ps, ps.to_record())
    c = None
spikes = c.spikes_ms if c is not None else np.zeros(0)
t_off = c.t_off_ms if c is not None else 0.0
try:
    engine.run_segments(ps, y0, t0, segs, rec, spikes, t_off, 5, state0)
except engine.StalledRun as exc:
    print("STALLED", exc)
    sys.exit(0)
print("no error")
sys.exit(1)
"""


@pytest.mark.parametrize("case, needle", [("overflow", "the total event rate is inf"),
                                          ("fast", "more than 100,000 events within one excitation step")])
def test_a_run_without_progress_stops_with_a_clear_error(case, needle):
    """Rates that overflow to inf (the -4000 nm step: the Gillespie waiting
    time is 0 and the selection NaN, so the run looped for ever) or rates so
    large that the clock hardly moves: the engine gives up with StalledRun
    (a ValueError: the CLI's exit 2) naming the time, the tension and the
    loaded end.  Run in a subprocess: the timeout guards against the hang."""
    import os
    import subprocess
    import sys
    from pathlib import Path

    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1] / "src"))
    out = subprocess.run([sys.executable, "-c", _STALL_SCRIPT, case], capture_output=True, text=True,
                         env=env, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "STALLED the run stopped making progress" in out.stdout and needle in out.stdout, out.stdout
    assert "loaded end at" in out.stdout and "thick-filament tension" in out.stdout


# ---- the ODE's grid steps may reuse the factor (ROS2 as a W-method) --------------
def _ode_alone(paper, mode, n_reuse, t_end=200.0, freq=100.0):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import check_ode_reuse as cr

    p = paper.to_record()
    y = ex.rest_state(paper, p)
    ws = ex.make_workspace(p)
    wg, wst = np.zeros_like(ws[1]), np.array([-1.0, 0.0, 0.0])
    R, CA = np.zeros(20_000), np.zeros(20_000)
    spikes = ex.spike_train(freq, 0.0, t_end)
    k = cr._run(y, p, spikes, t_end, t_end, ws, wg, wst, mode, float(n_reuse), R, CA)
    return R[:k], y


def test_grid_steps_without_reuse_are_fresh_steps(paper):
    """ros2_grid with no reuse is ros2_stages(fresh=True), bit for bit."""
    r0, y0 = _ode_alone(paper, 0, 0)
    r1, y1 = _ode_alone(paper, 1, 0)
    assert np.array_equal(r0, r1) and np.array_equal(y0, y1)


def test_reused_factor_stays_within_the_bound_slack(paper):
    """With a factor reused for 8 grid steps (the reuse measured in
    benchmarks/NOTES-engine.md) R_active moves by less than half of R_SLACK
    (the bound's slack) through a 100 Hz train (3.8e-4 measured; the ODE's
    own step error is about 5e-5); a factor never reused would give no
    difference."""
    r0, _ = _ode_alone(paper, 0, 0)
    r8, _ = _ode_alone(paper, 1, 8)
    d = np.max(np.abs(r8 - r0))
    assert 0.0 < d < engine.R_SLACK / 2.0, d
