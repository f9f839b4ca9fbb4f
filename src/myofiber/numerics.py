"""Numerics (layer 1): the sparse LU with a static plan, the stages of
the ROS2 Rosenbrock method and its dense output, and an exponential that
vectorises.  No physiology here: the excitation module
(docs/model/excitation.md) supplies the sparsity pattern, the right-hand sides and the
Jacobian; these kernels know only arrays.

ROS2 is the two-stage L-stable Rosenbrock method of Verwer et al. (1999)
with the exact Jacobian J and the explicit time derivative f_t:
    W = I - g h J,  g = 1 + 1/sqrt(2)
    W k1 = f(t, y) + g h f_t
    W k2 = f(t + h, y + h k1) - 2 k1 - g h f_t
    y   += h (3/2 k1 + 1/2 k2)
Stages solve with the exact Jacobian, so every linear conservation law of
the ODE is kept to round-off (docs/model/engine.md).
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from numba.extending import intrinsic

from .jit import njit

__all__ = ["EXP_CAP", "EXP_FLOOR", "exp_capped", "LANES",
           "GAMMA_ROS2", "sparse_plan", "sparse_factor", "sparse_solve", "ros2_factor", "plan_hash",
           "straight_line_source",
           "ros2_stage1", "ros2_predict", "ros2_stage2", "ros2_update", "ros2_dense"]

GAMMA_ROS2 = 1.0 + 1.0 / math.sqrt(2.0)


# ---- an exponential in SIMD lanes ---------------------------------------------
# The motors' rate refresh evaluates two or three exponentials for each
# attached motor after every swing: about a million per 0.5 s replicate,
# 14% of the engine's time in libm's exp (one call each; LLVM cannot
# vectorise a call).  exp_capped is the same function written out in
# arithmetic that LLVM vectorises over a loop (motors.rate_exponentials_lanes):
#   exp(x) = 2^k exp(r),  k = round(x / ln 2),  r = x - k ln 2 (Cody-Waite,
#   ln 2 split in two so that k ln2_hi is exact),  |r| <= ln(2) / 2,
# exp(r) by its Taylor polynomial of degree 13 (truncation < 4e-18 relative),
# evaluated by Estrin's scheme, and 2^k built from its bits.  Within 2 ulp of
# math.exp (tests/test_numerics.py); no fast-math flags, so every lane gives
# the bits of the scalar call.  k = round(x / ln 2) comes from adding
# 1.5 * 2^52, which leaves k in the low bits of the sum.
EXP_CAP = 700.0      # arguments above (and NaN) give exp(EXP_CAP), as math.exp(min(x, cap))
EXP_FLOOR = -708.0   # below: 0 (math.exp is subnormal there, < 3.3e-308)
LANES = 8            # a loop over lanes is padded to a multiple of this (AVX-512: 8 doubles)
_LOG2E = 1.4426950408889634
_LN2_HI = 6.93147180369123816490e-01
_LN2_LO = 1.90821492927058770002e-10
_SHIFT = 6755399441055744.0  # 1.5 * 2**52


@intrinsic
def _f64_from_bits(typingctx, n):
    """The float64 whose IEEE bits are the int64 n."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.float64))
    return types.float64(types.int64), codegen


@intrinsic
def _bits_of_f64(typingctx, x):
    """The IEEE bits of the float64 x, as an int64."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.int64))
    return types.int64(types.float64), codegen


@njit(cache=True, inline="always")
def exp_capped(x):
    """exp(min(x, EXP_CAP)) within 2 ulp; 0 for x < EXP_FLOOR; NaN gives
    exp(EXP_CAP), as min(NaN, cap) does in a comparison x < cap."""
    xc = x if x < EXP_CAP else EXP_CAP
    xc = xc if xc > EXP_FLOOR else EXP_FLOOR
    kd = xc * _LOG2E + _SHIFT
    ki = _bits_of_f64(kd)
    kd -= _SHIFT
    r = (xc - kd * _LN2_HI) - kd * _LN2_LO
    r2 = r * r
    r4 = r2 * r2
    q0 = (1.0 + r) + r2 * (0.5 + r * (1.0 / 6.0))
    q1 = ((1.0 / 24.0) + r * (1.0 / 120.0)) + r2 * ((1.0 / 720.0) + r * (1.0 / 5040.0))
    q2 = ((1.0 / 40320.0) + r * (1.0 / 362880.0)) + r2 * ((1.0 / 3628800.0) + r * (1.0 / 39916800.0))
    q3 = (1.0 / 479001600.0) + r * (1.0 / 6227020800.0)
    e = ((q0 + r4 * q1) + (r4 * r4) * (q2 + r4 * q3)) * _f64_from_bits((ki + 1023) << 52)
    return 0.0 if x < EXP_FLOOR else e


# ---- sparse LU with a static plan -------------------------------------------
# W = I - g h J is sparse and its pattern never changes for a given ODE.  A
# fill-reducing order and the symbolic elimination are computed once; each
# step then factorises along that plan without pivoting (valid when W is
# dominated by its diagonal, as for I minus h times a rate matrix).
# the plan is one int64 array `ip` (header: n, then the offset of each part)
# and the float array `dia`: a kernel that takes it passes two arrays, not 14
# (every array argument of a Numba call costs reference counting)
(P_ORDER, P_LPTR, P_LIDX, P_UPTR, P_UIDX, P_LPOS, P_UPOS, P_DPOS, P_UPDPTR, P_UPDT, P_UPDL,
 P_UPDU, P_SRC) = range(1, 14)
N_HEAD = 14


@njit(cache=True)
def sparse_plan(P):
    """Static LU plan of the n x n boolean pattern P (diagonal included).
    Returns (ip, dia): a greedy minimum-degree order, the factor's pattern,
    and flat storage of the factor's entries in row-major pattern order
    (part P_SRC: flat index of each entry in the full matrix; `dia`: 1 on
    the diagonal), with every index the factorisation and the solves need,
    so the per-step work is straight loops over short integer lists."""
    n = P.shape[0]
    # greedy minimum-degree order on the symmetrised pattern
    G = P | P.T
    done = np.zeros(n, np.bool_)
    order = np.empty(n, np.int64)
    for step in range(n):
        best, best_deg = -1, n + 1
        for v in range(n):
            if not done[v]:
                deg = 0
                for u in range(n):
                    if u != v and not done[u] and G[v, u]:
                        deg += 1
                if deg < best_deg:
                    best, best_deg = v, deg
        order[step] = best
        done[best] = True
        for a in range(n):
            if not done[a] and G[best, a]:
                for b in range(n):
                    if not done[b] and G[best, b]:
                        G[a, b] = True
    Q = np.zeros((n, n), np.bool_)
    for a in range(n):
        for b in range(n):
            Q[a, b] = P[order[a], order[b]]
    for k in range(n):  # symbolic elimination: fill-in
        for i in range(k + 1, n):
            if Q[i, k]:
                for j in range(k + 1, n):
                    if Q[k, j]:
                        Q[i, j] = True
    l_ptr = np.zeros(n + 1, np.int64)
    u_ptr = np.zeros(n + 1, np.int64)
    for k in range(n):
        l_ptr[k + 1] = l_ptr[k] + np.sum(Q[k + 1:, k])
        u_ptr[k + 1] = u_ptr[k] + np.sum(Q[k, k + 1:])
    l_idx = np.empty(l_ptr[n], np.int64)
    u_idx = np.empty(u_ptr[n], np.int64)
    for k in range(n):
        c = l_ptr[k]
        for i in range(k + 1, n):
            if Q[i, k]:
                l_idx[c] = i
                c += 1
        c = u_ptr[k]
        for j in range(k + 1, n):
            if Q[k, j]:
                u_idx[c] = j
                c += 1
    nnz = np.sum(Q)
    pos = np.full((n, n), -1, np.int64)
    src = np.empty(nnz, np.int64)   # flat index of the entry in the full matrix
    dia = np.zeros(nnz)             # 1 on the diagonal (W = I - g h J)
    c = 0
    for a in range(n):
        for b in range(n):
            if Q[a, b]:
                pos[a, b] = c
                src[c] = order[a] * n + order[b]
                dia[c] = 1.0 if a == b else 0.0
                c += 1
    dpos = np.empty(n, np.int64)
    lpos = np.empty(l_ptr[n], np.int64)
    upos = np.empty(u_ptr[n], np.int64)
    upd_ptr = np.zeros(n + 1, np.int64)
    for k in range(n):
        dpos[k] = pos[k, k]
        for q in range(l_ptr[k], l_ptr[k + 1]):
            lpos[q] = pos[l_idx[q], k]
        for q in range(u_ptr[k], u_ptr[k + 1]):
            upos[q] = pos[k, u_idx[q]]
        upd_ptr[k + 1] = upd_ptr[k] + (l_ptr[k + 1] - l_ptr[k]) * (u_ptr[k + 1] - u_ptr[k])
    upd_t = np.empty(upd_ptr[n], np.int64)  # W[i, j] -= W[i, k] * W[k, j]
    upd_l = np.empty(upd_ptr[n], np.int64)
    upd_u = np.empty(upd_ptr[n], np.int64)
    c = 0
    for k in range(n):
        for qa in range(l_ptr[k], l_ptr[k + 1]):
            for qb in range(u_ptr[k], u_ptr[k + 1]):
                upd_t[c] = pos[l_idx[qa], u_idx[qb]]
                upd_l[c] = lpos[qa]
                upd_u[c] = upos[qb]
                c += 1
    return _pack((order, l_ptr, l_idx, u_ptr, u_idx, lpos, upos, dpos, upd_ptr, upd_t, upd_l,
                  upd_u, src)), dia


@njit(cache=True)
def _pack(parts):
    """One int64 array: [n, offsets of the 13 parts..., the parts]."""
    total = N_HEAD
    for a in parts:
        total += a.shape[0]
    ip = np.empty(total, np.int64)
    ip[0] = parts[0].shape[0]
    o = N_HEAD
    k = 1
    for a in parts:
        ip[k] = o
        ip[o:o + a.shape[0]] = a
        o += a.shape[0]
        k += 1
    return ip


@njit(cache=True, inline="always")
def sparse_factor(w, ip):
    """LU factorisation in place on the flat entries w (no pivoting); the
    diagonal keeps the pivots' reciprocals (the solves multiply)."""
    n = ip[0]
    o_lptr, o_lpos, o_dpos = ip[P_LPTR], ip[P_LPOS], ip[P_DPOS]
    o_uptr, o_updt, o_updl, o_updu = ip[P_UPDPTR], ip[P_UPDT], ip[P_UPDL], ip[P_UPDU]
    for k in range(n):
        dk = ip[o_dpos + k]
        inv = 1.0 / w[dk]
        w[dk] = inv
        for q in range(ip[o_lptr + k], ip[o_lptr + k + 1]):
            w[ip[o_lpos + q]] *= inv
        for q in range(ip[o_uptr + k], ip[o_uptr + k + 1]):
            w[ip[o_updt + q]] -= w[ip[o_updl + q]] * w[ip[o_updu + q]]


@njit(cache=True, inline="always")
def sparse_solve(w, ip, b, bp):
    """Solve with the factor w in place on b (original order); bp is scratch."""
    n = ip[0]
    o_ord, o_lptr, o_lidx, o_lpos = ip[P_ORDER], ip[P_LPTR], ip[P_LIDX], ip[P_LPOS]
    o_uptr, o_uidx, o_upos, o_dpos = ip[P_UPTR], ip[P_UIDX], ip[P_UPOS], ip[P_DPOS]
    for a in range(n):
        bp[a] = b[ip[o_ord + a]]
    for k in range(n):
        x = bp[k]
        for q in range(ip[o_lptr + k], ip[o_lptr + k + 1]):
            bp[ip[o_lidx + q]] -= w[ip[o_lpos + q]] * x
    for k in range(n - 1, -1, -1):
        t = bp[k]
        for q in range(ip[o_uptr + k], ip[o_uptr + k + 1]):
            t -= w[ip[o_upos + q]] * bp[ip[o_uidx + q]]
        bp[k] = t * w[ip[o_dpos + k]]
    for a in range(n):
        b[ip[o_ord + a]] = bp[a]


# ---- ROS2 stages -------------------------------------------------------------
@njit(cache=True, inline="always")
def ros2_factor(w, jflat, gh, ip, dia):
    """W = I - g h J on the plan's entries (J flat, row-major), factorised."""
    o = ip[P_SRC]
    for c in range(dia.shape[0]):
        w[c] = dia[c] - gh * jflat[ip[o + c]]
    sparse_factor(w, ip)


@njit(cache=True, inline="always")
def ros2_stage1(k1, f0, ft, gh, w, ip, scratch):
    """W k1 = f(t, y) + g h f_t."""
    for i in range(k1.shape[0]):
        k1[i] = f0[i] + gh * ft[i]
    sparse_solve(w, ip, k1, scratch)


@njit(cache=True, inline="always")
def ros2_predict(ytmp, y, h, k1):
    """The second stage's argument y + h k1."""
    for i in range(y.shape[0]):
        ytmp[i] = y[i] + h * k1[i]


@njit(cache=True, inline="always")
def ros2_stage2(k2, f1, k1, ft, gh, w, ip, scratch):
    """W k2 = f(t + h, y + h k1) - 2 k1 - g h f_t."""
    for i in range(k2.shape[0]):
        k2[i] = f1[i] - 2.0 * k1[i] - gh * ft[i]
    sparse_solve(w, ip, k2, scratch)


@njit(cache=True, inline="always")
def ros2_update(y, h, k1, k2):
    """y += h (3/2 k1 + 1/2 k2)."""
    for i in range(y.shape[0]):
        y[i] += h * (1.5 * k1[i] + 0.5 * k2[i])


# The step's continuous extension: y(t + s) ~ y + s (b1 k1 + b2 k2), 0 <= s <= h,
# with th = s / h, b2 = (th/2 - g) / (1 - 2 g), b1 = 1 + b2.  Expanding the
# stages (k1 = f + g h (J f + f_t) + O(h^2), k2 = -f + (1 - 3g) h (J f + f_t)
# + O(h^2)) gives y + s f + s^2/2 (J f + f_t) + O(h^3) for every th: second
# order, the order of the step itself, and at th = 1 the step's b = (3/2, 1/2).
# A linear combination of the stages, so it keeps the linear conservation laws
# as the step does.
_B2_DEN = 1.0 - 2.0 * GAMMA_ROS2


@njit(cache=True, inline="always")
def ros2_dense(yb, y, h, s, k1, k2):
    """yb := the step's dense output at t + s (0 <= s <= h) from its start y
    and its stages k1, k2 (the step from t to t + h)."""
    b2 = (0.5 * s / h - GAMMA_ROS2) / _B2_DEN
    b1 = 1.0 + b2
    for i in range(y.shape[0]):
        yb[i] = y[i] + s * (b1 * k1[i] + b2 * k2[i])


# ---- straight-line code for one plan -----------------------------------------
# The plan's loops over short index lists are latency-bound (each multiply-add
# waits for an index load).  For the one pattern the excitation model has,
# the same operations in the same order are written out as straight-line
# code (`lu_generated`, generated by `straight_line_source`); the values live
# in locals, so the LU and the solves give bit-identical results to
# sparse_factor / sparse_solve, faster.  A plan is recognised by its hash.
@njit(cache=True)
def plan_hash(ip):
    """64-bit FNV-1a hash of a packed plan (which straight-line code fits)."""
    h = np.uint64(14695981039346656037)
    prime = np.uint64(1099511628211)
    for v in ip:
        x = np.uint64(v & 0xFFFFFFFFFFFF)
        for _ in range(6):
            h = (h ^ (x & np.uint64(0xFF))) * prime
            x = x >> np.uint64(8)
    return np.int64(h & np.uint64(0x7FFFFFFFFFFFFFFF))


def straight_line_source(ip, dia, command: str) -> str:
    """Source of a module with `PLAN_HASH`, `factor_solve(J, gh, w, b)`
    (W = I - g h J gathered from the n x n J, factorised into w, then
    W x = b in place on b)
    and `solve(w, b)`: the operations of ros2_factor + sparse_solve for this
    plan, in their order.  `command` regenerates the file (its header)."""
    ip = [int(v) for v in ip]
    n = ip[0]
    part = {k: ip[ip[k]:ip[k + 1]] if k + 1 < N_HEAD else ip[ip[k]:] for k in range(1, N_HEAD)}
    order, l_ptr, l_idx, u_ptr, u_idx = (part[k] for k in (P_ORDER, P_LPTR, P_LIDX, P_UPTR, P_UIDX))
    lpos, upos, dpos, upd_ptr, upd_t, upd_l, upd_u, src = (
        part[k] for k in (P_LPOS, P_UPOS, P_DPOS, P_UPDPTR, P_UPDT, P_UPDL, P_UPDU, P_SRC))
    nnz = len(dia)

    def solve_lines():
        out = [f"    x{a} = b[{order[a]}]" for a in range(n)]
        for k in range(n):
            for q in range(l_ptr[k], l_ptr[k + 1]):
                i = l_idx[q]
                out.append(f"    x{i} = x{i} - w{lpos[q]} * x{k}")
        for k in range(n - 1, -1, -1):
            terms = "".join(f" - w{upos[q]} * x{u_idx[q]}" for q in range(u_ptr[k], u_ptr[k + 1]))
            # t -= ... left to right, as sparse_solve
            out.append(f"    x{k} = (x{k}{terms}) * w{dpos[k]}" if terms else f"    x{k} = x{k} * w{dpos[k]}")
        out += [f"    b[{order[a]}] = x{a}" for a in range(n)]
        return out

    used = sorted(set(lpos[:l_ptr[n]]) | set(upos[:u_ptr[n]]) | set(dpos))
    lines = [
        f'"""Straight-line sparse LU and solves of one static plan (n = {n}, {nnz} entries).',
        "",
        f"Generated by `{command}`; do not edit.  The operations are those of",
        "numerics.ros2_factor + numerics.sparse_solve for the plan with hash",
        "PLAN_HASH, in the same order (bit-identical results, no index loads).",
        '"""',
        "",
        "from .jit import njit",
        "",
        f"PLAN_HASH = {plan_hash(np.array(ip, np.int64))}",
        "",
        "",
        "@njit(cache=True, _nrt=False)",
        "def factor_solve(J, gh, w, b):",
        '    """W = I - g h J factorised into w; b := W^-1 b."""',
    ]
    for c in range(nnz):
        lines.append(f"    w{c} = {float(dia[c])!r} - gh * J[{src[c] // n}, {src[c] % n}]")
    for k in range(n):
        d = dpos[k]
        lines.append(f"    w{d} = 1.0 / w{d}")
        for q in range(l_ptr[k], l_ptr[k + 1]):
            lines.append(f"    w{lpos[q]} = w{lpos[q]} * w{d}")
        for q in range(upd_ptr[k], upd_ptr[k + 1]):
            t, a, b = upd_t[q], upd_l[q], upd_u[q]
            lines.append(f"    w{t} = w{t} - w{a} * w{b}")
    lines += [f"    w[{c}] = w{c}" for c in used]
    lines += solve_lines()
    lines += ["", "", "@njit(cache=True, _nrt=False)", "def solve(w, b):",
              '    """b := W^-1 b with the factor from factor_solve."""']
    lines += [f"    w{c} = w[{c}]" for c in used]
    lines += solve_lines()
    return "\n".join(lines) + "\n"
