"""Calcium-mediated excitation (docs/model/excitation.md): action-potential train,
Ríos DHPR-RyR scheme, two-compartment Ca/Mg/ATP/buffer model and the
regulatory units of the thin filament.

Units: ms, uM, um^3, mV.  The state is a flat float64 vector (layout below);
the parameter record `p` comes from `ParamSet.to_record()`.  `A` (units with
a motor bound) has no dynamics here: it is an input set from outside.

Integrator: ROS2, the two-stage L-stable Rosenbrock method of Verwer et al.
(1999; stages and sparse LU in `numerics`), with the analytic Jacobian and the
explicit time derivative of the action potential.  The stages solve with the
exact Jacobian, so every linear conservation law is kept to round-off.  The
matrix is factorised along one static sparse plan (`numerics`), written out as
straight-line code for the pattern every set has (`lu_generated`)."""

from __future__ import annotations

import math

import numpy as np
from .jit import njit

from . import lu_generated as lug
from . import numerics as nu
from .stimulus import spike_count, spike_train  # noqa: F401 (the excitation's train, here too)

# ---- state layout --------------------------------------------------------
N_RYR = 10  # C0..C4, O0..O4
# myoplasmic compartment offsets; each holds Ca, ATP, CaATP, MgATP, Mg, PaCa, PaMg
TMP = 10
BMP = 17
CA, ATP, CAATP, MGATP, MG, PACA, PAMG = range(7)
TSR_CA, TSR_CSCA, GSR_CA, GSR_CSCA = 24, 25, 26, 27
TN = 28  # T0, T1, T2, D0, D1, D2, A
T0, T1, T2, D0, D1, D2, A = range(TN, TN + 7)
N_STATE = 35

STATE_NAMES = (
    [f"C{m}" for m in range(5)] + [f"O{m}" for m in range(5)]
    + [f"{s}_TMP" for s in ("Ca", "ATP", "CaATP", "MgATP", "Mg", "PaCa", "PaMg")]
    + [f"{s}_BMP" for s in ("Ca", "ATP", "CaATP", "MgATP", "Mg", "PaCa", "PaMg")]
    + ["Ca_TSR", "CsCa_TSR", "Ca_GSR", "CsCa_GSR"]
    + ["T0", "T1", "T2", "D0", "D1", "D2", "A"]
)
STATE_UNITS = ["1"] * 10 + ["uM"] * 25


# ---- §1 membrane potential ------------------------------------------------
@njit(cache=True, _nrt=False)
def latest_spike(t, spikes):
    """Index of the latest spike onset <= t, or -1."""
    return np.searchsorted(spikes, t, side="right") - 1


@njit(cache=True, _nrt=False)
def membrane_potential_on(t, s, p, spikes, t_off):
    """(V, dV/dt) at time t (ms) with the smooth piece of V(.) that holds at
    time s: a step [t0, t1] evaluates its end point with s inside the step,
    so a spike starting at t1 is not seen by the step that ends there.
    Train with onsets `spikes`, stopping at `t_off` (docs/model/excitation.md#membrane-potential)."""
    k = latest_spike(s, spikes)
    if k < 0 or s >= t_off:
        return p.V0, 0.0
    tau_s = s - spikes[k]
    if tau_s > p.ap_window:
        return p.V0, 0.0
    tau = t - spikes[k]
    if p.ap_decay_only > 0.5:
        e = p.V_amp * math.exp(-p.ap_decay_rate * tau)
        return p.V0 + e, -p.ap_decay_rate * e
    if tau_s <= p.ap_t_peak:
        e = p.V_amp * math.exp(p.ap_rise_rate * (tau - p.ap_t_peak))
        return p.V0 + e, p.ap_rise_rate * e
    e = p.V_amp * math.exp(-p.ap_decay_rate * (tau - p.ap_t_peak))
    return p.V0 + e, -p.ap_decay_rate * e


@njit(cache=True, _nrt=False)
def membrane_potential(t, p, spikes, t_off):
    """(V, dV/dt) at time t (ms), docs/model/excitation.md#membrane-potential."""
    return membrane_potential_on(t, t, p, spikes, t_off)


# ---- §2 DHPR-RyR rates ------------------------------------------------------
@njit(cache=True, _nrt=False)
def sensor_rates(V, p):
    """Per-sensor activation kD and deactivation k-D (ms^-1) at V (mV)."""
    x = (V - p.V_bar) / (8.0 * p.K_V)
    return 0.5 * p.alpha * math.exp(x), 0.5 * p.alpha * math.exp(-x)


@njit(cache=True, _nrt=False)
def _ryr_fill(M, a, b, kr, kmr, g):
    """Generator-shaped matrix of the Ríos scheme (column = source state):
    per-sensor rates a (activation) and b (deactivation), RyR opening kr and
    closing kmr at m = 0; the diagonal makes every column sum to zero.
    `ryr_flux` is the same scheme applied to a vector (a test binds them).
    M may be larger (the full Jacobian): only its leading 10x10 block is
    written."""
    for i in range(N_RYR):
        for j in range(N_RYR):
            M[i, j] = 0.0
    gm = 1.0  # gamma**m, by recurrence (no pow in the hot loop)
    for m in range(5):
        c, o = m, 5 + m
        if m > 0:
            gm *= g
        if m < 4:  # sensor activation
            M[c + 1, c] += (4 - m) * a
            M[o + 1, o] += (4 - m) * a / g
        if m > 0:  # sensor deactivation
            M[c - 1, c] += m * b
            M[o - 1, o] += m * g * b
        M[o, c] += kr / gm
        M[c, o] += gm * kmr
    for j in range(10):
        s = 0.0
        for i in range(10):
            if i != j:
                s += M[i, j]
        M[j, j] = -s


@njit(cache=True, _nrt=False)
def ryr_flux(y, a, b, kr, kmr, g, out):
    """out[:10] := M y for the scheme of `_ryr_fill` at the same rates, as
    flows between states (the step needs M y more often than M: no
    matrix, and a sixth of the work of the product)."""
    for i in range(N_RYR):
        out[i] = 0.0
    gm = 1.0
    for m in range(5):
        c, o = m, 5 + m
        if m > 0:
            gm *= g
        if m < 4:  # sensor activation
            f = (4 - m) * a * y[c]
            out[c + 1] += f
            out[c] -= f
            f = (4 - m) * a / g * y[o]
            out[o + 1] += f
            out[o] -= f
        if m > 0:  # sensor deactivation
            f = m * b * y[c]
            out[c - 1] += f
            out[c] -= f
            f = m * g * b * y[o]
            out[o - 1] += f
            out[o] -= f
        f = kr / gm * y[c]  # opening
        out[o] += f
        out[c] -= f
        f = gm * kmr * y[o]  # closing
        out[c] += f
        out[o] -= f


@njit(cache=True)
def ryr_matrix(V, p, M):
    """Generator M (10x10, column = source state; C0..C4, O0..O4) of the Ríos scheme at V: d(ryr)/dt = M @ ryr."""
    kD, kmD = sensor_rates(V, p)
    _ryr_fill(M, kD, kmD, p.kR, p.kmR, p.gamma)


# ---- §3-4 right-hand side ---------------------------------------------------
@njit(cache=True, _nrt=False)
def rhs_calcium(y, p, dy):
    """d/dt of states 10..34 (all but the RyR), docs/model/excitation.md."""
    r = y[5] + y[6] + y[7] + y[8] + y[9]
    ca_t, ca_b = y[TMP + CA], y[BMP + CA]
    ca_tsr, ca_gsr = y[TSR_CA], y[GSR_CA]
    j_rel = p.ka * r * (ca_tsr - ca_t)
    j_leak_t = p.kp * (ca_tsr - ca_t)
    j_leak_g = p.kp * (ca_gsr - ca_b)
    j_pump_t = p.km * ca_t / (p.c0 + ca_t)
    j_pump_g = p.km * ca_b / (p.c0 + ca_b)
    j_ca = p.tauCa * (ca_t - ca_b)
    j_ca_sr = p.tauCa * (ca_tsr - ca_gsr)
    for off, vol, sign in ((TMP, p.Vol_TMP, -1.0), (BMP, p.Vol_BMP, 1.0)):
        ca, atp, caatp, mgatp, mg = y[off], y[off + 1], y[off + 2], y[off + 3], y[off + 4]
        paca, pamg = y[off + 5], y[off + 6]
        pa = p.Pa_tot - paca - pamg
        r_caatp = p.kon_CaATP * ca * atp - p.koff_CaATP * caatp
        r_mgatp = p.kon_MgATP * mg * atp - p.koff_MgATP * mgatp
        r_paca = p.kon_PaCa * ca * pa - p.koff_PaCa * paca
        r_pamg = p.kon_PaMg * mg * pa - p.koff_PaMg * pamg
        # diffusive exchange TMP -> BMP, seen with `sign` from this compartment
        j_atp = p.tauATP * (y[TMP + ATP] - y[BMP + ATP]) / vol
        j_caatp = p.tauATP * (y[TMP + CAATP] - y[BMP + CAATP]) / vol
        j_mgatp = p.tauATP * (y[TMP + MGATP] - y[BMP + MGATP]) / vol
        j_mg = p.tauMg * (y[TMP + MG] - y[BMP + MG]) / vol
        dy[off + 1] = -r_caatp - r_mgatp + sign * j_atp
        dy[off + 2] = r_caatp + sign * j_caatp
        dy[off + 3] = r_mgatp + sign * j_mgatp
        dy[off + 4] = -r_mgatp - r_pamg + sign * j_mg
        dy[off + 5] = r_paca
        dy[off + 6] = r_pamg
        dy[off] = -r_caatp - r_paca
    dy[TMP + CA] += (j_rel + j_leak_t - j_pump_t - j_ca) / p.Vol_TMP
    r_cs_t = p.kon_Cs * ca_tsr * (p.Cs_tot - y[TSR_CSCA]) - p.koff_Cs * y[TSR_CSCA]
    r_cs_g = p.kon_Cs * ca_gsr * (p.Cs_tot - y[GSR_CSCA]) - p.koff_Cs * y[GSR_CSCA]
    dy[TSR_CA] = (-j_rel - j_leak_t + j_pump_t - j_ca_sr) / p.Vol_TSR - r_cs_t
    dy[TSR_CSCA] = r_cs_t
    dy[GSR_CA] = (-j_leak_g + j_pump_g + j_ca_sr) / p.Vol_GSR - r_cs_g
    dy[GSR_CSCA] = r_cs_g
    # regulatory units (§4): only the BMP holds troponin
    on = p.kon_Tn * p.c_avail * ca_b
    off = p.koff_Tn
    t0, t1, t2, d0, d1, d2 = y[T0], y[T1], y[T2], y[D0], y[D1], y[D2]
    dy[T0] = -on * t0 + off * t1 + p.kb1 * d0
    dy[T1] = on * t0 - (off + on) * t1 + off * t2 + p.kb1 * d1
    dy[T2] = on * t1 - (off + p.ke) * t2 + p.kb2 * d2
    dy[D0] = -(on + p.kb1) * d0 + off * d1
    dy[D1] = on * d0 - (off + on + p.kb1) * d1 + off * d2
    dy[D2] = on * d1 - (off + p.kb2) * d2 + p.ke * t2
    dy[A] = 0.0
    r_tn = on * (t0 + t1 + d0 + d1) - off * (t1 + t2 + d1 + d2)
    dy[BMP + CA] += (j_leak_g - j_pump_g + j_ca) / p.Vol_BMP - r_tn


@njit(cache=True, _nrt=False)
def jac_calcium(y, p, J):
    """Jacobian of rhs_calcium w.r.t. states 10..34, added into rows and
    columns 10..34 of the full 35x35 J (the caller zeroes them); the
    coupling to the RyR is d/dO_m of J_rel only."""
    o = 0  # offset of the local indices below: J is indexed by state
    r = y[5] + y[6] + y[7] + y[8] + y[9]
    ca_t, ca_b = y[TMP + CA], y[BMP + CA]
    iT, iB = TMP + CA - o, BMP + CA - o
    iTSR, iGSR = TSR_CA - o, GSR_CA - o
    dpump_t = p.km * p.c0 / (p.c0 + ca_t) ** 2
    dpump_g = p.km * p.c0 / (p.c0 + ca_b) ** 2
    # J_rel, leaks, pumps, Ca diffusion
    a = (p.ka * r + p.kp)
    J[iT, iT] += (-a - dpump_t - p.tauCa) / p.Vol_TMP
    J[iT, iTSR] += a / p.Vol_TMP
    J[iT, iB] += p.tauCa / p.Vol_TMP
    J[iB, iB] += (-p.kp - dpump_g - p.tauCa) / p.Vol_BMP
    J[iB, iGSR] += p.kp / p.Vol_BMP
    J[iB, iT] += p.tauCa / p.Vol_BMP
    J[iTSR, iTSR] += (-a - p.tauCa) / p.Vol_TSR
    J[iTSR, iT] += (a + dpump_t) / p.Vol_TSR
    J[iTSR, iGSR] += p.tauCa / p.Vol_TSR
    J[iGSR, iGSR] += (-p.kp - p.tauCa) / p.Vol_GSR
    J[iGSR, iB] += (p.kp + dpump_g) / p.Vol_GSR
    J[iGSR, iTSR] += p.tauCa / p.Vol_GSR
    # calsequestrin
    for ica, ics in ((iTSR, TSR_CSCA - o), (iGSR, GSR_CSCA - o)):
        ca = y[ica + o]
        free = p.Cs_tot - y[ics + o]
        dca = p.kon_Cs * free
        dcs = -p.kon_Cs * ca - p.koff_Cs
        J[ica, ica] -= dca
        J[ica, ics] -= dcs
        J[ics, ica] += dca
        J[ics, ics] += dcs
    # myoplasmic reactions and diffusion of ATP species and Mg
    for off, vol, sign in ((TMP, p.Vol_TMP, -1.0), (BMP, p.Vol_BMP, 1.0)):
        b = off - o
        ca, atp, mg = y[off], y[off + 1], y[off + 4]
        pa = p.Pa_tot - y[off + 5] - y[off + 6]
        # partials of R_CaATP, R_MgATP, R_PaCa, R_PaMg
        rc_ca, rc_atp, rc_caatp = p.kon_CaATP * atp, p.kon_CaATP * ca, -p.koff_CaATP
        rm_mg, rm_atp, rm_mgatp = p.kon_MgATP * atp, p.kon_MgATP * mg, -p.koff_MgATP
        rpc_ca = p.kon_PaCa * pa
        rpc_paca = -p.kon_PaCa * ca - p.koff_PaCa
        rpc_pamg = -p.kon_PaCa * ca
        rpm_mg = p.kon_PaMg * pa
        rpm_pamg = -p.kon_PaMg * mg - p.koff_PaMg
        rpm_paca = -p.kon_PaMg * mg
        # Ca row: -R_CaATP - R_PaCa
        J[b, b] -= rc_ca + rpc_ca
        J[b, b + 1] -= rc_atp
        J[b, b + 2] -= rc_caatp
        J[b, b + 5] -= rpc_paca
        J[b, b + 6] -= rpc_pamg
        # ATP row: -R_CaATP - R_MgATP
        J[b + 1, b] -= rc_ca
        J[b + 1, b + 1] -= rc_atp + rm_atp
        J[b + 1, b + 2] -= rc_caatp
        J[b + 1, b + 3] -= rm_mgatp
        J[b + 1, b + 4] -= rm_mg
        # CaATP row: +R_CaATP
        J[b + 2, b] += rc_ca
        J[b + 2, b + 1] += rc_atp
        J[b + 2, b + 2] += rc_caatp
        # MgATP row: +R_MgATP
        J[b + 3, b + 1] += rm_atp
        J[b + 3, b + 3] += rm_mgatp
        J[b + 3, b + 4] += rm_mg
        # Mg row: -R_MgATP - R_PaMg
        J[b + 4, b + 1] -= rm_atp
        J[b + 4, b + 3] -= rm_mgatp
        J[b + 4, b + 4] -= rm_mg + rpm_mg
        J[b + 4, b + 5] -= rpm_paca
        J[b + 4, b + 6] -= rpm_pamg
        # PaCa, PaMg rows
        J[b + 5, b] += rpc_ca
        J[b + 5, b + 5] += rpc_paca
        J[b + 5, b + 6] += rpc_pamg
        J[b + 6, b + 4] += rpm_mg
        J[b + 6, b + 5] += rpm_paca
        J[b + 6, b + 6] += rpm_pamg
        # diffusion between TMP and BMP: row gets sign*tau*(x_T - x_B)/vol
        for s, tau in ((1, p.tauATP), (2, p.tauATP), (3, p.tauATP), (4, p.tauMg)):
            J[b + s, TMP + s - o] += sign * tau / vol
            J[b + s, BMP + s - o] -= sign * tau / vol
    # troponin (§4)
    on = p.kon_Tn * p.c_avail * ca_b
    don = p.kon_Tn * p.c_avail
    off = p.koff_Tn
    t0, t1, d0, d1 = y[T0], y[T1], y[D0], y[D1]
    it0, it1, it2, id0, id1, id2 = T0 - o, T1 - o, T2 - o, D0 - o, D1 - o, D2 - o
    J[it0, it0] += -on
    J[it0, it1] += off
    J[it0, id0] += p.kb1
    J[it0, iB] += -don * t0
    J[it1, it0] += on
    J[it1, it1] += -(off + on)
    J[it1, it2] += off
    J[it1, id1] += p.kb1
    J[it1, iB] += don * (t0 - t1)
    J[it2, it1] += on
    J[it2, it2] += -(off + p.ke)
    J[it2, id2] += p.kb2
    J[it2, iB] += don * t1
    J[id0, id0] += -(on + p.kb1)
    J[id0, id1] += off
    J[id0, iB] += -don * d0
    J[id1, id0] += on
    J[id1, id1] += -(off + on + p.kb1)
    J[id1, id2] += off
    J[id1, iB] += don * (d0 - d1)
    J[id2, id1] += on
    J[id2, id2] += -(off + p.kb2)
    J[id2, it2] += p.ke
    J[id2, iB] += don * d1
    # Ca_BMP row: - R_Tn
    J[iB, iB] -= don * (t0 + t1 + d0 + d1)
    for i in (it0, it1, id0, id1):
        J[iB, i] -= on
    for i in (it1, it2, id1, id2):
        J[iB, i] += off


@njit(cache=True)
def rhs(t, y, p, spikes, t_off, dy):
    """Full right-hand side dy/dt (35 states)."""
    V, _ = membrane_potential(t, p, spikes, t_off)
    kD, kmD = sensor_rates(V, p)
    ryr_flux(y, kD, kmD, p.kR, p.kmR, p.gamma, dy)
    rhs_calcium(y, p, dy)


@njit(cache=True)
def jacobian(t, y, p, spikes, t_off, Jfull):
    """Full 35x35 Jacobian (for tests and the reference solve)."""
    V, _ = membrane_potential(t, p, spikes, t_off)
    Jfull[:, :] = 0.0
    M = np.empty((10, 10))
    ryr_matrix(V, p, M)
    Jfull[:10, :10] = M
    jac_calcium(y, p, Jfull)
    drel = p.ka * (y[TSR_CA] - y[TMP + CA])
    for m in range(5, 10):
        Jfull[TMP + CA, m] = drel / p.Vol_TMP
        Jfull[TSR_CA, m] = -drel / p.Vol_TSR


# ---- sparse plan of the ROS2 matrix ------------------------------------------
# W = I - g h J is 35x35 but sparse (each species meets a few others; the RyR
# block feeds the Ca balance through J_rel only, nothing feeds back), and its
# pattern never changes for a given parameter record; numerics.sparse_plan
# turns the pattern into a static LU plan.
@njit(cache=True)
def sparse_plan(p):
    """Static LU plan (numerics.sparse_plan) of the excitation Jacobian's pattern."""
    n = N_STATE
    y = np.empty(N_STATE)
    for i in range(N_STATE):
        y[i] = 1.0 + 0.137 * i  # generic state: no accidental cancellations
    J = np.empty((n, n))
    jacobian(0.0, y, p, np.empty(0), -1.0, J)
    P = np.zeros((n, n), np.bool_)
    for i in range(n):
        for j in range(n):
            P[i, j] = J[i, j] != 0.0 or i == j
    return nu.sparse_plan(P)


# ---- ROS2 step (stages in numerics) ------------------------------------------
GAMMA_ROS2 = nu.GAMMA_ROS2


@njit(cache=True)
def make_workspace(p):
    """Scratch arrays and the sparse plan of one integration (per record p):
    a tuple (J, w, v, ip, dia, straight) to unpack once and hand to
    `ros2_stages`:
      J     the full 35x35 Jacobian (off-diagonal blocks zero but for the
            J_rel coupling);
      w     the flat LU factor;
      v     vectors: rows V_F0 .. V_FT, and row V_MISC holding the V of the
            RyR generator in J and whether it is valid (0, 1) and V and the
            sensor rates at the latest step's start (2, 3, 4);
      ip, dia  the packed plan of numerics.sparse_plan;
      straight whether the straight-line LU of `lu_generated` fits the plan.
    Arrays go to the step one by one: unpacking a tuple of arrays in a hot
    function costs reference counting at every call."""
    ip, dia = sparse_plan(p)
    return (np.zeros((N_STATE, N_STATE)), np.zeros(dia.shape[0]), np.zeros((8, N_STATE)), ip, dia,
            nu.plan_hash(ip) == lug.PLAN_HASH)


# rows of the workspace's vectors v
V_F0, V_K1, V_YTMP, V_F1, V_K2, V_FT, V_SCRATCH, V_MISC = range(8)


@njit(cache=True)
def ros2_step(t, y, h, p, spikes, t_off, ws):
    """One ROS2 step from (t, y) to t + h, in place on y (docs/model/engine.md)."""
    J, w, v, ip, dia, straight = ws
    ros2_stages(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, True)


@njit(cache=True, _nrt=False)
def _step_start(t, y, p, spikes, t_off, v):
    """f(t, y) into v[V_F0], its explicit time derivative into v[V_FT]; keeps and returns (V, kD, kmD) at t."""
    f0, ft = v[V_F0], v[V_FT]
    V, dVdt = membrane_potential(t, p, spikes, t_off)
    kD, kmD = sensor_rates(V, p)
    v[V_MISC, 2], v[V_MISC, 3], v[V_MISC, 4] = V, kD, kmD
    ryr_flux(y, kD, kmD, p.kR, p.kmR, p.gamma, f0)
    if dVdt != 0.0:  # explicit time dependence only while an AP is on: dM/dV y dV/dt
        sv = dVdt / (8.0 * p.K_V)
        ryr_flux(y, kD * sv, -kmD * sv, 0.0, 0.0, p.gamma, ft)
    else:
        for i in range(N_RYR):
            ft[i] = 0.0
    rhs_calcium(y, p, f0)
    for i in range(N_RYR, N_STATE):
        ft[i] = 0.0
    return V, kD, kmD


@njit(cache=True, _nrt=False)
def _stage_end(t, h, p, spikes, t_off, V, kD, kmD, ytmp, f1):
    """f(t + h, ytmp) into f1, the rates at t + h computed again only if V moved."""
    V1, _ = membrane_potential_on(t + h, t + 0.5 * h, p, spikes, t_off)
    if V1 != V:
        kD, kmD = sensor_rates(V1, p)
    ryr_flux(ytmp, kD, kmD, p.kR, p.kmR, p.gamma, f1)
    rhs_calcium(ytmp, p, f1)


@njit(cache=True, _nrt=False)
def ros2_stages(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, fresh):
    """One ROS2 step from (t, y) to t + h in place on y, on the unpacked
    workspace.  fresh=False: f(t, y), its time derivative (v) and the
    Jacobian (J) on the workspace are used as they are (from a step from the
    same start, that step again bit for bit; or set by ros2_restart)."""
    f0, k1, ytmp, f1, k2, ft, scratch = v[V_F0], v[V_K1], v[V_YTMP], v[V_F1], v[V_K2], v[V_FT], v[V_SCRATCH]
    if fresh:
        V, kD, kmD = _step_start(t, y, p, spikes, t_off, v)
        if v[V_MISC, 1] == 0.0 or v[V_MISC, 0] != V:  # the generator depends on V only: reuse it
            _ryr_fill(J, kD, kmD, p.kR, p.kmR, p.gamma)
            v[V_MISC, 0] = V
            v[V_MISC, 1] = 1.0
        for i in range(N_RYR, N_STATE):
            for j in range(N_STATE):  # rows 10..34 of J, refilled below
                J[i, j] = 0.0
        jac_calcium(y, p, J)
        drel = p.ka * (y[TSR_CA] - y[TMP + CA])
        for m in range(5, 10):  # J_rel coupling of the open states
            J[TMP + CA, m] = drel / p.Vol_TMP
            J[TSR_CA, m] = -drel / p.Vol_TSR
    V, kD, kmD = v[V_MISC, 2], v[V_MISC, 3], v[V_MISC, 4]
    gh = GAMMA_ROS2 * h
    if straight:  # the same arithmetic, written out for this plan
        for i in range(N_STATE):
            k1[i] = f0[i] + gh * ft[i]
        lug.factor_solve(J, gh, w, k1)
    else:
        nu.ros2_factor(w, J.reshape(N_STATE * N_STATE), gh, ip, dia)
        nu.ros2_stage1(k1, f0, ft, gh, w, ip, scratch)
    nu.ros2_predict(ytmp, y, h, k1)
    _stage_end(t, h, p, spikes, t_off, V, kD, kmD, ytmp, f1)
    if straight:
        for i in range(N_STATE):
            k2[i] = f1[i] - 2.0 * k1[i] - gh * ft[i]
        lug.solve(w, k2)
    else:
        nu.ros2_stage2(k2, f1, k1, ft, gh, w, ip, scratch)
    nu.ros2_update(y, h, k1, k2)


@njit(cache=True, _nrt=False)
def ros2_restart(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight):
    """A step from a new start (t, y) that keeps the Jacobian J of the latest
    fresh step on the workspace: f(t, y) and f_t fresh, W = I - g h J
    factorised for this h.  ROS2 is a W-method (second order for any W, see
    ros2_grid), so only the error constant changes; every linear
    conservation law holds for any state's Jacobian, so it is kept.  The
    engine's step taken again after a binding or detachment, whose start
    differs from the step's by one regulatory unit."""
    _step_start(t, y, p, spikes, t_off, v)
    ros2_stages(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, False)


@njit(cache=True, _nrt=False)
def ros2_grid(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, wg, wst, n_reuse):
    """A grid step of the engine: ros2_stages(..., fresh=True), or the same
    step with the Jacobian and LU factor W = I - g h0 J0 of an earlier fresh
    step (ROS2 is a W-method: second order for any matrix W, Verwer et al.
    1999; only its error constant changes).  Allowed with the straight-line
    LU, h within 1e-9 of that step's h0, and fewer than n_reuse steps since
    it; wg holds its factor, wst = (h0, -, steps since).  f(t, y) and f_t
    are always fresh; J is left as it was (partial steps from this start,
    fresh=False, factor it with their own h).  Returns whether W was reused."""
    if straight and abs(h - wst[0]) <= 1e-9 * wst[0] and wst[2] < n_reuse:
        f0, k1, ytmp, f1, k2, ft = v[V_F0], v[V_K1], v[V_YTMP], v[V_F1], v[V_K2], v[V_FT]
        V, kD, kmD = _step_start(t, y, p, spikes, t_off, v)
        gh = GAMMA_ROS2 * h
        for i in range(N_STATE):
            k1[i] = f0[i] + gh * ft[i]
        lug.solve(wg, k1)
        nu.ros2_predict(ytmp, y, h, k1)
        _stage_end(t, h, p, spikes, t_off, V, kD, kmD, ytmp, f1)
        for i in range(N_STATE):
            k2[i] = f1[i] - 2.0 * k1[i] - gh * ft[i]
        lug.solve(wg, k2)
        nu.ros2_update(y, h, k1, k2)
        wst[2] += 1.0
        return True
    ros2_stages(t, y, h, p, spikes, t_off, J, w, v, ip, dia, straight, True)
    for i in range(w.shape[0]):
        wg[i] = w[i]
    wst[0], wst[2] = h, 0.0
    return False


@njit(cache=True, _nrt=False)
def dense_state(y0, h, s, yb, v):
    """yb := the state s after the start y0 of the latest step (of h) taken
    on the workspace vectors v, by the step's dense output (numerics.ros2_dense):
    the engine's state within a step it has taken ahead, with no ODE work."""
    nu.ros2_dense(yb, y0, h, s, v[V_K1], v[V_K2])


# ---- step schedule ---------------------------------------------------------
@njit(cache=True)
def potential_trace(times, p, spikes, t_off):
    out = np.empty(times.shape[0])
    for i in range(times.shape[0]):
        out[i] = membrane_potential(times[i], p, spikes, t_off)[0]
    return out


@njit(cache=True)
def next_step_end(t, t_end, p, spikes, t_off):
    """End of the excitation step that starts at t: h_max normally, h_ap within
    ap_fine_window of a spike onset, never across a breakpoint of V(t)
    (onset, peak, end of fine window, end of the AP window, t_off)."""
    h = p.h_max
    te = t + h
    k = latest_spike(t, spikes)
    if k >= 0 and t < t_off:
        on = spikes[k]
        for bp in (on + p.ap_t_peak, on + p.ap_fine_window, on + p.ap_window):
            if bp > t + 1e-12 and bp < te:
                te = bp
        if t < on + p.ap_fine_window - 1e-12:
            te = min(te, t + p.h_ap)
    if k + 1 < spikes.shape[0] and spikes[k + 1] < te:
        te = spikes[k + 1]
    if t_off > t + 1e-12 and t_off < te:
        te = t_off
    if te > t_end or t_end - te < 1e-9:
        te = t_end
    return te


@njit(cache=True)
def advance(y, t, t_end, p, spikes, t_off, ws):
    """Integrate in place from t to t_end along the step schedule; returns
    the number of steps taken."""
    J, w, v, ip, dia, straight = ws
    n = 0
    while t < t_end - 1e-12:
        te = next_step_end(t, t_end, p, spikes, t_off)
        ros2_stages(t, y, te - t, p, spikes, t_off, J, w, v, ip, dia, straight, True)
        t = te
        n += 1
    return n


@njit(cache=True)
def integrate(y, t0, sample_times, p, spikes, t_off):
    """Integrate from t0 through increasing `sample_times`; returns the
    samples (n_samples x 35).  y is advanced in place."""
    ws = make_workspace(p)
    out = np.empty((sample_times.shape[0], N_STATE))
    t = t0
    for i in range(sample_times.shape[0]):
        advance(y, t, sample_times[i], p, spikes, t_off, ws)
        t = sample_times[i]
        out[i, :] = y
    return out


@njit(cache=True)
def rest_equilibrate(y, p):
    """docs/model/protocols.md: integrate at V = V0 for rest_duration (no spikes)."""
    ws = make_workspace(p)
    spikes = np.empty(0)
    t = 0.0
    T = p.rest_duration
    while t < T - 1e-12:
        h = min(p.h_rest, T - t)
        ros2_step(t, y, h, p, spikes, -1.0, ws)
        t += h


# ---- Python-level API --------------------------------------------------------
def initial_state(ps) -> np.ndarray:
    """The section-10 state (before rest equilibration)."""
    y = np.zeros(N_STATE)
    y[0] = 1.0  # RyR all in C0
    for off in (TMP, BMP):
        y[off + CA] = ps["init_Ca_MP"]
        y[off + ATP] = ps["init_ATP"]
        y[off + CAATP] = ps["init_CaATP"]
        y[off + MGATP] = ps["init_MgATP"]
        y[off + MG] = ps["init_Mg"]
        y[off + PACA] = ps["init_PaCa"]
        y[off + PAMG] = ps["init_PaMg"]
    y[TSR_CA] = y[GSR_CA] = ps["init_Ca_SR"]
    y[TSR_CSCA] = y[GSR_CSCA] = ps["init_CsCa"]
    y[A] = ps["init_A"]
    y[T0] = ps["Tn_tot"] - ps["init_A"]
    return y


def rest_state(ps, record=None) -> np.ndarray:
    """Initial condition of every protocol: the section-10 state equilibrated
    at V0 for `rest_duration` (0 in `reference`: the section-10 state)."""
    y = initial_state(ps)
    rest_equilibrate(y, ps.to_record() if record is None else record)
    return y


def derived_outputs(states: np.ndarray, ps) -> dict[str, np.ndarray]:
    """r_open, Ca_MP and R_active from state samples (n x 35)."""
    vt, vb = ps["Vol_TMP"], ps["Vol_BMP"]
    return {
        "r_open": states[:, 5:10].sum(axis=1),
        "Ca_MP": (vt * states[:, TMP + CA] + vb * states[:, BMP + CA]) / (vt + vb),
        "R_active": (states[:, D2] + states[:, A]) / ps["Tn_tot"],
    }


def conserved_totals(y: np.ndarray, ps) -> dict[str, float]:
    """The conserved quantities of docs/model/excitation.md#calcium-magnesium-and-buffers (amounts, uM*um^3, or uM)."""
    vt, vb, vtsr, vgsr = ps["Vol_TMP"], ps["Vol_BMP"], ps["Vol_TSR"], ps["Vol_GSR"]
    tn_ca = y[T1] + y[D1] + 2.0 * (y[T2] + y[D2] + y[A])
    ca = (vt * (y[TMP + CA] + y[TMP + CAATP] + y[TMP + PACA])
          + vb * (y[BMP + CA] + y[BMP + CAATP] + y[BMP + PACA] + tn_ca)
          + vtsr * (y[TSR_CA] + y[TSR_CSCA]) + vgsr * (y[GSR_CA] + y[GSR_CSCA]))
    mg = sum(v * (y[o + MG] + y[o + MGATP] + y[o + PAMG]) for o, v in ((TMP, vt), (BMP, vb)))
    atp = sum(v * (y[o + ATP] + y[o + CAATP] + y[o + MGATP]) for o, v in ((TMP, vt), (BMP, vb)))
    return {
        "ryr": float(y[:10].sum()),
        "Ca": float(ca),
        "Mg": float(mg),
        "ATP": float(atp),
        # free calsequestrin and parvalbumin are implicit (total - bound), so
        # their totals hold by construction; listed for completeness
        "Cs_TSR": float((ps["Cs_tot"] - y[TSR_CSCA]) + y[TSR_CSCA]),
        "Cs_GSR": float((ps["Cs_tot"] - y[GSR_CSCA]) + y[GSR_CSCA]),
        "Tn": float(y[TN:TN + 7].sum()),
    }


def simulate(ps, frequency_hz: float, duration_ms: float, sample_ms: float,
             t_off_ms: float | None = None, t_on_ms: float = 0.0,
             y0: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Excitation alone (ODE only, A held at its initial value) from rest.

    Returns (times_ms, states (n x 35), V (n)).  Time 0 is the stimulation
    onset; the rest equilibration (if any) happens before it."""
    if duration_ms <= 0:
        raise ValueError(f"duration must be > 0 ms, got {duration_ms!r}")
    if sample_ms <= 0:
        raise ValueError(f"sample interval must be > 0 ms, got {sample_ms!r}")
    rec = ps.to_record()
    y = rest_state(ps, rec) if y0 is None else np.array(y0, dtype=float)
    t_off = duration_ms if t_off_ms is None else float(t_off_ms)
    spikes = spike_train(frequency_hz, t_on_ms, t_off)
    n = int(round(duration_ms / sample_ms))
    times = np.arange(n + 1) * sample_ms
    states = np.empty((n + 1, N_STATE))
    states[0] = y
    if n:
        states[1:] = integrate(y, 0.0, times[1:], rec, spikes, t_off)
    V = potential_trace(times, rec, spikes, t_off)
    return times, states, V
