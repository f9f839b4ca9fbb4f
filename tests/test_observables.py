"""Observables of MODEL.md §9 on synthetic records with known answers."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from myofiber import observables as O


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
