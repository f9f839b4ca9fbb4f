"""Quarter-sarcomere mechanics (docs/model/mechanics.md, docs/model/reference-set.md): the condensed banded
solve against a dense numpy.linalg.solve of the full K U = F."""

import numpy as np
import pytest

from myofiber import mechanics as mech
from myofiber.params import resolve

SETS = ["paper", "reference"]


def _pattern(ps, rng, n_att, near=True):
    """Random attachment pattern: n_att distinct motors on distinct sites,
    random swings d in [0, Ls]."""
    n_thick, node = mech.geometry(ps)
    nm, ns = node.shape[0], int(ps["N_sites"])
    site = np.full(nm, -1, np.int64)
    d = np.zeros(nm)
    used = set()
    for i in rng.choice(nm, size=n_att, replace=False):
        for _ in range(100):
            if near:
                j = int(round(node[i] * ps["lm"] / ps["la"])) + int(rng.integers(-4, 5))
            else:
                j = int(rng.integers(0, ns))
            if 0 <= j < ns and j not in used:
                break
        used.add(j)
        site[i] = j
        d[i] = rng.uniform(0.0, ps["Ls"])
    return node, site, d


def _solve(ps, force_ctl, node, site, d, val, shift=0.0):
    rec = ps.to_record()
    ns = int(ps["N_sites"])
    n_thick = int(node[-1]) + 1
    mw = mech.make_mech_work(node.shape[0], ns, n_thick)
    u = np.zeros(ns)
    w = np.zeros(n_thick)
    ok = mech.mech_build(rec, force_ctl, node, site, d, shift, *mw)
    if ok:
        mech.mech_fill(rec, val, mw.mi, mw.mf, u, w)
    return ok, u, w, mw, rec


def _forces(ps, node, site, d, u, w):
    rec = ps.to_record()
    return np.array([mech.motor_force(rec, node[i], site[i], d[i], u, w)
                     for i in range(node.shape[0]) if site[i] >= 0])


@pytest.mark.parametrize("set_name", SETS)
def test_build_reusing_the_factor_gives_a_fresh_builds_bits(set_name):
    """A chain of builds on one work array (the engine's way: one motor binds
    or detaches, a swing, the sliding moves, the control changes) keeps the
    factor rows before the first changed row of K; each build's factor and
    solutions must equal, bit for bit, those of a build on a fresh array."""
    ps = resolve(set_name)
    rec = ps.to_record()
    rng = np.random.default_rng(5)
    node, site, d = _pattern(ps, rng, 20)
    nm, ns = node.shape[0], int(ps["N_sites"])
    mw = mech.make_mech_work(nm, ns, int(node[-1]) + 1)
    kept, rows, wider = 0, 0, 0
    for step in range(300):
        i = int(rng.integers(nm))
        if site[i] >= 0 and rng.random() < 0.5:
            site[i] = -1
        elif site[i] < 0:
            j = int(round(node[i] * ps["lm"] / ps["la"])) + int(rng.integers(-4, 5))
            if 0 <= j < ns and j not in set(site.tolist()):
                site[i], d[i] = j, rng.uniform(0.0, ps["Ls"])
        else:
            d[i] = rng.uniform(0.0, ps["Ls"])
        force_ctl = step % 50 < 40
        shift = 3.0 * np.sin(step / 7.0)
        if force_ctl and not (site >= 0).any():
            continue
        ok = mech.mech_build(rec, force_ctl, node, site, d, shift, *mw)
        ok0, _, _, mw0, _ = _solve(ps, force_ctl, node, site, d, 0.0, shift=shift)
        assert ok == ok0 and ok
        n, sw, sw0 = mech.n_dof(mw), mech.storage_width(mw), mech.storage_width(mw0)
        assert n == mech.n_dof(mw0) and mech.bandwidth(mw) == mech.bandwidth(mw0)
        for r in range(n):  # the factor's rows, in each array's own layout
            a = mw.band[r * (sw + 1):r * (sw + 1) + sw + 1][sw - min(r, sw0):]
            b = mw0.band[r * (sw0 + 1):r * (sw0 + 1) + sw0 + 1][sw0 - min(r, sw0):]
            assert np.array_equal(a, b), (step, r)
        for row in (mech.ZBC, mech.ZPRE):
            assert np.array_equal(mw.mf[row, :n], mw0.mf[row, :n])
        kept += mw.mi[mech.CNT, mech.KEPT]
        rows += n
        wider += sw > sw0
    # the chain did keep rows, and its layout did widen past a fresh build's
    assert kept > 0.2 * rows and wider > 0


@pytest.mark.parametrize("set_name", SETS)
@pytest.mark.parametrize("force_ctl", [True, False])
def test_banded_equals_dense(set_name, force_ctl):
    ps = resolve(set_name)
    rng = np.random.default_rng(11)
    nm = int(ps["Nm"])
    for trial in range(30):
        n_att = int(rng.integers(1, nm + 1)) if trial % 3 else int(rng.integers(1, 6))
        node, site, d = _pattern(ps, rng, n_att, near=trial % 4 != 0)
        val = float(rng.uniform(0, 300)) if force_ctl else float(rng.uniform(-50, 50))
        # a random (wrong) sliding estimate only changes the DOF ordering
        ok, u, w, mw, rec = _solve(ps, force_ctl, node, site, d, val, shift=rng.uniform(-200, 200))
        assert ok
        ud, wd = mech.equilibrium_dense(ps, force_ctl, site, d, val)
        scale = max(1.0, np.abs(ud).max())
        np.testing.assert_allclose(u, ud, rtol=0, atol=1e-10 * scale)
        np.testing.assert_allclose(w, wd, rtol=0, atol=1e-10 * scale)
        # forces from the active-node values equal those of the full fields
        for i in np.flatnonzero(site >= 0):
            fa = mech.attached_force(rec, i, node[i], site[i], d[i], mw.mi, mw.mf)
            assert abs(fa - mech.motor_force(rec, node[i], site[i], d[i], ud, wd)) <= 1e-9 * max(1, abs(fa))


@pytest.mark.parametrize("set_name", SETS)
def test_force_balance(set_name):
    """Sum of motor forces = load (force control) = tension of the last thin
    element; under length control = the reaction on the held node."""
    ps = resolve(set_name)
    rng = np.random.default_rng(5)
    nm = int(ps["Nm"])
    k_thin = ps["k_thin"]
    for trial in range(20):
        node, site, d = _pattern(ps, rng, int(rng.integers(1, nm + 1)))
        T = float(rng.uniform(0, 400))
        ok, u, w, _, _ = _solve(ps, True, node, site, d, T)
        f = _forces(ps, node, site, d, u, w)
        assert abs(f.sum() - T) <= 1e-9 * max(1.0, T)
        assert abs(k_thin * (u[-1] - u[-2]) - T) <= 1e-9 * max(1.0, T)
        xh = float(rng.uniform(-30, 30))
        ok, u, w, _, _ = _solve(ps, False, node, site, d, xh)
        f = _forces(ps, node, site, d, u, w)
        reaction = k_thin * (u[-1] - u[-2])
        assert u[-1] == xh
        assert abs(f.sum() - reaction) <= 1e-9 * max(1.0, abs(reaction))


@pytest.mark.parametrize("set_name", SETS)
def test_rhs_reuse_after_swing_and_load(set_name):
    """A swing re-solves only F_pre with the old factor; a load change only
    rescales z_bc: both must equal a fresh dense solve."""
    ps = resolve(set_name)
    rng = np.random.default_rng(7)
    node, site, d = _pattern(ps, rng, 15)
    ok, u, w, mw, rec = _solve(ps, True, node, site, d, 120.0)
    assert ok
    att = np.flatnonzero(site >= 0)
    for step in range(5):
        i = att[step]
        d[i] = min(d[i] + 1.3, ps["Ls"])
        mech.mech_solve_pre(rec, node, site, d, *mw)
        T = 120.0 + 40.0 * step
        mech.mech_fill(rec, T, mw.mi, mw.mf, u, w)
        ud, wd = mech.equilibrium_dense(ps, True, site, d, T)
        np.testing.assert_allclose(u, ud, atol=1e-10 * max(1, np.abs(ud).max()), rtol=0)
        np.testing.assert_allclose(w, wd, atol=1e-10 * max(1, np.abs(ud).max()), rtol=0)


def test_band_is_narrow():
    """Ordering by position keeps the reduced system banded with a small
    band for the physical patterns (motors near their sites)."""
    ps = resolve("paper")
    rng = np.random.default_rng(3)
    node, site, d = _pattern(ps, rng, 40)
    ok, u, w, mw, _ = _solve(ps, True, node, site, d, 100.0)
    assert ok and mech.bandwidth(mw) <= 6
    # condensed: one DOF per attached motor end plus the loaded node
    # (the paper's M-line node is fixed)
    assert mech.n_dof(mw) == 40 + 40 + 1


def test_no_motor_force_control_is_singular_not_raise():
    ps = resolve("paper")
    node = mech.geometry(ps)[1]
    site = np.full(node.shape[0], -1, np.int64)
    d = np.zeros(node.shape[0])
    ok, *_ = _solve(ps, True, node, site, d, 10.0)
    assert ok is False
    # under length control the same pattern has an equilibrium (all zero)
    ok, u, w, _, _ = _solve(ps, False, node, site, d, 0.0)
    assert ok and np.all(u == 0) and np.all(w == 0)


def test_geometry():
    p = resolve("paper")
    r = resolve("reference")
    n, node = mech.geometry(p)
    assert n == 77 and node[0] == 1 and node[-1] == 76 and node.shape[0] == 76
    n, node = mech.geometry(r)
    assert n == 77 and node[0] == 0 and node[-1] == 76 and node.shape[0] == 77
    assert p["k_thin"] == pytest.approx(23000 / 5.5) and r["k_thin"] == 22725.0


@pytest.mark.parametrize("set_name", SETS)
@pytest.mark.parametrize("force_ctl", [True, False])
def test_envelope_factor_equals_banded_bit_for_bit(set_name, force_ctl):
    """The envelope Cholesky and solves (mech_build's path) against the full
    banded ones (the reference path): same matrix, identical bits."""
    ps = resolve(set_name)
    rng = np.random.default_rng(23)
    nm = int(ps["Nm"])
    for trial in range(20):
        node, site, d = _pattern(ps, rng, int(rng.integers(1, nm + 1)), near=trial % 4 != 0)
        ok, u, w, mw, rec = _solve(ps, force_ctl, node, site, d, 50.0, shift=rng.uniform(-100, 100))
        assert ok
        n, bw = mech.n_dof(mw), mech.storage_width(mw)
        assert bw == mech.bandwidth(mw)  # a first build lays rows out at the bandwidth
        wd = bw + 1
        L = np.zeros((n, n))
        for i in range(n):
            for j in range(max(0, i - bw), i + 1):
                L[i, j] = mw.band[i * wd + j - i + bw]
            L[i, i] = 1.0 / L[i, i]
        A = L @ L.T  # zero outside the envelopes, like K
        band = np.zeros(n * wd)
        for i in range(n):
            for j in range(max(0, i - bw), i + 1):
                band[i * wd + j - i + bw] = A[i, j]
        b_env, b_ref = band.copy(), band.copy()
        assert mech.env_cholesky(b_env, n, bw, mw.mi, 0)
        assert mech.band_cholesky(b_ref, n, bw)
        assert np.array_equal(b_env, b_ref)
        for lead in (0, n // 2, n - 1):
            rhs = rng.normal(size=n)
            rhs[:lead] = 0.0
            rhs2 = rng.normal(size=n)
            x_ref = np.zeros(n)
            mech.band_solve(b_ref, n, bw, rhs, x_ref)
            y_ref = np.zeros(n)
            mech.band_solve(b_ref, n, bw, rhs2, y_ref)
            x = rhs.copy()
            mech.env_solve(b_env, n, bw, mw.mi, x)
            assert np.array_equal(x, x_ref)
            x, y = rhs.copy(), rhs2.copy()
            mech.env_solve2(b_env, n, bw, mw.mi, x, y)
            assert np.array_equal(x, x_ref) and np.array_equal(y, y_ref)


@pytest.mark.parametrize("set_name", SETS)
def test_swing_update_equals_fresh_solve(set_name):
    """mech_swing_combine (the two-entry solve added to z_pre, z recombined
    in the same pass) against a fresh pre-strain solve, mech_combine and
    the dense equilibrium."""
    ps = resolve(set_name)
    rng = np.random.default_rng(9)
    node, site, d = _pattern(ps, rng, 20)
    ok, u, w, mw, rec = _solve(ps, True, node, site, d, 80.0)
    assert ok
    n = mech.n_dof(mw)
    for i in np.flatnonzero(site >= 0)[:8]:
        dd = float(rng.uniform(0.1, 2.0))
        d[i] += dd
        mech.mech_swing_combine(rec, i, dd, 80.0, mw.mi, mw.mf, mw.band)
        zpre = mw.mf[mech.ZPRE, :n].copy()
        z = mw.mf[mech.Z, :n].copy()
        mech.mech_combine(80.0, mw.mi, mw.mf)
        assert np.array_equal(z, mw.mf[mech.Z, :n])
        mech.mech_solve_pre(rec, node, site, d, *mw)
        np.testing.assert_allclose(zpre, mw.mf[mech.ZPRE, :n], rtol=0, atol=1e-10 * max(1, np.abs(zpre).max()))
        mech.mech_fill(rec, 80.0, mw.mi, mw.mf, u, w)
        ud, wd = mech.equilibrium_dense(ps, True, site, d, 80.0)
        np.testing.assert_allclose(u, ud, rtol=0, atol=1e-10 * max(1, np.abs(ud).max()))
