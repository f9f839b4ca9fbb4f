"""The vectorising exponential of `numerics` against libm's (its lanes
against one call: tests/test_motors.py), and the ROS2 step's dense output."""

import math

import numpy as np
import pytest

from myofiber import numerics as nu

ULP = np.finfo(float).eps


def _libm_capped(x):
    return math.exp(x if x < nu.EXP_CAP else nu.EXP_CAP)


def test_exp_within_two_ulp_of_libm():
    rng = np.random.default_rng(7)
    xs = np.concatenate([rng.uniform(nu.EXP_FLOOR, nu.EXP_CAP, 100_000), rng.uniform(-40.0, 40.0, 100_000),
                         rng.normal(0.0, 1e-3, 10_000), [0.0, -0.0, 1.0, -1.0, math.log(2.0), nu.EXP_FLOOR,
                                                          nu.EXP_CAP, 5e-324, -5e-324]])
    got = np.array([nu.exp_capped(x) for x in xs])
    want = np.array([_libm_capped(x) for x in xs])
    rel = np.abs(got - want) / want
    assert rel.max() <= 2 * ULP, rel.max() / ULP


def test_exp_edges_follow_the_capped_libm_call():
    cap = _libm_capped(nu.EXP_CAP)
    assert nu.exp_capped(float("nan")) == pytest.approx(cap, rel=2 * ULP)  # NaN < cap is False: the cap
    assert nu.exp_capped(float("inf")) == pytest.approx(cap, rel=2 * ULP)
    assert nu.exp_capped(1e300) == pytest.approx(cap, rel=2 * ULP)
    assert nu.exp_capped(-float("inf")) == 0.0
    assert nu.exp_capped(-709.0) == 0.0  # libm: 1.2e-308 (subnormal range below the floor)
    assert nu.exp_capped(0.0) == 1.0


def _ros2_linear(A, y0, h):
    """One ROS2 step of y' = A y (f_t = 0) with the exact Jacobian: (y1, k1, k2)."""
    W = np.eye(len(y0)) - nu.GAMMA_ROS2 * h * A
    k1 = np.linalg.solve(W, A @ y0)
    k2 = np.linalg.solve(W, A @ (y0 + h * k1) - 2.0 * k1)
    return y0 + h * (1.5 * k1 + 0.5 * k2), k1, k2


def test_dense_output_is_second_order_and_ends_on_the_step():
    from scipy.linalg import expm

    # a closed three-compartment exchange (columns sum to zero: the total is conserved)
    A = np.array([[-3.0, 1.0, 0.5], [2.0, -1.5, 0.5], [1.0, 0.5, -1.0]])
    y0 = np.array([1.0, 0.2, 0.3])
    errs = []
    for h in (0.02, 0.01, 0.005):
        y1, k1, k2 = _ros2_linear(A, y0, h)
        yb = np.empty(3)
        nu.ros2_dense(yb, y0, h, h, k1, k2)
        assert np.allclose(yb, y1, rtol=1e-14, atol=1e-15)  # at s = h: the step's own end
        e = 0.0
        for th in (0.3, 0.7):
            nu.ros2_dense(yb, y0, h, th * h, k1, k2)
            assert abs(yb.sum() - y0.sum()) < 1e-14  # the linear conservation law
            e = max(e, np.abs(yb - expm(A * th * h) @ y0).max())
        errs.append(e)
    # local error O(h^3): each halving of h divides it by about 8
    for a, b in zip(errs, errs[1:]):
        assert 6.0 < a / b < 10.0, errs
