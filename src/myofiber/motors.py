"""The six-state myosin cycle of MODEL.md §6 (plus the reference overlay's
SRX.ADP.Pi, §11) as small pure Numba functions of the flat parameter record.

Rates are in s^-1, forces in pN, lengths in nm.  The guard of §7 enters as
two factors chosen by the engine: `gb` multiplies binding and hydrolysis,
`gr` divides every rupture rate (both 1 when the guard is off).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

# ---- motor states (MODEL.md §6, Fig. 1c) -------------------------------------
SRX = 0       # super-relaxed, detached
MATP = 1      # M.ATP, detached
MADPPI = 2    # M.ADP.Pi, detached, may bind
AMDPI = 3     # AM*ADP.Pi, attached, working
AMDP = 4      # AM*ADP, attached, working
AMADP = 5     # AM.ADP, attached, swing complete (d = Ls)
SRXDPI = 6    # reference only: SRX holding ADP.Pi (returns to M.ADP.Pi, keeps d)
N_STATES = 7
STATE_NAMES = ("SRX", "M.ATP", "M.ADP.Pi", "AM*ADP.Pi", "AM*ADP", "AM.ADP", "SRX.ADP.Pi")

# ---- event types (diagnostics) ---------------------------------------------
EV_SRX_ON = 0      # SRX -> M.ATP
EV_SRX_OFF = 1     # M.ATP -> SRX
EV_HYD = 2         # M.ATP -> M.ADP.Pi (one ATP)
EV_BIND = 3        # M.ADP.Pi -> AM*ADP.Pi
EV_PI_REL = 4      # AM*ADP.Pi -> AM*ADP / AM.ADP
EV_PI_REB = 5      # AM*ADP -> AM*ADP.Pi
EV_SWING = 6       # lever swing (d += ds)
EV_RUPT1 = 7       # AM*ADP.Pi -> M.ADP.Pi (keeps d)
EV_RUPT2 = 8       # AM*ADP, AM.ADP -> M.ATP
EV_ADP = 9         # AM.ADP -> M.ATP (ADP release, ATP binding)
EV_DPI_SRX = 10    # reference: M.ADP.Pi -> SRX.ADP.Pi
EV_DPI_ON = 11     # reference: SRX.ADP.Pi -> M.ADP.Pi
EV_RUPT_FULL = 12  # reference: AM*ADP.Pi at d = Ls -> M.ATP (rupture only)
N_EVENTS = 13
EVENT_NAMES = ("srx_on", "srx_off", "hydrolysis", "binding", "pi_release", "pi_rebinding",
               "swing", "rupture1", "rupture2", "adp_release", "madppi_srx", "srx_madppi",
               "full_stroke_rupture")

# exp() argument cap: a floating-point guard (double overflows above ~709),
# not a model parameter; forces that large never occur in a valid run.
_EXP_CAP = 700.0


@njit(cache=True)
def _exp(x):
    return math.exp(x if x < _EXP_CAP else _EXP_CAP)


@njit(cache=True)
def is_attached(s):
    return s == AMDPI or s == AMDP or s == AMADP


@njit(cache=True)
def is_srx(s):
    return s == SRX or s == SRXDPI


# ---- §6 rate laws ------------------------------------------------------------
@njit(cache=True)
def srx_tension(F, p):
    """Thick-filament tension seen by the SRX switch: F, or 0 with the
    mechanosensing switched off (`thick_feedback`, overlay no_thick_feedback)."""
    return F if p.thick_feedback > 0.5 else 0.0


@njit(cache=True)
def srx_on_rate(F, p):
    """SRX -> M.ATP (and reference SRX.ADP.Pi -> M.ADP.Pi): k01 exp(F/T01)."""
    return p.k01 * _exp(srx_tension(F, p) / p.T01)


@njit(cache=True)
def srx_off_rate(F, p):
    """M.ATP -> SRX: k10 exp(-F/T01)."""
    return p.k10 * _exp(-srx_tension(F, p) / p.T01)


@njit(cache=True)
def madppi_srx_rate(F, p):
    """Reference M.ADP.Pi -> SRX.ADP.Pi: factor k10 exp(-F/T01) (§11)."""
    return p.madppi_srx_factor * p.k10 * _exp(-srx_tension(F, p) / p.T01)


@njit(cache=True)
def pi_release_rate(p):
    """kPi exp(-[Pi]/scale); scale = inf gives the paper's constant kPi."""
    return p.kPi * math.exp(-p.Pi / p.kPi_Pi_scale)


@njit(cache=True)
def pi_rebind_rate(p):
    """k-Pi = kmax [Pi] / (cM + [Pi])."""
    return p.kmax_Pi * p.Pi / (p.cM_Pi + p.Pi)


@njit(cache=True)
def swing_rate(f, d, p):
    """ks0 exp((fa - f)/fa) if f < fa and d < Ls, else 0."""
    if f < p.fa and d < p.Ls:
        return p.ks0 * _exp((p.fa - f) / p.fa)
    return 0.0


@njit(cache=True)
def swing_new_d(f, d, p):
    """d after a swing: d + min((fa - f)/q, Ls - d); the cap lands exactly
    on Ls so that the test d < Ls is exact."""
    ds = (p.fa - f) / p.q
    if ds >= p.Ls - d:
        return p.Ls
    return d + ds


@njit(cache=True)
def k_break1(f, p):
    """Catch-slip rupture of AM*ADP.Pi (MODEL.md §6)."""
    if f <= p.b1_f_switch:
        return p.b1_catch_a * _exp(-f / p.b1_catch_f) + p.b1_slip_lo_a * _exp(f / p.b1_slip_lo_f)
    return p.b1_hi_c + p.b1_catch_a * _exp(-f / p.b1_catch_f) + p.b1_slip_hi_a * _exp(f / p.b1_slip_hi_f)


@njit(cache=True)
def k_break2(f, p):
    """Catch-slip rupture of AM*ADP and AM.ADP (MODEL.md §6)."""
    return p.b2_catch_a * _exp(-f / p.b2_catch_f) + p.b2_slip_a * _exp(f / p.b2_slip_f)


@njit(cache=True)
def bind_constants(p):
    """(beta, prefactor) of k_bi: beta = q_bind la^2 / (2 kBT),
    prefactor = sqrt(beta/pi) 2 xi / (1 + erf(0.3 sqrt(beta)))."""
    beta = p.q_bind * p.la * p.la / (2.0 * p.kBT)
    pref = math.sqrt(beta / math.pi) * 2.0 * p.xi / (1.0 + math.erf(0.3 * math.sqrt(beta)))
    return beta, pref


@njit(cache=True)
def k_bind(u, beta, pref, p):
    """Gaussian binding rate to a site at distance u (nm), without R_active
    and guard: pref exp(-beta U^2), U = u/la (MODEL.md §6)."""
    U = u / p.la
    return pref * math.exp(-beta * U * U)


# ---- attached motors: channels ----------------------------------------------
@njit(cache=True)
def attached_rates(s, f, d, gr, p):
    """Rates (r0, r1, r2) of the three channels of an attached motor in
    state s with force f and swing memory d; ruptures divided by the guard
    factor gr.  Channels: AM*ADP.Pi (swing, Pi release, rupture1), AM*ADP
    (swing, Pi rebinding, rupture2), AM.ADP (ADP release, rupture2, -)."""
    if s == AMDPI:
        r1 = 0.0
        if not (d >= p.Ls and p.full_stroke_pi_rupture_only > 0.5):
            r1 = pi_release_rate(p)  # reference: rupture only at full stroke
        return swing_rate(f, d, p), r1, k_break1(f, p) / gr
    if s == AMDP:
        return swing_rate(f, d, p), pi_rebind_rate(p), k_break2(f, p) / gr
    if s == AMADP:
        return p.kADP, k_break2(f, p) / gr, 0.0
    return 0.0, 0.0, 0.0


@njit(cache=True)
def attached_transition(s, ch, f, d, p):
    """Apply channel ch to an attached motor: (new state, new d, event type).
    A return to M.ATP ends the ATP cycle: the engine records the old d as
    the cycle's swing before this function's d = 0 takes effect."""
    if s == AMDPI:
        if ch == 0:
            return AMDPI, swing_new_d(f, d, p), EV_SWING
        if ch == 1:
            # Pi release; at full stroke the motor is AM.ADP (MODEL.md §6)
            return (AMADP if d >= p.Ls else AMDP), d, EV_PI_REL
        if d >= p.Ls and p.full_stroke_pi_rupture_only > 0.5:
            return MATP, 0.0, EV_RUPT_FULL  # reference §11: straight to M.ATP
        return MADPPI, d, EV_RUPT1           # keeps d: no more stroke than Ls per ATP
    if s == AMDP:
        if ch == 0:
            nd = swing_new_d(f, d, p)
            return (AMADP if nd >= p.Ls else AMDP), nd, EV_SWING
        if ch == 1:
            return AMDPI, d, EV_PI_REB
        return MATP, 0.0, EV_RUPT2
    # AM.ADP
    if ch == 0:
        return MATP, 0.0, EV_ADP
    return MATP, 0.0, EV_RUPT2


# ---- initial motor state (MODEL.md §6) ---------------------------------------
@njit(cache=True)
def init_motors(p, motor_node, u, w, state, d, site, owner, const_active):
    """Phase start: the Na motors farthest from the M-line are constitutively
    active and attached in AM*ADP.Pi (d = 0) to their nearest free sites;
    every other motor is in SRX.  `owner[j]` is the motor on site j (-1)."""
    nm = motor_node.shape[0]
    ns = owner.shape[0]
    na = int(p.Na + 0.5)
    for j in range(ns):
        owner[j] = -1
    for i in range(nm):
        state[i] = SRX
        d[i] = 0.0
        site[i] = -1
        const_active[i] = i >= nm - na
    for i in range(nm - na if nm > na else 0, nm):
        m = motor_node[i]
        pos = m * p.lm + w[m]
        best = -1
        best_dist = np.inf
        for j in range(ns):
            if owner[j] < 0:
                dist = abs(j * p.la + u[j] - pos)
                if dist < best_dist:
                    best_dist = dist
                    best = j
        if best >= 0:
            state[i] = AMDPI
            site[i] = best
            owner[best] = i
