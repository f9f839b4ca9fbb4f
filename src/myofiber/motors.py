"""The six-state myosin cycle of docs/model/myosin-cycle.md (plus the reference overlay's
SRX.ADP.Pi, §11) as small pure Numba functions of the flat parameter record.

Rates are in s^-1, forces in pN, lengths in nm.  The guard of §7 enters as
two factors chosen by the engine: `gb` multiplies binding and hydrolysis,
`gr` divides every rupture rate (both 1 when the guard is off).

This module owns the whole cycle: the state table, the rate laws, the
reaction groups of the detached motors (each member of a group has the
same rate), the transitions (detached, hydrolysis, attached) and the packed
motor storage (`mint` int64, `mflt` float64, rows named below) on which the
transitions act.  Where a motor binds (the site search) and the event
selection belong to the engine (§7).
"""

from __future__ import annotations

import math

import numpy as np
from . import numerics as nu
from .jit import njit

# ---- motor states (docs/model/myosin-cycle.md, Fig. 1c) -------------------------------------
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

# ---- reaction groups (docs/model/myosin-cycle.md): detached groups share one rate per member
G_SRX_ON = 0    # SRX -> M.ATP
G_DPI_ON = 1    # reference: SRX.ADP.Pi -> M.ADP.Pi
G_SRX_OFF = 2   # non-constitutive M.ATP -> SRX
G_HYD = 3       # M.ATP -> M.ADP.Pi
G_DPI_SRX = 4   # reference: non-constitutive M.ADP.Pi -> SRX.ADP.Pi
G_BIND = 5      # M.ADP.Pi -> AM*ADP.Pi (rate per site: the engine's site search)
G_ATT = 6       # the channels of the attached motors
N_GROUPS = 7

# ---- packed motor storage ---------------------------------------------------
# rows of mint (int64); CNTS holds the per-state counts n_in[0:7] and those of
# the non-constitutive motors n_nc[7:14] (only they may enter SRX), and the
# number of motors at [2 N_STATES]; JS is the engine's scratch of candidate
# sites.  Member lists: list L = 2 s + const holds the motors in state s of
# that kind (non-constitutive first), in row SL + L, LN[L] long; LPOS is each
# motor's place in its list.  A group's k-th member is then O(1).
NODE, STATE, SITE, CONST, CYC, JS, CNTS, LPOS, LN = range(9)
SL = 9
N_MINT = SL + 2 * N_STATES
# rows of mflt (float64): swing memory, hydrolysis time (ms), force, total
# attached rate, channel rates, scratch site rates of the engine, and the
# engine's scratch of the attached motors' rate exponentials (EX0..EX2, by
# place in the attached list: `rate_exponentials_lanes`)
D, THYD, FRC, ATT, R0, R1, R2, KS, EX0, EX1, EX2 = range(11)
N_MFLT = 11


@njit(cache=True, _nrt=False)
def _exp(x):
    """exp with its argument capped at numerics.EXP_CAP: a floating-point
    guard (a double overflows above ~709), not a model parameter; forces that
    large never occur in a valid run.  numerics.exp_capped, so that a rate
    evaluated alone has the bits of the same rate evaluated in SIMD lanes."""
    return nu.exp_capped(x)


@njit(cache=True, _nrt=False)
def is_attached(s):
    return s == AMDPI or s == AMDP or s == AMADP


@njit(cache=True, _nrt=False)
def is_srx(s):
    return s == SRX or s == SRXDPI


# ---- §6 rate laws ------------------------------------------------------------
@njit(cache=True, _nrt=False)
def srx_tension(F, p):
    """Thick-filament tension seen by the SRX switch: F, or 0 with the
    mechanosensing switched off (`thick_feedback`, overlay no_thick_feedback)."""
    return F if p.thick_feedback > 0.5 else 0.0


@njit(cache=True, _nrt=False)
def srx_on_rate(F, p):
    """SRX -> M.ATP (and reference SRX.ADP.Pi -> M.ADP.Pi): k01 exp(F/T01)."""
    return p.k01 * _exp(srx_tension(F, p) / p.T01)


@njit(cache=True, _nrt=False)
def srx_off_rate(F, p):
    """M.ATP -> SRX: k10 exp(-F/T01)."""
    return p.k10 * _exp(-srx_tension(F, p) / p.T01)


@njit(cache=True, _nrt=False)
def madppi_srx_rate(F, p):
    """Reference M.ADP.Pi -> SRX.ADP.Pi: factor k10 exp(-F/T01) (§11)."""
    return p.madppi_srx_factor * p.k10 * _exp(-srx_tension(F, p) / p.T01)


@njit(cache=True, _nrt=False)
def pi_release_rate(p):
    """kPi exp(-[Pi]/scale); scale = inf gives the paper's constant kPi."""
    return p.kPi * math.exp(-p.Pi / p.kPi_Pi_scale)


@njit(cache=True, _nrt=False)
def pi_rebind_rate(p):
    """k-Pi = kmax [Pi] / (cM + [Pi])."""
    return p.kmax_Pi * p.Pi / (p.cM_Pi + p.Pi)


@njit(cache=True, _nrt=False)
def swing_rate(f, d, p):
    """ks0 exp((fa - f)/fa) if f < fa and d < Ls, else 0."""
    c, sl = rate_scales(AMDP, f, p)
    return swing_of(f, d, p, rate_exponentials(f, p.fa, c, sl)[0])


@njit(cache=True, _nrt=False)
def swing_new_d(f, d, p):
    """d after a swing: d + min((fa - f)/q, Ls - d); the cap lands exactly
    on Ls so that the test d < Ls is exact."""
    ds = (p.fa - f) / p.q
    if ds >= p.Ls - d:
        return p.Ls
    return d + ds


@njit(cache=True, _nrt=False)
def k_break1(f, p):
    """Catch-slip rupture of AM*ADP.Pi (docs/model/myosin-cycle.md)."""
    return _rupture(AMDPI, f, p)


@njit(cache=True, _nrt=False)
def k_break2(f, p):
    """Catch-slip rupture of AM*ADP and AM.ADP (docs/model/myosin-cycle.md)."""
    return _rupture(AMDP, f, p)


@njit(cache=True, _nrt=False)
def _rupture(s, f, p):
    """The rupture law of attached state s at force f (k_break1, k_break2)."""
    c, sl = rate_scales(s, f, p)
    _, e_catch, e_slip = rate_exponentials(f, p.fa, c, sl)
    return rupture_of(s, f, p, e_catch, e_slip)


@njit(cache=True, _nrt=False)
def bind_constants(p):
    """(beta, prefactor) of k_bi: beta = q_bind la^2 / (2 kBT),
    prefactor = sqrt(beta/pi) 2 xi / (1 + erf(0.3 sqrt(beta)))."""
    beta = p.q_bind * p.la * p.la / (2.0 * p.kBT)
    pref = math.sqrt(beta / math.pi) * 2.0 * p.xi / (1.0 + math.erf(0.3 * math.sqrt(beta)))
    return beta, pref


@njit(cache=True, _nrt=False)
def k_bind(u, beta, pref, p):
    """Gaussian binding rate to a site at distance u (nm), without R_active
    and guard: pref exp(-beta U^2), U = u/la (docs/model/myosin-cycle.md)."""
    U = u / p.la
    return pref * math.exp(-beta * U * U)


# ---- attached motors: channels ----------------------------------------------
@njit(cache=True, _nrt=False)
def attached_rates(s, f, d, gr, p):
    """Rates (r0, r1, r2) of the three channels of an attached motor in
    state s with force f and swing memory d; ruptures divided by the guard
    factor gr.  Channels: AM*ADP.Pi (swing, Pi release, rupture1), AM*ADP
    (swing, Pi rebinding, rupture2), AM.ADP (ADP release, rupture2, -)."""
    return attached_rates_k(s, f, d, gr, p, pi_release_rate(p), pi_rebind_rate(p))


@njit(cache=True, inline="always")
def _unguard(k, gr):
    """k / gr; without the guard (gr = 1) k itself, which is the same number."""
    return k if gr == 1.0 else k / gr


@njit(cache=True, _nrt=False, error_model="numpy")
def attached_rates_k(s, f, d, gr, p, k_pi, k_reb):
    """attached_rates with the force-independent Pi release and rebinding
    rates given (k_pi = pi_release_rate(p), k_reb = pi_rebind_rate(p)),
    for a loop over many motors."""
    if not is_attached(s):
        return 0.0, 0.0, 0.0
    c, sl = rate_scales(s, f, p)
    e_sw, e_catch, e_slip = rate_exponentials(f, p.fa, c, sl)
    return rates_of_exponentials(s, f, d, gr, p, k_pi, k_reb, e_sw, e_catch, e_slip)


@njit(cache=True, _nrt=False)
def rate_scales(s, f, p):
    """The catch and slip force scales (pN) of attached state s's rupture law
    at force f: k_break1's in AM*ADP.Pi (the slip scale by the side of
    b1_f_switch), k_break2's after it."""
    if s == AMDPI:
        return p.b1_catch_f, (p.b1_slip_lo_f if f <= p.b1_f_switch else p.b1_slip_hi_f)
    return p.b2_catch_f, p.b2_slip_f


@njit(cache=True, inline="always")
def rate_exponentials(f, fa, c, sl):
    """(exp((fa - f)/fa), exp(-f/c), exp(f/sl)): the exponentials of the swing
    law and of a rupture law with the scales (c, sl) of rate_scales; given to
    rates_of_exponentials they make an attached motor's rates."""
    return _exp((fa - f) / fa), _exp(-f / c), _exp(f / sl)


@njit(cache=True, _nrt=False, error_model="numpy")
def rate_exponentials_lanes(fr, cr, sr, n, fa):
    """rate_exponentials of many motors at once: on entry fr, cr, sr hold
    each motor's (f, c, sl), on return its three exponentials.  The loop runs
    over n rounded up to numerics.LANES (the arrays are that long; the extra
    lanes are scratch), in whole SIMD vectors: the same arithmetic as one
    call, so the same bits.  IEEE division (error_model "numpy": no test for a
    zero divisor, which would keep the loop scalar; the scales are > 0, and a
    padding lane may hold anything)."""
    m = (n + nu.LANES - 1) // nu.LANES * nu.LANES
    for a in range(m):
        e_sw, e_catch, e_slip = rate_exponentials(fr[a], fa, cr[a], sr[a])
        fr[a] = e_sw
        cr[a] = e_catch
        sr[a] = e_slip


@njit(cache=True, inline="always")
def swing_of(f, d, p, e_sw):
    """The swing law from its exponential e_sw = exp((fa - f)/fa): ks0 e_sw
    while f < fa and d < Ls, else 0."""
    return p.ks0 * e_sw if (f < p.fa and d < p.Ls) else 0.0


@njit(cache=True, inline="always")
def rupture_of(s, f, p, e_catch, e_slip):
    """The catch-slip rupture law of attached state s from its two
    exponentials (rate_exponentials with the scales of rate_scales):
    k_break1 in AM*ADP.Pi (two branches at b1_f_switch), k_break2 after it."""
    if s == AMDPI:
        if f <= p.b1_f_switch:
            return p.b1_catch_a * e_catch + p.b1_slip_lo_a * e_slip
        return p.b1_hi_c + p.b1_catch_a * e_catch + p.b1_slip_hi_a * e_slip
    return p.b2_catch_a * e_catch + p.b2_slip_a * e_slip


@njit(cache=True, _nrt=False)
def rates_of_exponentials(s, f, d, gr, p, k_pi, k_reb, e_sw, e_catch, e_slip):
    """Channel rates (r0, r1, r2) of attached state s from its
    rate_exponentials: swing_rate, k_break1 and k_break2 in the same
    arithmetic (the swing's exponential is not read where the swing is off)."""
    sw = swing_of(f, d, p, e_sw)
    kb = rupture_of(s, f, p, e_catch, e_slip)
    if s == AMDPI:
        r1 = 0.0
        if not (d >= p.Ls and p.full_stroke_pi_rupture_only > 0.5):
            r1 = k_pi  # reference: rupture only at full stroke
        return sw, r1, _unguard(kb, gr)
    if s == AMDP:
        return sw, k_reb, _unguard(kb, gr)
    if s == AMADP:
        return p.kADP, _unguard(kb, gr), 0.0
    return 0.0, 0.0, 0.0


@njit(cache=True, _nrt=False)
def attached_transition(s, ch, f, d, p):
    """Apply channel ch to an attached motor: (new state, new d, event type).
    A return to M.ATP ends the ATP cycle: the engine records the old d as
    the cycle's swing before this function's d = 0 takes effect."""
    if s == AMDPI:
        if ch == 0:
            return AMDPI, swing_new_d(f, d, p), EV_SWING
        if ch == 1:
            # Pi release; at full stroke the motor is AM.ADP (docs/model/myosin-cycle.md)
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


# ---- initial motor state (docs/model/myosin-cycle.md) ---------------------------------------
@njit(cache=True, _nrt=False)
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


# ---- transitions on the packed storage (docs/model/myosin-cycle.md) --------------------------
@njit(cache=True, _nrt=False)
def n_motors(mint):
    return mint[CNTS, 2 * N_STATES]


@njit(cache=True, _nrt=False)
def _list_add(mint, L, i):
    n = mint[LN, L]
    mint[SL + L, n] = i
    mint[LPOS, i] = n
    mint[LN, L] = n + 1


@njit(cache=True, _nrt=False)
def _list_remove(mint, L, i):
    """Swap-remove motor i from list L."""
    n = mint[LN, L] - 1
    pos = mint[LPOS, i]
    last = mint[SL + L, n]
    mint[SL + L, pos] = last
    mint[LPOS, last] = pos
    mint[LN, L] = n


@njit(cache=True, _nrt=False)
def build_lists(mint):
    """Member lists from the states (after the counts are set)."""
    for L in range(2 * N_STATES):
        mint[LN, L] = 0
    for i in range(n_motors(mint)):
        _list_add(mint, 2 * mint[STATE, i] + mint[CONST, i], i)


@njit(cache=True, _nrt=False)
def set_state(mint, i, s_new):
    """Change motor i's state, keeping the per-state counts (all motors and
    the non-constitutive ones, which alone may enter SRX) and the lists."""
    s_old = mint[STATE, i]
    c = mint[CONST, i]
    mint[CNTS, s_old] -= 1
    mint[CNTS, s_new] += 1
    if c == 0:
        mint[CNTS, N_STATES + s_old] -= 1
        mint[CNTS, N_STATES + s_new] += 1
    _list_remove(mint, 2 * s_old + c, i)
    _list_add(mint, 2 * s_new + c, i)
    mint[STATE, i] = s_new


@njit(cache=True, _nrt=False)
def group_state(g):
    """The state whose motors form detached group g (constitutive ones only
    where the group admits them, see group_members)."""
    if g == G_SRX_ON:
        return SRX
    if g == G_DPI_ON:
        return SRXDPI
    if g == G_SRX_OFF or g == G_HYD:
        return MATP
    return MADPPI


@njit(cache=True, _nrt=False)
def group_member(mint, g, k):
    """The k-th member (0-based, k < group_members) of detached group g: the
    non-constitutive list of the group's state first, then the constitutive
    one (groups of non-constitutive motors only stop at the first)."""
    L = 2 * group_state(g)
    n0 = mint[LN, L]
    if k < n0:
        return mint[SL + L, k]
    return mint[SL + L + 1, k - n0]


@njit(cache=True, _nrt=False)
def group_members(mint, g):
    """Number of motors in detached group g."""
    if g == G_SRX_ON:
        return mint[CNTS, SRX]
    if g == G_DPI_ON:
        return mint[CNTS, SRXDPI]
    if g == G_SRX_OFF:
        return mint[CNTS, N_STATES + MATP]
    if g == G_HYD:
        return mint[CNTS, MATP]
    if g == G_DPI_SRX:
        return mint[CNTS, N_STATES + MADPPI]
    if g == G_BIND:
        return mint[CNTS, MADPPI]
    return 0


@njit(cache=True, _nrt=False)
def eligible(mint, i, g):
    """Is motor i a member of detached group g?"""
    s = mint[STATE, i]
    if g == G_SRX_ON:
        return s == SRX
    if g == G_DPI_ON:
        return s == SRXDPI
    if g == G_SRX_OFF:
        return s == MATP and mint[CONST, i] == 0
    if g == G_HYD:
        return s == MATP
    if g == G_DPI_SRX:
        return s == MADPPI and mint[CONST, i] == 0
    if g == G_BIND:
        return s == MADPPI
    return False


@njit(cache=True, _nrt=False)
def detached_rates(F, gb, p, each):
    """Per-member rates of the detached groups but binding (thick-filament
    tension F, guard factor gb on hydrolysis) into each[G_SRX_ON..G_DPI_SRX]."""
    each[G_SRX_ON] = srx_on_rate(F, p)
    each[G_DPI_ON] = each[G_SRX_ON]
    each[G_SRX_OFF] = srx_off_rate(F, p)
    each[G_HYD] = p.kh * gb
    each[G_DPI_SRX] = madppi_srx_rate(F, p)


@njit(cache=True, _nrt=False)
def detached_transition(mint, mflt, i, g, t_ms):
    """Apply a transition of detached group g (not binding) to motor i at
    time t_ms; returns the event type.  Hydrolysis spends one ATP, resets the
    swing memory (d := 0) and opens a new cycle, stamped with its time."""
    if g == G_SRX_ON:
        set_state(mint, i, MATP)
        return EV_SRX_ON
    if g == G_DPI_ON:
        set_state(mint, i, MADPPI)
        return EV_DPI_ON
    if g == G_SRX_OFF:
        set_state(mint, i, SRX)
        return EV_SRX_OFF
    if g == G_HYD:
        set_state(mint, i, MADPPI)
        mflt[D, i] = 0.0
        mint[CYC, i] = 1
        mflt[THYD, i] = t_ms
        return EV_HYD
    set_state(mint, i, SRXDPI)
    return EV_DPI_SRX


@njit(cache=True, _nrt=False)
def bind(mint, i, j, owner):
    """M.ADP.Pi motor i binds site j (AM*ADP.Pi, d kept)."""
    set_state(mint, i, AMDPI)
    mint[SITE, i] = j
    owner[j] = i
    return EV_BIND


@njit(cache=True, _nrt=False)
def attached_rates_of(mint, mflt, i, gr, p, k_pi, k_reb):
    """Channel rates of attached motor i from its stored force into mflt
    (k_pi, k_reb: pi_release_rate(p), pi_rebind_rate(p), as in
    attached_rates_k)."""
    set_rates(mflt, i, attached_rates_k(mint[STATE, i], mflt[FRC, i], mflt[D, i], gr, p, k_pi, k_reb))


@njit(cache=True, inline="always")
def set_rates(mflt, i, rates):
    """Store motor i's channel rates (r0, r1, r2) and their sum."""
    r0, r1, r2 = rates
    mflt[R0, i] = r0
    mflt[R1, i] = r1
    mflt[R2, i] = r2
    mflt[ATT, i] = r0 + r1 + r2


@njit(cache=True, _nrt=False)
def attached_event(mint, mflt, i, ch, owner, p):
    """Apply channel ch to attached motor i.  Returns (event type, d moved,
    detached, cycle closed, swing of the closed cycle): a return to M.ATP
    after a hydrolysis closes the ATP cycle, its swing is d before the reset."""
    s_old = mint[STATE, i]
    d_old = mflt[D, i]
    s_new, d_new, ev = attached_transition(s_old, ch, mflt[FRC, i], d_old, p)
    closed = s_new == MATP and mint[CYC, i] == 1
    if closed:
        mint[CYC, i] = 0
    mflt[D, i] = d_new
    if s_new != s_old:
        set_state(mint, i, s_new)
    detached = not is_attached(s_new)
    if detached:
        owner[mint[SITE, i]] = -1
        mint[SITE, i] = -1
    return ev, d_new != d_old, detached, closed, d_old
