"""Numerics (layer 1): the sparse LU with a static plan and the stages of
the ROS2 Rosenbrock method.  No physiology here: the excitation module
(MODEL.md §1-4) supplies the sparsity pattern, the right-hand sides and the
Jacobian; these kernels know only arrays.

ROS2 is the two-stage L-stable Rosenbrock method of Verwer et al. (1999)
with the exact Jacobian J and the explicit time derivative f_t:
    W = I - g h J,  g = 1 + 1/sqrt(2)
    W k1 = f(t, y) + g h f_t
    W k2 = f(t + h, y + h k1) - 2 k1 - g h f_t
    y   += h (3/2 k1 + 1/2 k2)
Stages solve with the exact Jacobian, so every linear conservation law of
the ODE is kept to round-off (MODEL.md §7).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["GAMMA_ROS2", "sparse_plan", "sparse_factor", "sparse_solve", "ros2_factor",
           "ros2_stage1", "ros2_predict", "ros2_stage2", "ros2_update"]

GAMMA_ROS2 = 1.0 + 1.0 / math.sqrt(2.0)


# ---- sparse LU with a static plan -------------------------------------------
# W = I - g h J is sparse and its pattern never changes for a given ODE.  A
# fill-reducing order and the symbolic elimination are computed once; each
# step then factorises along that plan without pivoting (valid when W is
# dominated by its diagonal, as for I minus h times a rate matrix).
@njit(cache=True)
def sparse_plan(P):
    """Static LU plan of the n x n boolean pattern P (diagonal included).
    Returns (order, l_ptr, l_idx, u_ptr, u_idx, lpos, upos, dpos, upd_ptr,
    upd_t, upd_l, upd_u, src, dia): a greedy minimum-degree order, the
    factor's pattern, and flat storage of the factor's entries in row-major
    pattern order (`src`: flat index of each entry in the full matrix, `dia`:
    1 on the diagonal), with every index the factorisation and the solves
    need, so the per-step work is straight loops over short integer lists."""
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
    return order, l_ptr, l_idx, u_ptr, u_idx, lpos, upos, dpos, upd_ptr, upd_t, upd_l, upd_u, src, dia


@njit(cache=True, inline="always")
def sparse_factor(w, plan):
    """LU factorisation in place on the flat entries w (no pivoting); the
    diagonal keeps the pivots' reciprocals (the solves multiply)."""
    (order, l_ptr, l_idx, u_ptr, u_idx, lpos, upos, dpos,
     upd_ptr, upd_t, upd_l, upd_u, src, dia) = plan
    for k in range(order.shape[0]):
        inv = 1.0 / w[dpos[k]]
        w[dpos[k]] = inv
        for q in range(l_ptr[k], l_ptr[k + 1]):
            w[lpos[q]] *= inv
        for q in range(upd_ptr[k], upd_ptr[k + 1]):
            w[upd_t[q]] -= w[upd_l[q]] * w[upd_u[q]]


@njit(cache=True, inline="always")
def sparse_solve(w, plan, b, bp):
    """Solve with the factor w in place on b (original order); bp is scratch."""
    (order, l_ptr, l_idx, u_ptr, u_idx, lpos, upos, dpos,
     upd_ptr, upd_t, upd_l, upd_u, src, dia) = plan
    n = order.shape[0]
    for a in range(n):
        bp[a] = b[order[a]]
    for k in range(n):
        x = bp[k]
        for q in range(l_ptr[k], l_ptr[k + 1]):
            bp[l_idx[q]] -= w[lpos[q]] * x
    for k in range(n - 1, -1, -1):
        t = bp[k]
        for q in range(u_ptr[k], u_ptr[k + 1]):
            t -= w[upos[q]] * bp[u_idx[q]]
        bp[k] = t * w[dpos[k]]
    for a in range(n):
        b[order[a]] = bp[a]


# ---- ROS2 stages -------------------------------------------------------------
@njit(cache=True, inline="always")
def ros2_factor(w, jflat, gh, plan):
    """W = I - g h J on the plan's entries (J flat, row-major), factorised."""
    src, dia = plan[12], plan[13]
    for c in range(src.shape[0]):
        w[c] = dia[c] - gh * jflat[src[c]]
    sparse_factor(w, plan)


@njit(cache=True, inline="always")
def ros2_stage1(k1, f0, ft, gh, w, plan, scratch):
    """W k1 = f(t, y) + g h f_t."""
    for i in range(k1.shape[0]):
        k1[i] = f0[i] + gh * ft[i]
    sparse_solve(w, plan, k1, scratch)


@njit(cache=True, inline="always")
def ros2_predict(ytmp, y, h, k1):
    """The second stage's argument y + h k1."""
    for i in range(y.shape[0]):
        ytmp[i] = y[i] + h * k1[i]


@njit(cache=True, inline="always")
def ros2_stage2(k2, f1, k1, ft, gh, w, plan, scratch):
    """W k2 = f(t + h, y + h k1) - 2 k1 - g h f_t."""
    for i in range(k2.shape[0]):
        k2[i] = f1[i] - 2.0 * k1[i] - gh * ft[i]
    sparse_solve(w, plan, k2, scratch)


@njit(cache=True, inline="always")
def ros2_update(y, h, k1, k2):
    """y += h (3/2 k1 + 1/2 k2)."""
    for i in range(y.shape[0]):
        y[i] += h * (1.5 * k1[i] + 0.5 * k2[i])
