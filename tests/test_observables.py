"""Observables of docs/model/observables.md on synthetic records with known answers."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from myofiber import observables as O
from myofiber import params as P


def _record(ps, v=400.0, hyd_rate=3000.0, slipped=False, n=501, fmean=4.0):
    t = np.arange(n) * 1e-3
    rng = np.random.default_rng(3)
    return SimpleNamespace(
        t=t, x_load=-v * t + 0.01 * rng.standard_normal(n), force=np.full(n, 100.0),
        R_active=np.full(n, 0.4), n_attached=np.full(n, 20), atp_cum=np.floor(hyd_rate * t).astype(int),
        f_mean_int=np.r_[0.0, np.full(n - 1, fmean * 1e-3)],
        cycle_t_end=np.array([0.1, 0.2, 0.3, 0.4, 0.45]), cycle_swing=np.array([6.0, 6.0, 3.0, 6.0, 1.5]),
        slipped=slipped)


def test_window(paper):
    assert O.analysis_window(100.0, paper) == pytest.approx((0.07, 0.5))
    with pytest.raises(ValueError, match="no analysis window"):
        O.analysis_window(3000.0, paper)


def test_isotonic_observables_on_known_record(paper):
    res = _record(paper)
    out = O.isotonic(res, 100.0, paper)
    t0, t1 = 0.07, 0.5
    assert out["velocity"] == pytest.approx(400.0, rel=1e-3)
    assert out["VB"] == pytest.approx(0.4, rel=1e-3)
    assert out["TB"] == pytest.approx(0.4)
    n_hyd = math.floor(3000 * t1) - math.floor(3000 * t0)
    p_in = 83.0 * n_hyd / (t1 - t0)
    assert out["P_in"] == pytest.approx(p_in / 1000)
    assert out["P_out"] == pytest.approx(100 * 400 / 1000, rel=1e-3)
    assert out["efficiency"] == pytest.approx(100 * 400 / p_in, rel=1e-3)
    # cycles completed in [0.07, 0.5]: swings 6, 6, 3, 6, 1.5 -> R_f 3/5, mean 4.5
    assert out["R_f"] == pytest.approx(0.6) and out["d_mean"] == pytest.approx(4.5)
    assert out["f_mean"] == pytest.approx(4.0)
    assert out["R_active_mean"] == pytest.approx(0.4) and out["n_attached_mean"] == 20


def test_slipped_run_is_nan(paper):
    out = O.isotonic(_record(paper, slipped=True), 100.0, paper)
    assert math.isnan(out["velocity"]) and math.isnan(out["efficiency"])


def test_zero_velocity_load():
    loads = [50, 100, 150, 200, 250]
    v = [800, 500, 200, -100, -300]
    assert O.zero_velocity_load(loads, v) == pytest.approx(150 + 200 / 300 * 50)
    # nothing lengthens: the largest load that still shortens
    assert O.zero_velocity_load(loads, [800, 500, 200, 50, math.nan]) == 200
    assert O.zero_velocity_load(loads[::-1], v[::-1]) == pytest.approx(150 + 200 / 300 * 50)


def test_twitch_metrics_on_known_trace():
    t = np.arange(-100.0, 400.0, 1.0)
    base, amp, tp, tau = 100.0, 40.0, 42.0, 25.0
    f = np.full_like(t, base)
    rise = (t >= 0) & (t <= tp)
    f[rise] = base + amp * np.sin(0.5 * np.pi * t[rise] / tp)
    dec = t > tp
    f[dec] = base + amp * np.exp(-(t[dec] - tp) / tau)
    m = O.twitch_metrics(t, f)
    assert m["baseline"] == pytest.approx(base)
    assert m["peak_amplitude"] == pytest.approx(amp)
    assert m["time_to_peak"] == tp
    assert m["t50"] == pytest.approx(tau * np.log(2), abs=0.2)
    assert m["return_time"] == pytest.approx(tp + tau * np.log(20), abs=0.3)


def test_relaxation_half_time():
    t = np.arange(0.0, 500.0, 1.0)
    f = np.where(t < 150, 300.0, 300.0 * np.exp(-(t - 150) / 50.0))
    assert O.relaxation_half_time(t, f, 150.0) == pytest.approx(50 * np.log(2), abs=0.2)


def test_isometric_force_is_mean_of_last_window(paper):
    res = _record(paper)
    res.force = np.r_[np.zeros(201), np.full(300, 80.0)]
    assert O.isometric_force(res, paper) == pytest.approx(80.0)


def test_half_window_velocities_of_a_decelerating_slide(paper):
    # x = -(v0 t - a t^2 / 2): the least-squares slope over a symmetric grid
    # interval of a parabola is its derivative at the midpoint, v0 - a t_mid
    res = _record(paper)
    v0, acc = 2000.0, 2000.0
    res.x_load = -(v0 * res.t - 0.5 * acc * res.t ** 2)
    t0, t1 = O.analysis_window(100.0, paper)
    tm = 0.5 * (t0 + t1)
    v1, v2 = O.half_window_velocities(res.t, res.x_load, t0, t1)
    # the halves are grid-aligned to within one record step
    assert v1 == pytest.approx(v0 - acc * 0.5 * (t0 + tm), abs=acc * 1e-3)
    assert v2 == pytest.approx(v0 - acc * 0.5 * (tm + t1), abs=acc * 1e-3)
    out = O.isotonic(res, 100.0, paper)
    assert out["velocity_first_half"] == v1 and out["velocity_second_half"] == v2
    assert out["velocity"] == pytest.approx(v0 - acc * 0.5 * (t0 + t1), rel=1e-3)
    # a steady slide: equal halves
    s1, s2 = O.half_window_velocities(res.t, -400.0 * res.t, t0, t1)
    assert s1 == pytest.approx(400.0) and s2 == pytest.approx(400.0)


def test_filament_overlap(paper):
    # paper: motors on thick nodes 1..76 (14.3 .. 1086.8 nm); thin filament 0 .. 222 x 5.5 = 1221 nm
    assert O.filament_overlap(0.0, paper) == pytest.approx(76 * 14.3 - 14.3)
    assert O.filament_overlap(-1000.0, paper) == pytest.approx(1221.0 - 1000.0 - 14.3)
    assert O.filament_overlap(-1300.0, paper) == 0.0
    res = _record(paper, v=2000.0)  # slides 1000 nm by t = 0.5 s
    assert O.isotonic(res, 100.0, paper)["overlap_end"] == pytest.approx(1221.0 - 1000.0 - 14.3, abs=0.1)
    ref = P.resolve("reference")  # motors on nodes 0..76: the overlap reaches the anchored node
    assert O.filament_overlap(-1000.0, ref) == pytest.approx(1221.0 - 1000.0)


def test_slipped_run_has_nan_diagnostics(paper):
    out = O.isotonic(_record(paper, slipped=True), 100.0, paper)
    assert math.isnan(out["velocity_first_half"]) and math.isnan(out["overlap_end"])


def test_parabola_refinement_finds_the_vertex():
    v = np.array([100.0, 300, 500, 700, 900])
    eta = 0.3 - 1e-6 * (v - 560.0) ** 2          # vertex at 560 nm/s, between grid points
    p = O.efficiency_peak(v, eta)
    assert p["v"] == pytest.approx(560.0) and p["eta"] == pytest.approx(0.3) and p["edge"] == ""
    # the largest point alone would say 500
    assert v[np.argmax(eta)] == 500


def test_peak_at_the_fastest_point_is_a_lower_bound():
    v = np.array([100.0, 300, 500])
    p = O.efficiency_peak(v, np.array([0.1, 0.2, 0.3]))
    assert p == {"v": 500.0, "eta": 0.3, "edge": "lower"}
    assert O.efficiency_peak(v, np.array([0.3, 0.2, 0.1]))["edge"] == "upper"


def test_zero_velocity_bound():
    loads = [100, 200, 300]
    assert O.zero_velocity_bound(loads, [50, 10, -5]) == ""
    assert O.zero_velocity_bound(loads, [50, 10, 5]) == "lower"
    assert O.zero_velocity_bound(loads, [-1, -10, -5]) == "upper"
    # every run slips at the heaviest load: bracketed by the slip, not a bound
    assert O.zero_velocity_bound(loads, [50, 10, np.nan]) == ""
