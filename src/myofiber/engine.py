"""Stochastic cross-bridge engine: the exact event loop of docs/model/engine.md.

The motors (§6, `motors`) form a continuous-time Markov chain whose rates
depend on the quasi-static mechanics (§5, `mechanics`) and on the
activation R_active of the excitation ODE (§1-4, `excitation`).  Rates are
frozen between *updates*; an update happens after every event and at every
step of the excitation grid.

Event selection: Gillespie's direct method on the frozen rates (one
exponential for the total rate a0, one uniform to pick the reaction).  It
samples the same process as the paper's First Reaction Method;
`method="frm"` runs a plain First Reaction Method (one exponential per
possible reaction) and the tests check that the two agree.  Waiting times
that would end after the next grid point are discarded there and drawn
afresh (exact for piecewise-constant rates: memoryless property).

Binding is *thinned* (exact): every M.ADP.Pi motor proposes binding at a
bounding rate R_active g pref B (B >= sum over its free sites of
exp(-beta U^2) for every reachable configuration, see `bind_bound`); a
proposal is accepted with probability (true rate)/(bounding rate), the site
chosen in proportion to its rate; a rejected proposal changes nothing.  So
an update needs no per-site exponentials, only a proposal does.

Binding's rate depends on R_active(t), which varies within an excitation
step; it is sampled by thinning (§7, allowed variant).  Each grid step of
the ODE is taken ahead from its start, and R_hi, a bound of R_active over
the step, comes from its two ends (`_r_bound`; checked at run time,
failures counted as `r_bound_violations`).  Proposals come at the rate with
R_hi; one that passes the site test takes the state at t from the step's
dense output (its continuous extension, second order as the step) and is
accepted with probability R_active(t) / R_hi.  A
binding or detachment at t (A and D2 then follow the attached count, §4)
makes t the new start and takes the rest of the step ahead again.  So the
ODE advances by whole grid steps, the step schedule is never changed, and
swings, Pi release, hydrolysis and SRX flips cost no ODE work.

Schedule (docs/protocols.md; the pattern of Myokit's pacing: the loop asks only for
the next breakpoint and the control value now).  A run is a list of
contiguous control segments (`Segment`, packed by `pack_segments` into
the rows SEG_* of one float64 array): length control (the loaded node at
x_start + step + ramp + sine, x_start where the previous segment left it)
or force control (a load step or the ramp min(R t, T)).  Record times are
an array (`uniform_records` gives today's record_dt grid).  Record times
and segment ends are grid points: an excitation step never crosses one
(a segment end within SNAP_MS of a record time is moved onto it).
  * A time-varying value (force ramp below its cap, length ramp, sine) is
    re-evaluated at every update and held in between (piecewise constant);
    while it varies, steps are <= h_max also with R_active fixed.
  * At a boundary, after the old segment's value at its end: a mode change
    refactorises the mechanics for the new boundary condition (force ->
    length holds the position, length -> force applies the new load law
    from its start); the same mode with a new value (a length step, a new
    load) only recombines the boundary solution (`mech.mech_combine`: val
    is the held displacement or the load); a boundary where nothing
    changes changes nothing and draws no random number.
  * A record at a boundary's time shows the state after the new segment's
    start: at a length step, the force just after the step (T1).
  * Record memory is estimated before anything is allocated
    (`check_record_memory`, limit RECORD_BYTES_MAX).

At an update (after every event and at every grid point):
  * the control value is refreshed (when it varies), the mechanics
    re-solved and rates recomputed;
  * the mechanics is refactorised only on binding/detachment and on a
    change of control mode; a swing only changes the right-hand side; a
    change of the control value only rescales a solution;
    an event without a mechanical change recomputes only its motor's rates;
  * group totals come from the per-state member counts and an attached
    rate sum kept incrementally; a detached group's k-th member and the
    attached walk use member lists (`motors`, mechanics' attached list),
    so an event costs O(n_attached), not O(Nm).
The parameter `ode_sync_every_event` of the previous engine has no effect.
Guard (§7): while fewer than guard_n motors are attached, binding and
hydrolysis rates are x guard_factor and rupture rates / guard_factor.
Slip (§7, force segments only): loaded node moved more than slip_distance
in +x since the current run of force control began (the run's start, or
the switch from length control, after the load's elastic jump), or no
motor attached at an update: the run stops and is flagged (never raises);
the records after it are NaN (ints -1).  Length segments never slip.

Progress and signals: a total rate that is not finite, or more than
STALL_DRAWS draws within one excitation step, ends the run with StalledRun
(forces or rates far outside the model; an overflow of the force-dependent
rates once looped for ever).  The kernel returns to Python every CHUNK_WORK
units of work with its loop state and resumes there (the same sample path),
so a signal ends any run within a fraction of a second.

Storage: motors live in the packed arrays of `motors` (`mint`, `mflt`),
the site owners in `owner`; the mechanics in mechanics.MechWork (mi, mf,
band); the records in `recf`/`reci` and the cycles in `cyc` (rows below).
Clock: the kernel runs on the excitation clock (ms); motor rates are s^-1.
Reference counting: every kernel that neither allocates nor returns an
array (here, in `motors`, `mechanics` and the excitation step) is compiled
with `_nrt=False`, so passing arrays to it costs no atomic reference
counts; its arrays are owned by the caller for the whole call.  The event
loop (run_kernel) is one of them: the caller grows the cycle array between
two of its calls (chunks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from .jit import njit

from .jit import compile_notice
from . import excitation as ex
from . import mechanics as mech
from . import motors as mo
from . import numerics as nu
from .motors import (ATT, CNTS, CONST, CYC, D, EX0, EX1, EX2, FRC, G_ATT, G_BIND, JS, KS, MADPPI,
                     N_EVENTS, N_GROUPS, N_MFLT, N_MINT, N_STATES, NODE, R0, R1, R2, SITE, SRX,
                     SRXDPI, STATE, THYD)
from .layout import (N_RECF, N_RECI, RATP, RCA, RECORD_BYTES_MAX, RF, RFM, RNA, RNACT, RR, RX,  # noqa: F401
                       Segment, check_record_memory, geometry, record_bytes, uniform_records)

__all__ = ["PhaseResult", "Segment", "run_segments", "run_segments_retry", "uniform_records",
           "pack_segments", "check_record_memory", "record_bytes", "run_phase", "run_phase_retry",
           "make_seed", "bind_bound", "StalledRun"]

# rows of the per-cycle array: start, end (s from the phase start), swing (nm)
C_T0, C_T1, C_SW = range(3)
# scalar inputs of the kernel (ctl, float64): start time (ms), end of the AP
# train (ms), R_active held fixed (< 0: not), the loaded node's start position
# (nm), the work of one call (CHUNK_WORK), the draws allowed in one excitation
# step (STALL_DRAWS), the grid steps that may reuse a factor (ODE_REUSE_STEPS)
K_T0, K_TOFF, K_RFIXED, K_X0, K_CHUNK, K_STALL, K_REUSE = range(7)
N_CTL = 7
# the kernel's loop state between calls: lsi (int64), lsf (float64)
L_STARTED, L_DONE, L_STALL, L_K, L_S, L_NATT, L_NCYC, L_FORCE, L_VARIES = range(9)
N_LSI = 9
L_T, L_TS, L_XSTART, L_VAL, L_R, L_GFAC, L_F, L_ATT, L_BND, L_XCUR, L_XREF, L_FMACC, L_TSLIP = range(13)
N_LSF = 13
# work (events, rejected proposals, grid steps; about 1 us each) of one kernel
# call: the run returns to Python this often, so a signal ends it within a
# fraction of a second (a default isotonic loading phase is about 30,000)
CHUNK_WORK = 50_000
# draws allowed within one excitation step (<= h_max): a valid run makes a few
# (total rates ~1e4-1e5 /s); 1e5 would mean rates above 1e9 /s, far beyond
# the model's, and a run that would take days
STALL_DRAWS = 100_000
# grid steps of the ODE between action potentials that reuse the Jacobian and
# LU factor of the latest fresh grid step of the same h (`ex.ros2_grid`, ROS2
# as a W-method; bounded in benchmarks/check_ode_reuse.py); 0: every grid
# step fresh (3603603's ODE).  8 costs about 12% less time per replicate
# (benchmarks/NOTES-engine.md, with the full validation run that checks it).
ODE_REUSE_STEPS = 8
# rows of the packed schedule (`seg`, float64, one column per segment; see
# `Segment` for the laws).  The phase is in radians here.
(SEG_TEND, SEG_MODE, SEG_STEP, SEG_VEL, SEG_AMP, SEG_FREQ, SEG_PHASE, SEG_LOAD,
 SEG_RAMP) = range(9)
N_SEG = 9
MODE_LENGTH, MODE_FORCE = 0.0, 1.0  # values of the SEG_MODE row
# integer / float diagnostics
(I_EVENTS, I_UPDATES, I_CLAMPS, I_SLIPPED, I_NCYC, I_REFACT, I_MECHFAIL, I_GRID, I_ODE_PART,
 I_HYD, I_VIOL, I_NULL, I_BOUND, I_RVIOL, I_RREJ, I_ODE_AHEAD, I_ODE_REUSE) = range(17)
N_IDIAG = 17
# absolute slack of the bound of R_active over an excitation step (`_r_bound`):
# an algorithmic constant, not a model parameter; it costs about
# R_SLACK / R_active extra (rejected) binding proposals
R_SLACK = 1e-3
F_TSLIP, F_GUARD_TIME, F_MAXBW, F_STALL_T, F_STALL_A0, F_STALL_F, F_STALL_X = range(7)
N_FDIAG = 7


# ---- helpers -----------------------------------------------------------------
@njit(cache=True, _nrt=False)
def _bind_sites(p, m, mi, mf, owner, beta, pref, mint, mflt):
    """Free sites within bind_cutoff_U of motor node m (deformed positions),
    into mint[JS], with their base rates k_bi (no R_active, no guard) into
    mflt[KS]; returns their number.  Thin node positions increase with j,
    so scanning outward from the nearest site finds exactly the sites with
    |U| <= cutoff."""
    ns = owner.shape[0]
    P = m * p.lm + mech.disp_thick(m, mi, mf)
    jc = int(round(P / p.la))
    for _ in range(3):  # the thin filament slides: follow its displacement
        jj = min(max(jc, 0), ns - 1)
        jc = int(round((P - mech.disp_thin(jj, mi, mf)) / p.la))
    jc = min(max(jc, 0), ns - 1)
    cut = p.bind_cutoff_U
    n = 0
    j = jc
    while j >= 0:
        U = (j * p.la + mech.disp_thin(j, mi, mf) - P) / p.la
        if U < -cut:
            break
        if U <= cut and owner[j] < 0:
            mint[JS, n] = j
            mflt[KS, n] = pref * math.exp(-beta * U * U)
            n += 1
        j -= 1
    j = jc + 1
    while j < ns:
        U = (j * p.la + mech.disp_thin(j, mi, mf) - P) / p.la
        if U > cut:
            break
        if U >= -cut and owner[j] < 0:
            mint[JS, n] = j
            mflt[KS, n] = pref * math.exp(-beta * U * U)
            n += 1
        j += 1
    return n


@njit(cache=True, _nrt=False)
def bind_bound(p, beta, sum_abs_f):
    """Upper bound B of sum_j exp(-beta U_j^2) over the free sites of any
    motor, for the thinning of binding.

    A thin element's tension is a partial sum of motor forces, so
    neighbouring sites are at least s = 1 - sum|f| / (k_thin la) apart (in
    units of la).  For points at spacing >= s the sum is largest with one
    point at U = 0 (max over offsets r of h(r) + h(s - r),
    h(x) = sum_n exp(-beta (x + n s)^2), lies at r = 0 for every beta s^2;
    checked numerically, NOTES-engine.md), giving
    B = 1 + 2 sum_{n>=1} exp(-beta n^2 s^2); sites beyond the cutoff do not
    count.  The engine counts any proposal whose true rate exceeds the
    bound (`bind_bound_violations`, expected 0)."""
    s = 1.0 - sum_abs_f / (p.k_thin * p.la)
    if s <= 0.0:
        return p.N_sites  # every term is <= 1
    b = 1.0
    n = 1
    while n * s <= p.bind_cutoff_U + s:
        term = math.exp(-beta * (n * s) * (n * s))
        b += 2.0 * term
        if term < 1e-300:
            break
        n += 1
    return b


@njit(cache=True, _nrt=False)
def _group_rates(p, F, gfac, R_hi, bind_each, each):
    """Per-member rates of the groups (`each`, motors.detached_rates);
    binding is thinned at the bounding rate R_hi gfac bind_each per M.ADP.Pi
    motor (R_hi: bound of R_active over the current segment of the
    excitation step); each[N_GROUPS] = R_hi gfac (factor of the site rates)."""
    mo.detached_rates(F, gfac, p, each)
    _bind_rates(gfac, R_hi, bind_each, each)


@njit(cache=True, _nrt=False)
def _bind_rates(gfac, R_hi, bind_each, each):
    """The binding entries of `each` alone (a new bound R_hi, same forces)."""
    each[G_BIND] = R_hi * gfac * bind_each
    each[N_GROUPS] = R_hi * gfac


@njit(cache=True, _nrt=False)
def _totals(mint, each, att, grp):
    """Group totals and their sum a0: O(1), from the member counts."""
    a0 = 0.0
    for g in range(G_ATT):
        grp[g] = mo.group_members(mint, g) * each[g]
        a0 += grp[g]
    grp[G_ATT] = att
    return a0 + att


@njit(cache=True, _nrt=False)
def _select_attached(r, mint, mflt, mi):
    """The attached motor and channel at r in [0, sum of their rates):
    a walk over the attached list, O(n_attached)."""
    i = -1
    for a in range(mi[mech.CNT, 7]):
        ii = mi[mech.AIDX, a]
        if mflt[ATT, ii] > 0.0:
            i = ii
            if r < mflt[ATT, ii]:
                break
            r -= mflt[ATT, ii]
    if r < mflt[R0, i] or (mflt[R1, i] <= 0.0 and mflt[R2, i] <= 0.0):
        return i, 0
    r -= mflt[R0, i]
    if (r < mflt[R1, i] and mflt[R1, i] > 0.0) or mflt[R2, i] <= 0.0:
        return i, 1
    return i, 2


@njit(cache=True, _nrt=False)
def _select_direct(r, p, mint, mflt, owner, mi, mf, beta, pref, grp, each, idiag):
    """Gillespie direct method, r uniform in [0, a0): returns (group, motor,
    channel-or-site, u); group -1 is a proposal rejected by the site
    thinning; for binding, u in [0, 1) is the uniform left over for the
    thinning of R_active (the position of r within the chosen site's rate)."""
    g = 0
    while g < N_GROUPS - 1 and (r >= grp[g] or grp[g] <= 0.0):
        if grp[g] > 0.0:
            r -= grp[g]
        g += 1
    if g == G_ATT and grp[G_ATT] <= 0.0:  # round-off past the end: last non-empty group
        for gg in range(N_GROUPS - 1, -1, -1):
            if grp[gg] > 0.0:
                g = gg
                r = grp[gg] * (1.0 - 1e-12)
                break
    if g == G_ATT:
        i, c = _select_attached(r, mint, mflt, mi)
        return g, i, c, 0.0
    # members of a detached group share one rate: the k-th member; r - k each is uniform again
    k = min(int(r / each[g]), mo.group_members(mint, g) - 1)
    r -= k * each[g]
    sel = mo.group_member(mint, g, k)
    if g < G_BIND:
        return g, sel, 0, 0.0
    # thinning of the sites: accept with probability (sum of site rates) / bound
    rb = r / each[N_GROUPS]
    n = _bind_sites(p, mint[NODE, sel], mi, mf, owner, beta, pref, mint, mflt)
    tot = 0.0
    for kk in range(n):
        tot += mflt[KS, kk]
    if tot > each[G_BIND] / each[N_GROUPS] * (1.0 + 1e-12):
        idiag[I_BOUND] += 1  # the bound failed (never expected)
    for kk in range(n):
        if rb < mflt[KS, kk]:
            return g, sel, mint[JS, kk], rb / mflt[KS, kk]
        rb -= mflt[KS, kk]
    return -1, sel, 0, 0.0


@njit(cache=True, _nrt=False)
def _select_frm(rng, p, mint, mflt, owner, mi, mf, beta, pref, each):
    """Plain First Reaction Method: one exponential waiting time (s) per
    possible reaction (every free site of every M.ADP.Pi motor at its rate
    with R_active at its bound R_hi, no site thinning), the smallest fires.
    Returns (tau_s, g, i, c, u), u a fresh uniform for the thinning of R_active."""
    nm = mo.n_motors(mint)
    best = np.inf
    bg, bi, bc = -1, -1, -1
    for i in range(nm):
        for g in range(G_BIND):
            if mo.eligible(mint, i, g) and each[g] > 0.0:
                tau = rng.standard_exponential() / each[g]
                if tau < best:
                    best, bg, bi, bc = tau, g, i, 0
        if mint[STATE, i] == MADPPI and each[N_GROUPS] > 0.0:
            n = _bind_sites(p, mint[NODE, i], mi, mf, owner, beta, pref, mint, mflt)
            for k in range(n):
                rate = each[N_GROUPS] * mflt[KS, k]
                if rate > 0.0:
                    tau = rng.standard_exponential() / rate
                    if tau < best:
                        best, bg, bi, bc = tau, G_BIND, i, mint[JS, k]
        if mint[SITE, i] >= 0:
            for c in range(3):
                rate = mflt[R0 + c, i]
                if rate > 0.0:
                    tau = rng.standard_exponential() / rate
                    if tau < best:
                        best, bg, bi, bc = tau, G_ATT, i, c
    return best, bg, bi, bc, rng.random() if bg == G_BIND else 0.0


@njit(cache=True, _nrt=False)
def _site_violations(mint, owner):
    """Consistency of the site occupancy (a site holds at most one motor):
    attached motors whose site is not owned by them, plus the mismatch
    between owned sites and attached motors."""
    bad = 0
    n_att = 0
    for i in range(mint[CNTS, 2 * N_STATES]):
        if mint[SITE, i] >= 0:
            n_att += 1
            if owner[mint[SITE, i]] != i or not mo.is_attached(mint[STATE, i]):
                bad += 1
        elif mo.is_attached(mint[STATE, i]):
            bad += 1
    n_own = 0
    for j in range(owner.shape[0]):
        if owner[j] >= 0:
            n_own += 1
    return bad + abs(n_own - n_att)


@njit(cache=True, _nrt=False)
def _sync_A(y, p, n_att, idiag):
    """A = Tn_tot n_att / N_sites; the difference moves between D2 and A so
    that D2 + A is unchanged, D2 clamped at 0 (counted), docs/model/excitation.md#regulatory-units.
    With `ru_feedback` off (overlay no_ru_feedback) A keeps the value it
    came with: the motors do not hold units in A."""
    if p.ru_feedback < 0.5:
        return
    a_new = p.Tn_tot * n_att / p.N_sites
    d2 = y[ex.D2] - (a_new - y[ex.A])
    if d2 < 0.0:
        d2 = 0.0
        idiag[I_CLAMPS] += 1
    y[ex.D2] = d2
    y[ex.A] = a_new


@njit(cache=True, _nrt=False)
def _r_active(y, p, r_fixed):
    if r_fixed >= 0.0:
        return r_fixed
    return (y[ex.D2] + y[ex.A]) / p.Tn_tot


@njit(cache=True, _nrt=False)
def _ca_mp(y, p):
    return (p.Vol_TMP * y[ex.TMP + ex.CA] + p.Vol_BMP * y[ex.BMP + ex.CA]) / (p.Vol_TMP + p.Vol_BMP)


@njit(cache=True, _nrt=False)
def _seg_value(seg, s, t, ts, x_start):
    """The control value of segment s at t (ms; the segment began at ts):
    the load T (pN) of a force segment, the loaded node's prescribed
    position (nm) of a length segment (x_start: its position at ts).  Terms
    that are zero are skipped, so a hold is exactly x_start + step."""
    if seg[SEG_MODE, s] == MODE_FORCE:
        load, ramp = seg[SEG_LOAD, s], seg[SEG_RAMP, s]
        if ramp == 0.0:
            return load
        T = ramp * (t - ts) * 1e-3
        return T if T < load else load
    x = x_start + seg[SEG_STEP, s]
    if seg[SEG_VEL, s] != 0.0:
        x += seg[SEG_VEL, s] * (t - ts) * 1e-3
    amp, ph = seg[SEG_AMP, s], seg[SEG_PHASE, s]
    if amp != 0.0 and seg[SEG_FREQ, s] != 0.0:
        x += amp * (math.sin(2.0 * math.pi * seg[SEG_FREQ, s] * (t - ts) * 1e-3 + ph) - math.sin(ph))
    return x


@njit(cache=True, _nrt=False)
def _seg_varies(seg, s, val):
    """Whether segment s's control value still changes after the value val:
    a force ramp until its cap, a length ramp or sine always."""
    if seg[SEG_MODE, s] == MODE_FORCE:
        return seg[SEG_RAMP, s] > 0.0 and val < seg[SEG_LOAD, s]
    return seg[SEG_VEL, s] != 0.0 or (seg[SEG_AMP, s] != 0.0 and seg[SEG_FREQ, s] != 0.0)


@njit(cache=True, _nrt=False)
def _accumulate(mint, st_time, dts, F, n_att, gfac, fdiag):
    """Time integrals over an interval of constant state; returns the
    increment of the integral of the mean force of attached motors."""
    for s in range(N_STATES):
        st_time[s] += mint[CNTS, s] * dts
    if gfac != 1.0:
        fdiag[F_GUARD_TIME] += dts
    if n_att > 0:
        return F / n_att * dts
    return 0.0


@njit(cache=True, _nrt=False)
def _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb):
    """Rate refresh after a mechanical change: guard factor, forces and rates
    of the attached motors, binding bound, loaded node's displacement.
    k_pi, k_reb: the Pi release and rebinding rates (constant over a run).
    Returns (gfac, F_thick, sum of attached rates, bound B, x_load)."""
    gfac = p.guard_factor if n_att < p.guard_n else 1.0
    # forces and channel rates of every attached motor (the mechanics'
    # attached list: O(n_attached)): F_thick, sum |f|, sum of their rates
    # (their rates' exponentials and the divisions before them in one SIMD
    # pass between: the same bits as attached_rates_of, motor by motor, at a
    # third of the time)
    F = 0.0
    sabs = 0.0
    att = 0.0
    n = mi[mech.CNT, 7]
    for a in range(n):
        i = mi[mech.AIDX, a]
        fi = mech.attached_force(p, i, mint[NODE, i], mint[SITE, i], mflt[D, i], mi, mf)
        mflt[FRC, i] = fi
        F += fi
        sabs += abs(fi)
        mflt[EX0, a] = fi
        mflt[EX1, a], mflt[EX2, a] = mo.rate_scales(mint[STATE, i], fi, p)
    mo.rate_exponentials_lanes(mflt[EX0], mflt[EX1], mflt[EX2], n, p.fa)
    for a in range(n):
        i = mi[mech.AIDX, a]
        mo.set_rates(mflt, i, mo.rates_of_exponentials(mint[STATE, i], mflt[FRC, i], mflt[D, i], gfac, p, k_pi,
                                                       k_reb, mflt[EX0, a], mflt[EX1, a], mflt[EX2, a]))
        att += mflt[ATT, i]
    x_load = mech.disp_thin(mi[mech.CNT, 5] - 1, mi, mf)  # the loaded node
    return gfac, F, att, bind_bound(p, beta, sabs), x_load


@njit(cache=True, _nrt=False)
def _slip(p, force_ctl, n_att, x_cur, x_ref):
    """Slip test of §7 (force control): no motor attached, or the loaded node
    moved more than slip_distance in +x since the phase start."""
    return force_ctl and (n_att == 0 or x_cur - x_ref > p.slip_distance)


@njit(cache=True, _nrt=False)
def _record(recf, reci, k, x_cur, F, R, y, p, mint, n_att, n_atp, fm):
    """Record write at grid time k (a record point)."""
    recf[RX, k] = x_cur
    recf[RF, k] = F
    recf[RR, k] = R
    recf[RCA, k] = _ca_mp(y, p)
    recf[RFM, k] = fm
    reci[RNA, k] = n_att
    reci[RNACT, k] = mo.n_motors(mint) - mint[CNTS, SRX] - mint[CNTS, SRXDPI]
    reci[RATP, k] = n_atp


@njit(cache=True, _nrt=False)
def _blank_after_slip(recf, reci, k):
    """Grid records after a slip: NaN (ints -1)."""
    for kk in range(k + 1, recf.shape[1]):
        for r in range(N_RECF):
            recf[r, kk] = np.nan
        for r in range(N_RECI):
            reci[r, kk] = -1


@njit(cache=True, _nrt=False)
def _site_ok(mint, owner, i, j_old):
    """O(1) occupancy check of the motor an event changed: bound motors own
    their site, a detached motor's old site is free."""
    j = mint[SITE, i]
    if j >= 0:
        return owner[j] == i and mo.is_attached(mint[STATE, i])
    return not mo.is_attached(mint[STATE, i]) and (j_old < 0 or owner[j_old] < 0)


@njit(cache=True, _nrt=False)
def _apply(p, g, i, c, t, mint, mflt, owner, ev_count, st_entries):
    """Apply the selected event (group g, motor i, channel or site c) at t
    (ms) through the §6 transitions of `motors`.  Returns (binding or
    detachment, d moved, change of d, ATP cycle closed, its swing); the
    caller records a closed cycle in its cycle array."""
    s_old = mint[STATE, i]
    refactor = False
    moved = False
    closed = False
    dd = 0.0
    sw = 0.0
    if g == G_BIND:
        ev = mo.bind(mint, i, c, owner)
        refactor = True
    elif g < G_BIND:
        ev = mo.detached_transition(mint, mflt, i, g, t)
    else:
        ev, moved, refactor, closed, sw = mo.attached_event(mint, mflt, i, c, owner, p)
        dd = mflt[D, i] - sw
    ev_count[ev] += 1
    if mint[STATE, i] != s_old:
        st_entries[mint[STATE, i]] += 1
    return refactor, moved, dd, closed, sw


@njit(cache=True, _nrt=False)
def _control_now(seg, s, t, ts, x_start, val, varies):
    """The control value at t where it varies: (value, whether it still
    varies, whether it changed)."""
    if varies:
        vn = _seg_value(seg, s, t, ts, x_start)
        if vn != val:
            return vn, _seg_varies(seg, s, vn), True
    return val, varies, False


@njit(cache=True, _nrt=False)
def _next_grid(p, t, t_target, fixed, varies, spikes, t_off):
    """End of the excitation step that starts at t, never past t_target (the
    next record time or segment boundary); with R_active fixed: h_max steps
    while the control value varies, else t_target."""
    if not fixed:
        return ex.next_step_end(t, t_target, p, spikes, t_off)
    if varies:
        t_grid = t + p.h_max
        if t_grid > t_target or t_target - t_grid < 1e-9:
            t_grid = t_target
        return t_grid
    return t_target


@njit(cache=True, _nrt=False)
def _r_bound(Ra, Re):
    """Bound of R_active over an excitation step (or its rest after a
    binding or detachment) from its values at both ends, the end known from
    the step taken ahead: the larger end plus a quarter of the change (an
    interior extremum of a smooth R_active over a step of <= h_max is far
    smaller) and an absolute slack R_SLACK.  Checked at every proposal that
    needs R_active(t); a failure is counted (`r_bound_violations`)."""
    return max(Ra, Re) + 0.25 * abs(Re - Ra) + R_SLACK


@njit(cache=True, _nrt=False)
def _start(p, y, force_ctl, val, r_fixed, x0, mint, mflt, mi, mf, band, idiag):
    """Run start: A synced to the attached motors, the mechanics built (the
    loaded node at x0) and combined with the first segment's value val.
    Returns (n_attached, mechanics ok, R_active)."""
    n_att = 0
    for i in range(mo.n_motors(mint)):
        n_att += 1 if mint[SITE, i] >= 0 else 0
    if r_fixed < 0.0:
        _sync_A(y, p, n_att, idiag)
    ok = mech.mech_build(p, force_ctl, mint[NODE], mint[SITE], mflt[D], x0, mi, mf, band)
    idiag[I_REFACT] += 1
    if ok:
        mech.mech_combine(val, mi, mf)
    return n_att, ok, _r_active(y, p, r_fixed)


@njit(cache=True, _nrt=False)
def _boundary(p, seg, s, t, force_prev, val_prev, x_cur, mint, mflt, mi, mf, band, fdiag, idiag):
    """Segment s starts at t (a grid point) with the loaded node at x_cur.
    A mode change rebuilds the mechanics for the new boundary condition
    (force -> length holds x_cur, length -> force applies the load law from
    its start); the same mode with a new value (a length step, a new load)
    only recombines the boundary solution; otherwise nothing changes.
    Returns (force control, value, mechanics changed, mechanics ok)."""
    force_ctl = seg[SEG_MODE, s] == MODE_FORCE
    val = _seg_value(seg, s, t, t, x_cur)
    if force_ctl != force_prev:
        ok = mech.mech_build(p, force_ctl, mint[NODE], mint[SITE], mflt[D], x_cur, mi, mf, band)
        idiag[I_REFACT] += 1
        fdiag[F_MAXBW] = max(fdiag[F_MAXBW], mi[mech.CNT, 1])
        if ok:
            mech.mech_combine(val, mi, mf)
        return force_ctl, val, True, ok
    if val != val_prev:
        mech.mech_combine(val, mi, mf)
        return force_ctl, val, True, True
    return force_ctl, val_prev, False, True


@njit(cache=True, _nrt=False)
def _copy(dst, src):
    """dst := src (run_kernel has no NRT, which a slice assignment needs)."""
    for k in range(src.shape[0]):
        dst[k] = src[k]


@njit(cache=True, _nrt=False)
def _ode_at(ya, ta, tb, t, yb, p, v, R_hi, idiag):
    """yb := the ODE state at t within the step from (ta, ya) to tb taken
    ahead, by the step's dense output (its stages are on v); returns
    R_active(t), counting a failure of the bound R_hi."""
    ex.dense_state(ya, tb - ta, t - ta, yb, v)
    idiag[I_ODE_PART] += 1
    R = _r_active(yb, p, -1.0)
    idiag[I_RVIOL] += 1 if R > R_hi else 0
    return R


# ---- the event loop ------------------------------------------------------------
@njit(cache=True, _nrt=False)
def run_kernel(p, rng, y, spikes, ctl, seg, rec_t, method, mint, mflt, owner, mi, mf, band,
               recf, reci, cyc, ev_count, st_time, st_entries, idiag, fdiag, ws, grp, each, ya, yb,
               lsi, lsf, wg, wst):
    """Run the schedule `seg` (rows SEG_*, one column per segment) from
    excitation time ctl[K_T0] (ms) with records at the times rec_t (ms,
    rec_t[0] = ctl[K_T0], rec_t[-1] = the last segment's end).  Fills the
    records and the per-cycle array cyc in place (the caller keeps room in it
    for the next step's cycles); returns the end time and the loaded node's
    final displacement.  ODE: each excitation step is taken
    ahead from its start (ta, ya), so y holds the state at the grid point
    and R_hi (`_r_bound`) bounds R_active over the step.  A binding proposal
    that passed the site thinning takes R_active(t) from the dense output of
    the step from (ta, ya) (§7 thinning); a binding or detachment at t (A changes,
    §4) moves the start to t, A synced, and takes the rest of the step ahead.

    Chunks: the call returns at the first grid point after ctl[K_CHUNK]
    units of work (events, rejected proposals and grid steps), its loop
    state in lsi/lsf (rows L_*), and the next call resumes there with the
    same arithmetic, so the caller can answer a signal in between; lsi[L_DONE]
    says the run is complete.  ws, grp, each, ya, yb are the caller's and
    persist between the calls.  Progress (lsi[L_STALL], docs/model/engine.md):
    a total rate that is not finite (inf or NaN: no waiting time can be
    drawn) or more than ctl[K_STALL] draws within one excitation step ends
    the run, flagged for the caller to raise."""
    t0, t_off, r_fixed, x0 = ctl[K_T0], ctl[K_TOFF], ctl[K_RFIXED], ctl[K_X0]
    stall_max, n_reuse = ctl[K_STALL], ctl[K_REUSE]
    beta, pref = mo.bind_constants(p)
    k_pi, k_reb = mo.pi_release_rate(p), mo.pi_rebind_rate(p)  # constant over a run
    J, w, v, ip, dia, straight = ws  # unpacked once: the grid steps take the arrays
    fixed = r_fixed >= 0.0
    n_seg = seg.shape[1]
    if lsi[L_STARTED] == 0:
        s, ts, x_start = 0, t0, x0  # current segment, its start time and position
        force_ctl = seg[SEG_MODE, 0] == MODE_FORCE
        val = _seg_value(seg, 0, t0, t0, x0)
        varies = _seg_varies(seg, 0, val)
        n_att, ok, R = _start(p, y, force_ctl, val, r_fixed, x0, mint, mflt, mi, mf, band, idiag)
        gfac, F, att, bnd, x_cur = _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb)
        x_cur = x_cur if ok else (x0 if force_ctl else val)
        x_ref = x_cur  # slip reference: the position where the current run of force control began
        _group_rates(p, F, gfac, R, pref * bnd, each)
        t = t0
        _copy(ya, y)  # start of the current step (or its rest)
        _copy(yb, y)  # and scratch
        n_cyc = 0
        fm_acc = 0.0
        t_slip = 0.0 if force_ctl and (n_att == 0 or not ok) else np.nan  # NaN: not slipped
        _record(recf, reci, 0, x_cur, F, R, y, p, mint, n_att, 0, 0.0)
        k = 0
        lsi[L_STARTED] = 1
    else:  # resume at the grid point where the previous call returned
        k, s, n_att, n_cyc = lsi[L_K], lsi[L_S], lsi[L_NATT], lsi[L_NCYC]
        force_ctl, varies = lsi[L_FORCE] != 0, lsi[L_VARIES] != 0
        t, ts, x_start, val, R = lsf[L_T], lsf[L_TS], lsf[L_XSTART], lsf[L_VAL], lsf[L_R]
        gfac, F, att, bnd = lsf[L_GFAC], lsf[L_F], lsf[L_ATT], lsf[L_BND]
        x_cur, x_ref, fm_acc, t_slip = lsf[L_XCUR], lsf[L_XREF], lsf[L_FMACC], lsf[L_TSLIP]
    ta = t
    work_end = idiag[I_EVENTS] + idiag[I_NULL] + idiag[I_GRID] + ctl[K_CHUNK]
    while k < recf.shape[1] - 1 and math.isnan(t_slip):
        t_rec = rec_t[k + 1]
        t_bnd = seg[SEG_TEND, s]
        t_grid = _next_grid(p, t, t_rec if t_rec < t_bnd else t_bnd, fixed, varies, spikes, t_off)
        R_hi = R
        if not fixed:
            # the whole step ahead: its end bounds R_active over it
            _copy(ya, y)
            ta = t
            if ex.ros2_grid(ta, y, t_grid - ta, p, spikes, t_off, J, w, v, ip, dia, straight, wg, wst,
                            n_reuse):
                idiag[I_ODE_REUSE] += 1
            R_hi = _r_bound(R, _r_active(y, p, r_fixed))
        _bind_rates(gfac, R_hi, pref * bnd, each)  # the other rates change with the forces only
        n_draws = 0
        while True:
            a0 = _totals(mint, each, att, grp)
            n_draws += 1
            if not a0 < math.inf or n_draws > stall_max:
                # no progress: inf or NaN leaves no waiting time to draw; so many
                # draws in one step mean rates far beyond the model's
                lsi[L_STALL] = 1 if not a0 < math.inf else 2
                fdiag[F_STALL_T], fdiag[F_STALL_A0], fdiag[F_STALL_F] = t, a0, F
                fdiag[F_STALL_X] = x_cur
                break
            if method == 0:
                dt = rng.standard_exponential() / a0 * 1e3 if a0 > 0.0 else np.inf
                if not (t + dt < t_grid):
                    break
                g, i, c, u = _select_direct(rng.random() * a0, p, mint, mflt, owner, mi, mf,
                                            beta, pref, grp, each, idiag)
            else:
                tau, g, i, c, u = _select_frm(rng, p, mint, mflt, owner, mi, mf, beta, pref, each)
                dt = tau * 1e3
                if g < 0 or not (t + dt < t_grid):
                    break
            fm_acc += _accumulate(mint, st_time, dt * 1e-3, F, n_att, gfac, fdiag)
            t += dt
            if g == G_BIND and not fixed:
                # thinning of R_active(t) (§7): the ODE to t, accept with probability R(t) / R_hi
                if not u * R_hi < _ode_at(ya, ta, t_grid, t, yb, p, v, R_hi, idiag):
                    g = -1
                    idiag[I_RREJ] += 1
            if g < 0:
                idiag[I_NULL] += 1  # rejected binding proposal: nothing changes
                continue
            idiag[I_EVENTS] += 1
            j_old = mint[SITE, i]
            refactor, moved, dd, closed, sw = _apply(p, g, i, c, t, mint, mflt, owner, ev_count, st_entries)
            if closed:  # room for it: see the chunk's end below
                cyc[C_T0, n_cyc] = (mflt[THYD, i] - t0) * 1e-3
                cyc[C_T1, n_cyc] = (t - t0) * 1e-3
                cyc[C_SW, n_cyc] = sw
                n_cyc += 1
            idiag[I_VIOL] += 0 if _site_ok(mint, owner, i, j_old) else 1
            if refactor:
                n_att += 1 if g == G_BIND else -1
                if not fixed:
                    # A changes: the ODE at t (a binding has it in yb from its proposal),
                    # A synced, the rest of the step from t taken ahead
                    if g != G_BIND:
                        _ode_at(ya, ta, t_grid, t, yb, p, v, R_hi, idiag)
                    _sync_A(yb, p, n_att, idiag)
                    _copy(ya, yb)
                    _copy(y, yb)
                    ta = t
                    ex.ros2_restart(ta, y, t_grid - ta, p, spikes, t_off, J, w, v, ip, dia, straight)
                    idiag[I_ODE_AHEAD] += 1
                    R_hi = _r_bound(_r_active(ya, p, r_fixed), _r_active(y, p, r_fixed))
                ok = mech.mech_build(p, force_ctl, mint[NODE], mint[SITE], mflt[D], x_cur, mi, mf, band)
                idiag[I_REFACT] += 1
                fdiag[F_MAXBW] = max(fdiag[F_MAXBW], mi[mech.CNT, 1])
                if not ok:
                    idiag[I_MECHFAIL] += 0 if force_ctl else 1
                    t_slip = (t - t0) * 1e-3
                    break
            load_moved = False
            if varies:  # a varying control value is refreshed at every update too
                val, varies, load_moved = _control_now(seg, s, t, ts, x_start, val, varies)
            if moved and not refactor:
                # a swing changes only the right-hand side: reuse the factor;
                # z combined with val in the same pass
                mech.mech_swing_combine(p, i, dd, val, mi, mf, band)
            elif refactor or load_moved:
                mech.mech_combine(val, mi, mf)
            if refactor or moved or load_moved:
                gfac, F, att, bnd, x_cur = _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb)
                _group_rates(p, F, gfac, R_hi, pref * bnd, each)
            elif mint[SITE, i] >= 0:
                # no mechanical change: only this motor's own rates change
                att -= mflt[ATT, i]
                mo.attached_rates_of(mint, mflt, i, gfac, p, k_pi, k_reb)
                att += mflt[ATT, i]
            idiag[I_UPDATES] += 1
            if _slip(p, force_ctl, n_att, x_cur, x_ref):
                t_slip = (t - t0) * 1e-3
                break
        if not math.isnan(t_slip) or lsi[L_STALL] != 0:
            break
        # ---- grid point: the ODE at the step's end, new load, new rates
        fm_acc += _accumulate(mint, st_time, (t_grid - t) * 1e-3, F, n_att, gfac, fdiag)
        t = t_grid
        R = _r_active(y, p, r_fixed)  # y: the step taken ahead
        idiag[I_GRID] += 1
        val, varies, changed = _control_now(seg, s, t, ts, x_start, val, varies)
        if changed:  # a new control value only rescales the boundary solution
            mech.mech_combine(val, mi, mf)
        if t == t_bnd and s < n_seg - 1:
            # the next segment starts here, after the old one's value at its end
            if changed:
                gfac, F, att, bnd, x_cur = _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb)
            s += 1
            ts, x_start, force_prev = t, x_cur, force_ctl
            force_ctl, val, moved, ok = _boundary(p, seg, s, t, force_prev, val, x_cur, mint, mflt,
                                                  mi, mf, band, fdiag, idiag)
            varies = _seg_varies(seg, s, val)
            if not ok:
                idiag[I_MECHFAIL] += 0 if force_ctl else 1
                t_slip = (t - t0) * 1e-3
                break
            if moved:
                gfac, F, att, bnd, x_cur = _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb)
            if force_ctl and not force_prev:
                x_ref = x_cur  # after the new load's elastic jump, as at a run's start
            changed = changed or moved
        elif changed:
            gfac, F, att, bnd, x_cur = _refresh(p, mint, mflt, mi, mf, n_att, beta, k_pi, k_reb)
        if changed:
            _group_rates(p, F, gfac, R, pref * bnd, each)
        idiag[I_UPDATES] += 1
        if _slip(p, force_ctl, n_att, x_cur, x_ref):
            t_slip = (t - t0) * 1e-3
            break
        if t_grid == t_rec:
            k += 1
            _record(recf, reci, k, x_cur, F, R, y, p, mint, n_att, ev_count[mo.EV_HYD], fm_acc)
            fm_acc = 0.0
        if k < recf.shape[1] - 1 and (idiag[I_EVENTS] + idiag[I_NULL] + idiag[I_GRID] >= work_end
                                      or cyc.shape[1] - n_cyc < stall_max + 2):
            # the chunk's work is done, or the cycle array could fill within the
            # next step (at most stall_max draws, a cycle each): hand the loop
            # state back, resume here next call (the caller grows the array)
            lsi[L_K], lsi[L_S], lsi[L_NATT], lsi[L_NCYC] = k, s, n_att, n_cyc
            lsi[L_FORCE], lsi[L_VARIES] = 1 if force_ctl else 0, 1 if varies else 0
            lsf[L_T], lsf[L_TS], lsf[L_XSTART], lsf[L_VAL], lsf[L_R] = t, ts, x_start, val, R
            lsf[L_GFAC], lsf[L_F], lsf[L_ATT], lsf[L_BND] = gfac, F, att, bnd
            lsf[L_XCUR], lsf[L_XREF], lsf[L_FMACC], lsf[L_TSLIP] = x_cur, x_ref, fm_acc, t_slip
            return t, x_cur
    slipped = not math.isnan(t_slip)
    if slipped:
        _blank_after_slip(recf, reci, k)
    idiag[I_VIOL] += _site_violations(mint, owner)
    idiag[I_SLIPPED] = 1 if slipped else 0
    idiag[I_NCYC] = n_cyc
    idiag[I_HYD] = ev_count[mo.EV_HYD]
    fdiag[F_TSLIP] = t_slip
    lsi[L_DONE] = 1
    return t, x_cur


# ---- Python API ----------------------------------------------------------------
@dataclass
class PhaseResult:
    """One mechanical run on its record times and per completed ATP cycle.
    Times in s from the run's start, forces pN, displacements nm.  After a
    slip the records are NaN (ints: -1)."""

    t: np.ndarray
    x_load: np.ndarray
    force: np.ndarray
    R_active: np.ndarray
    Ca_MP: np.ndarray
    n_attached: np.ndarray
    n_active: np.ndarray
    atp_cum: np.ndarray
    f_mean_int: np.ndarray
    cycle_t_end: np.ndarray
    cycle_swing: np.ndarray
    slipped: bool
    t_slip: float
    diagnostics: dict
    y_exc_end: np.ndarray
    motor_state_end: dict
    cycle_t_start: np.ndarray = field(default_factory=lambda: np.empty(0))


def _grown(cyc, n, stall):
    """The cycle array with room for `stall` (the draws allowed in one
    excitation step) more cycles at least, its first n columns kept: the
    kernel returns when less is left, since a step may close a cycle per draw."""
    out = np.zeros((cyc.shape[0], 2 * cyc.shape[1] + stall + 64))
    out[:, :n] = cyc[:, :n]
    return out


def make_seed(seed) -> np.random.SeedSequence:
    """A SeedSequence from a SeedSequence or an int (docs/model/engine.md)."""
    if isinstance(seed, np.random.SeedSequence):
        return seed
    return np.random.SeedSequence(int(seed))


def _fresh_motors(rec, motor_node, n_sites):
    """Motor arrays at the §6 phase start (undeformed filaments)."""
    n_thick = int(motor_node[-1]) + 1
    mint, mflt, owner = _alloc_motors(rec, motor_node, n_sites)
    mo.init_motors(rec, motor_node, np.zeros(n_sites), np.zeros(n_thick), mint[STATE], mflt[D],
                   mint[SITE], owner, mint[CONST])
    _count_states(mint)
    mo.build_lists(mint)
    return mint, mflt, owner


def _count_states(mint):
    nm = int(mint[CNTS, 2 * N_STATES])
    st = mint[STATE, :nm]
    mint[CNTS, :N_STATES] = np.bincount(st, minlength=N_STATES)
    mint[CNTS, N_STATES:2 * N_STATES] = np.bincount(st[mint[CONST, :nm] == 0], minlength=N_STATES)


def _alloc_motors(rec, motor_node, n_sites):
    """(mint, mflt, owner): packed motor arrays (rows NODE.. / D..)."""
    nm = motor_node.shape[0]
    nbuf = int(2 * float(rec["bind_cutoff_U"])) + 4
    width = max(nm, nbuf, 2 * N_STATES + 1)
    width = -(-width // nu.LANES) * nu.LANES  # the rate exponents' rows in whole SIMD vectors
    mint = np.zeros((N_MINT, width), np.int64)
    mint[NODE, :nm] = motor_node
    mint[SITE, :] = -1
    mint[CNTS, 2 * N_STATES] = nm
    return mint, np.zeros((N_MFLT, width)), np.full(n_sites, -1, np.int64)


def motor_views(mint, mflt):
    """Per-motor views (state, d, site, const) of the packed arrays."""
    nm = int(mint[CNTS, 2 * N_STATES])
    return mint[STATE, :nm], mflt[D, :nm], mint[SITE, :nm], mint[CONST, :nm].astype(bool)




_LENGTH_FIELDS = ("step_nm", "velocity_nm_per_s", "sine_amplitude_nm", "sine_frequency_hz", "sine_phase_deg")
_FORCE_FIELDS = ("load_pN", "ramp_pN_per_s")
# a segment end this close to a record time (ms) is moved onto it: the
# excitation step schedule treats closer times as equal (ex.next_step_end)
SNAP_MS = 1e-9
def pack_segments(segments, t0_ms: float, record_times_ms=None) -> np.ndarray:
    """Validate the segments and pack them into the kernel's schedule
    array (rows SEG_*, one column per segment).  A segment end within
    SNAP_MS of a record time is moved onto it.  ValueError naming the
    segment and field on bad input."""
    segments = list(segments)
    if not segments:
        raise ValueError("the schedule needs at least one segment")
    seg = np.zeros((N_SEG, len(segments)))
    prev = t0_ms
    for n, sg in enumerate(segments):
        if not isinstance(sg, Segment):
            raise ValueError(f"segment {n}: expected an engine.Segment, got {type(sg).__name__}")
        if sg.mode not in ("length", "force"):
            raise ValueError(f"segment {n}: mode must be 'length' or 'force', got {sg.mode!r}")
        for name in ("t_end_ms",) + _LENGTH_FIELDS + _FORCE_FIELDS:
            v = getattr(sg, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)) \
                    or not np.isfinite(v):
                raise ValueError(f"segment {n}: {name} must be a finite number, got {v!r}")
        for name in (_FORCE_FIELDS if sg.mode == "length" else _LENGTH_FIELDS):
            if getattr(sg, name) != 0:
                raise ValueError(f"segment {n}: {name} applies to the other mode, not to a "
                                 f"{sg.mode} segment (got {getattr(sg, name)!r})")
        if sg.ramp_pN_per_s < 0:
            raise ValueError(f"segment {n}: ramp_pN_per_s must be >= 0, got {sg.ramp_pN_per_s!r}")
        if sg.sine_frequency_hz < 0:
            raise ValueError(f"segment {n}: sine_frequency_hz must be >= 0, got {sg.sine_frequency_hz!r}")
        t_end = float(sg.t_end_ms)
        if record_times_ms is not None and record_times_ms.size:
            j = int(np.clip(np.searchsorted(record_times_ms, t_end), 1, record_times_ms.size - 1))
            for jj in (j - 1, j):
                if abs(record_times_ms[jj] - t_end) <= SNAP_MS:
                    t_end = float(record_times_ms[jj])
        if not t_end > prev:
            raise ValueError(f"segment {n}: t_end_ms must be after the segment's start "
                             f"({prev!r} ms), got {sg.t_end_ms!r}")
        prev = t_end
        seg[SEG_TEND, n] = t_end
        seg[SEG_MODE, n] = MODE_FORCE if sg.mode == "force" else MODE_LENGTH
        seg[SEG_STEP, n] = sg.step_nm
        seg[SEG_VEL, n] = sg.velocity_nm_per_s
        seg[SEG_AMP, n] = sg.sine_amplitude_nm
        seg[SEG_FREQ, n] = sg.sine_frequency_hz
        seg[SEG_PHASE, n] = math.radians(sg.sine_phase_deg)
        seg[SEG_LOAD, n] = sg.load_pN
        seg[SEG_RAMP, n] = sg.ramp_pN_per_s
    return seg


def _check_records(rec_t, t0_ms, t_end_ms):
    """ValueError unless rec_t is finite, strictly increasing, from t0_ms
    to the last segment's end t_end_ms."""
    if rec_t.ndim != 1 or rec_t.size < 2:
        raise ValueError(f"record times must be a 1-D array of at least 2 times, got shape {rec_t.shape}")
    if not np.all(np.isfinite(rec_t)):
        raise ValueError("record times must be finite")
    if not np.all(np.diff(rec_t) > 0):
        raise ValueError("record times must be strictly increasing")
    if rec_t[0] != t0_ms:
        raise ValueError(f"the first record time must be the start time {t0_ms!r} ms, got {rec_t[0]!r}")
    if rec_t[-1] != t_end_ms:
        raise ValueError(f"the last record time must be the last segment's end {t_end_ms!r} ms, "
                         f"got {rec_t[-1]!r}")


def run_segments(ps, y_exc0, t0_ms, segments, record_times_ms, spikes_ms, t_off_ms, seed,
                 motor_state0=None, *, method="direct", r_active_fixed=None, record_t_s=None) -> PhaseResult:
    """Run a schedule of control segments (`Segment`, docs/model/mechanics.md, docs/model/myosin-cycle.md, docs/model/engine.md) from
    excitation time t0_ms, the motor and excitation state carried through.

    record_times_ms: increasing absolute record times, the first t0_ms, the
    last the last segment's end; a record at a segment boundary shows the
    state after the new segment's start (its step).  record_t_s: the
    PhaseResult.t to report (s from t0; `uniform_records` gives both),
    default (record_times_ms - t0_ms) 1e-3.
    y_exc0: excitation state at t0_ms (copied).  spikes_ms, t_off_ms: the
    AP train on the excitation clock (ms).  seed: SeedSequence or int.
    motor_state0: `motor_state_end` of a previous run, or None for the §6
    start (Na motors attached in AM*ADP.Pi, all others SRX; loaded node at 0).
    method: "direct" (Gillespie direct) or "frm" (plain First Reaction).
    r_active_fixed: if given, R_active is held at this value and the
    excitation ODE is not integrated (tests)."""
    compile_notice()
    if method not in ("direct", "frm"):
        raise ValueError(f"method must be 'direct' or 'frm', got {method!r}")
    if not np.isfinite(t0_ms):
        raise ValueError(f"start time must be finite, got {t0_ms!r}")
    rec_t = np.ascontiguousarray(record_times_ms, dtype=float)
    if rec_t.ndim == 1:
        check_record_memory(rec_t.size)
    seg = pack_segments(segments, t0_ms, rec_t if rec_t.ndim == 1 else None)
    _check_records(rec_t, t0_ms, seg[SEG_TEND, -1])
    if record_t_s is None:
        record_t_s = (rec_t - t0_ms) * 1e-3
    elif np.shape(record_t_s) != rec_t.shape:
        raise ValueError(f"record_t_s must have the record times' shape {rec_t.shape}, got {np.shape(record_t_s)}")
    rec = ps.to_record()
    n_thick, motor_node = geometry(ps)
    n_sites = int(ps["N_sites"])
    if motor_node.shape[0] < 1:
        raise ValueError("need at least one motor")
    if motor_node[-1] * ps["lm"] > (n_sites - 1) * ps["la"]:
        raise ValueError("thin filament shorter than the thick filament's motor region")
    ss = make_seed(seed)
    rng = np.random.default_rng(ss)
    y = np.array(y_exc0, dtype=float, copy=True)
    nm = motor_node.shape[0]
    if motor_state0 is None:
        mint, mflt, owner = _fresh_motors(rec, motor_node, n_sites)
        x0 = 0.0
    else:
        mint, mflt, owner = _alloc_motors(rec, motor_node, n_sites)
        mint[STATE, :nm] = motor_state0["state"]
        mflt[D, :nm] = motor_state0["d"]
        mint[SITE, :nm] = motor_state0["site"]
        mint[CONST, :nm] = motor_state0["const_active"]
        mint[CYC, :nm] = motor_state0["cycle_open"]
        mflt[THYD, :nm] = motor_state0["t_hyd_ms"]
        for i in range(nm):
            s = mint[SITE, i]
            if s >= 0:
                if owner[s] >= 0:
                    raise ValueError(f"site {s} holds two motors in motor_state0")
                owner[s] = i
        x0 = float(motor_state0["x_load"])
        _count_states(mint)
        mo.build_lists(mint)
    mw = mech.make_mech_work(nm, n_sites, n_thick)
    n_rec = rec_t.size
    recf = np.zeros((N_RECF, n_rec))
    reci = np.zeros((N_RECI, n_rec), np.int64)
    cyc = np.zeros((3, 0))  # the ATP cycles: sized before each call of the kernel (_grown)
    ev_count = np.zeros(N_EVENTS, np.int64)
    st_time = np.zeros(N_STATES)
    st_entries = np.zeros(N_STATES, np.int64)
    idiag = np.zeros(N_IDIAG, np.int64)
    fdiag = np.zeros(N_FDIAG)
    spikes = np.ascontiguousarray(spikes_ms, dtype=float)
    ctl = np.zeros(N_CTL)
    ctl[K_T0], ctl[K_TOFF], ctl[K_X0] = t0_ms, t_off_ms, x0
    ctl[K_RFIXED] = -1.0 if r_active_fixed is None else float(r_active_fixed)
    ctl[K_CHUNK], ctl[K_STALL], ctl[K_REUSE] = CHUNK_WORK, STALL_DRAWS, ODE_REUSE_STEPS
    # the kernel's state between its calls (chunks of CHUNK_WORK): a signal
    # raises here, between two calls, within a fraction of a second
    ws = ex.make_workspace(rec)
    grp, each = np.zeros(N_GROUPS), np.zeros(N_GROUPS + 1)
    ya, yb = y.copy(), y.copy()
    lsi, lsf = np.zeros(N_LSI, np.int64), np.zeros(N_LSF)
    wg, wst = np.zeros_like(ws[1]), np.array([-1.0, 0.0, 0.0])  # the reusable factor, its (h, V, age)
    while not lsi[L_DONE]:
        if cyc.shape[1] - lsi[L_NCYC] < ctl[K_STALL] + 2:  # the kernel itself never allocates
            cyc = _grown(cyc, int(lsi[L_NCYC]), int(ctl[K_STALL]))
        t_end, x_end = run_kernel(rec, rng, y, spikes, ctl, seg, rec_t, 0 if method == "direct" else 1,
                                  mint, mflt, owner, mw.mi, mw.mf, mw.band, recf, reci, cyc,
                                  ev_count, st_time, st_entries, idiag, fdiag, ws, grp, each, ya, yb,
                                  lsi, lsf, wg, wst)
        if lsi[L_STALL]:
            raise StalledRun(_stall_message(lsi[L_STALL], fdiag, t0_ms, seg))
    n_cyc = int(idiag[I_NCYC])
    diagnostics = {
        "n_events": int(idiag[I_EVENTS]),
        "n_null_events": int(idiag[I_NULL]),
        "bind_bound_violations": int(idiag[I_BOUND]),
        "r_bound_violations": int(idiag[I_RVIOL]),
        "n_r_rejections": int(idiag[I_RREJ]),
        "n_updates": int(idiag[I_UPDATES]),
        "n_grid_steps": int(idiag[I_GRID]),
        "n_refactor": int(idiag[I_REFACT]),
        "n_ode_partial_steps": int(idiag[I_ODE_PART]),
        "n_ode_ahead_steps": int(idiag[I_ODE_AHEAD]),
        "n_ode_reused_steps": int(idiag[I_ODE_REUSE]),
        "events_by_type": {name: int(ev_count[k]) for k, name in enumerate(mo.EVENT_NAMES)},
        "d2_clamps": int(idiag[I_CLAMPS]),
        "guard_time": float(fdiag[F_GUARD_TIME]),
        "mech_failures": int(idiag[I_MECHFAIL]),
        "site_violations": int(idiag[I_VIOL]),
        "max_bandwidth": int(fdiag[F_MAXBW]),
        "state_time": {name: float(st_time[k]) for k, name in enumerate(mo.STATE_NAMES)},
        "state_entries": {name: int(st_entries[k]) for k, name in enumerate(mo.STATE_NAMES)},
        "n_hydrolyses": int(idiag[I_HYD]),
        "seed_entropy": ss.entropy, "seed_spawn_key": tuple(ss.spawn_key),
    }
    slipped = bool(idiag[I_SLIPPED])
    state_end = {
        "state": mint[STATE, :nm].copy(), "d": mflt[D, :nm].copy(), "site": mint[SITE, :nm].copy(),
        "const_active": mint[CONST, :nm].astype(bool), "cycle_open": mint[CYC, :nm].astype(bool),
        "t_hyd_ms": mflt[THYD, :nm].copy(), "x_load": float(x_end), "t_end_ms": float(t_end),
    }
    return PhaseResult(
        t=np.asarray(record_t_s, dtype=float), x_load=recf[RX], force=recf[RF], R_active=recf[RR],
        Ca_MP=recf[RCA], n_attached=reci[RNA], n_active=reci[RNACT], atp_cum=reci[RATP],
        f_mean_int=recf[RFM], cycle_t_end=cyc[C_T1, :n_cyc].copy(),
        cycle_swing=cyc[C_SW, :n_cyc].copy(), slipped=slipped,
        t_slip=float(fdiag[F_TSLIP]) if slipped else float("nan"), diagnostics=diagnostics,
        y_exc_end=y, motor_state_end=state_end, cycle_t_start=cyc[C_T0, :n_cyc].copy(),
    )


class StalledRun(ValueError):
    """A replicate that stopped making progress (docs/model/engine.md): its
    total event rate is not finite, or it needs more than STALL_DRAWS draws
    within one excitation step.  Both mean forces or rates far outside what
    the model represents; the message names the time and the state."""


def _stall_message(code, fdiag, t0_ms, seg):
    t = float(fdiag[F_STALL_T])
    s = min(int(np.searchsorted(seg[SEG_TEND], t, side="right")), seg.shape[1] - 1)
    where = (f"the run stopped making progress at t = {t - t0_ms:.6g} ms from its start (segment {s}; "
             f"thick-filament tension {fdiag[F_STALL_F]:.6g} pN, loaded end at {fdiag[F_STALL_X]:.6g} nm): ")
    if code == 1:
        return where + (f"the total event rate is {float(fdiag[F_STALL_A0])} (an overflow of the force-dependent "
                        "rates: forces far beyond what the rate laws represent)")
    return where + (f"more than {STALL_DRAWS:,} events within one excitation step (rates far beyond "
                    "the model's)")


def run_segments_retry(ps, y_exc0, t0_ms, segments, record_times_ms, spikes_ms, t_off_ms, seed,
                       motor_state0=None, **kw):
    """Early-slip retry of docs/model/engine.md (`early_slip_retry`, reference only):
    a run that slips before `early_slip_time` s from t0 is rerun with the
    next seed of its own seed sequence (SeedSequence.spawn), up to
    `early_slip_max_retries` times.  Returns (result, n_retries).  With the
    switch off this is exactly run_segments."""
    ss = make_seed(seed)
    res = run_segments(ps, y_exc0, t0_ms, segments, record_times_ms, spikes_ms, t_off_ms, ss,
                       motor_state0, **kw)
    if not ps["early_slip_retry"]:
        return res, 0
    children = ss.spawn(int(ps["early_slip_max_retries"]))
    n = 0
    while res.slipped and res.t_slip < ps["early_slip_time"] and n < len(children):
        res = run_segments(ps, y_exc0, t0_ms, segments, record_times_ms, spikes_ms, t_off_ms,
                           children[n], motor_state0, **kw)
        n += 1
    res.diagnostics["early_slip_retries"] = n
    return res, n


def _one_phase(ps, t0_ms, duration_s, control, load_max_pN):
    """The schedule of run_phase: one segment over uniform records,
    (segments, record times in ms, their offsets in s)."""
    if control not in ("force", "length"):
        raise ValueError(f"control must be 'force' or 'length', got {control!r}")
    rec_ms, rec_s = uniform_records(t0_ms, duration_s, ps["record_dt"])
    if control == "force":
        seg = Segment(float(rec_ms[-1]), "force", load_pN=float(load_max_pN), ramp_pN_per_s=float(ps["load_rate"]))
    else:
        seg = Segment(float(rec_ms[-1]), "length")
    return [seg], rec_ms, rec_s


def run_phase(ps, y_exc0, t0_ms, duration_s, spikes_ms, t_off_ms, control, load_max_pN=0.0,
              seed=0, motor_state0=None, *, method="direct", r_active_fixed=None) -> PhaseResult:
    """One mechanical phase on the record_dt grid (docs/model/mechanics.md, docs/model/myosin-cycle.md, docs/model/engine.md): a
    schedule of one segment (`run_segments`).  control: "force" (T(t) =
    min(load_rate t, load_max_pN), t since the phase start) or "length"
    (loaded node held where it is: 0 for a fresh start, the chained state's
    x_load when `motor_state0` is given).  The other arguments as in
    run_segments."""
    segs, rec_ms, rec_s = _one_phase(ps, t0_ms, duration_s, control, load_max_pN)
    return run_segments(ps, y_exc0, t0_ms, segs, rec_ms, spikes_ms, t_off_ms, seed, motor_state0,
                        method=method, r_active_fixed=r_active_fixed, record_t_s=rec_s)


def run_phase_retry(ps, y_exc0, t0_ms, duration_s, spikes_ms, t_off_ms, control, load_max_pN=0.0,
                    seed=0, motor_state0=None, **kw):
    """run_phase with the early-slip retry of `run_segments_retry`.
    Returns (result, n_retries)."""
    segs, rec_ms, rec_s = _one_phase(ps, t0_ms, duration_s, control, load_max_pN)
    return run_segments_retry(ps, y_exc0, t0_ms, segs, rec_ms, spikes_ms, t_off_ms, seed, motor_state0,
                              record_t_s=rec_s, **kw)
