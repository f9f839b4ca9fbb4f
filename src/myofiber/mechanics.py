"""Quasi-static mechanics of the quarter sarcomere (docs/model/mechanics.md, docs/model/reference-set.md).

Geometry
--------
Thick filament: nodes m = 0 .. n_thick-1 at Y_m = m*lm, elements k_thick.
Node 0 (M-line end) is fixed (`k_anchor = inf`, paper) or tied to ground by
a spring k_anchor (reference).  Motor i sits on node `motor_node[i]`
(paper: 1..76; reference with `motor_on_anchor`: 0..76).
Thin filament: nodes (= binding sites) j = 0 .. N_sites-1 at X_j = j*la,
elements k_thin; the load acts on node N_sites-1 in +x.
An attached motor i on site j is a spring q with extension
    x_i = (X_j + u_j) - (Y_m + w_m) + d_i,   f_i = q x_i.

Solver
------
K is the stiffness of two chains coupled by the motor springs.  A chain
node that carries no motor and no boundary condition carries no external
force, so between two "active" nodes the chain is a series spring
(k / number of elements) and the displacement is linear in the node index;
beyond the last active node towards a free end the chain is force free and
follows it rigidly.  Eliminating those nodes (exact static condensation)
leaves one unknown per attached motor end plus the anchor / loaded node.
The unknowns are numbered by position along the filaments (thick and thin
nodes interleaved), which makes the reduced K banded with a small band (a
motor spans |u| <= bind_cutoff_U la plus its strain); it is factorised by a
banded Cholesky restricted to each row's envelope (`env_cholesky`; the
same operations as the full-band `band_cholesky`, minus products with exact
zeros, so the same bits).  Any node's displacement then follows by the
linear interpolation between the active nodes bracketing it (`disp_thin`,
`disp_thick`, on demand; the bracket by binary search).  `dense_system`
assembles the full K U = F over every node, for the tests only.

Superposition: F = F_pre + val F_bc.  F_pre holds the motors' pre-strain
terms (rest offsets and swings d); F_bc is the unit boundary action: a unit
load on the loaded node under force control (val = T), a unit displacement
of the held loaded node under length control (val = x_hold).  A swing only
needs a new F_pre solve (of a two-entry right-hand side, with the
recombination in the same pass: `mech_swing_combine`), a load
change only a recombination; the factor is rebuilt only when the set of
attached motors changes, and then only from the first row of K that changed
(the rows before keep their factor: the same bits as a full factorisation).

Storage: the reduced system lives in two flat 2-D arrays (`mi` int64,
`mf` float64; rows named below) plus the band.  Numba kernels take these
arrays rather than a tuple of many arrays: extracting arrays from a tuple
inside a hot loop costs reference counting on every access.  The kernels
here neither allocate nor return arrays and are compiled with
`_nrt=False`: a call with array arguments then costs no reference
counting (with the NRT it cost ~14 ns per call with one array, measured
in mech_build's band-width loop).

Units: pN, nm.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np
from .jit import njit

from .layout import geometry  # noqa: F401 (the filaments' motor nodes, here too)

__all__ = [
    "MechWork", "make_mech_work", "geometry", "mech_build", "mech_solve_pre",
    "mech_swing_combine", "mech_combine",
    "disp_thin", "disp_thick", "attached_force", "mech_fill", "motor_force",
    "n_dof", "bandwidth", "dense_system", "equilibrium_dense",
]

# rows of mi (int64)
FST = 0      # per DOF: first column of its row's envelope in K (and in the factor L)
LST = 1      # per DOF: last row of its column's envelope in L
ATN = 2      # active thin node indices, increasing (the loaded node last)
ATH = 3      # active thick node indices, increasing (node 0 first)
DTN = 4      # DOF of each active thin node (-1: fixed)
DTH = 5      # DOF of each active thick node (-1: fixed)
POS_TN = 6   # per motor: index into ATN of its site (-1: detached)
POS_TH = 7   # per motor: index into ATH of its node
CNT = 8      # [n_dof, bandwidth, n_ath, n_atn, ok, n_sites, n_thick, n_attached,
             #  then the slots SW .. KEPT below]
AIDX = 9     # the attached motors' indices, increasing (n_attached of them)
ATM = 10     # scratch: the motor on each attached site of ATN (the loaded node: -1)
SIG = 11     # per DOF: what its row of K depends on (mech_build), the last build's
N_MI = 12
# slots of mi[CNT] kept from one build to the next (the factor's reuse,
# mech_build; it also reads the last build's n_dof and ok, slots 0 and 4)
SW = 8       # the band's storage half-width: >= the bandwidth, never shrinks
KEPT = 9     # the factor rows the last build kept (a diagnostic)
# rows of mf (float64)
Z = 0        # z_pre + val z_bc
ZPRE = 1
ZBC = 2
RHS = 3
KEY_TH = 4   # scratch: positions of the active thick nodes
KEY_TN = 5   # scratch: positions of the active thin nodes / attached sites
VAL = 6      # mf[VAL, 0] = val
N_MF = 7

MechWork = namedtuple("MechWork", ["mi", "mf", "band"])


def make_mech_work(nm: int, n_sites: int, n_thick: int) -> MechWork:
    """Preallocate the reduced-system storage (worst case: every motor attached)."""
    n_dof_max = 2 * nm + 2
    width = max(n_sites, n_thick, n_dof_max, KEPT + 1)
    mi = np.zeros((N_MI, width), np.int64)
    mi[CNT, 5] = n_sites
    mi[CNT, 6] = n_thick
    return MechWork(mi=mi, mf=np.zeros((N_MF, width)), band=np.zeros(n_dof_max * n_dof_max))


def n_dof(mw) -> int:
    return int(mw.mi[CNT, 0])


def bandwidth(mw) -> int:
    return int(mw.mi[CNT, 1])


def storage_width(mw) -> int:
    """The half-width of the band's row layout (>= bandwidth)."""
    return int(mw.mi[CNT, SW])


# ---- banded Cholesky --------------------------------------------------------
@njit(cache=True, _nrt=False)
def band_cholesky(band, n, bw):
    """In-place banded Cholesky A = L L^T (row i holds A[i, i-bw..i]); the
    diagonal keeps 1 / L_ii (the solves multiply instead of dividing).
    Returns False on a non-positive pivot (singular: no equilibrium)."""
    w = bw + 1
    for i in range(n):
        j0 = i - bw if i > bw else 0
        ri = i * w + bw - i  # band[ri + j] is entry (i, j)
        for j in range(j0, i + 1):
            s = band[ri + j]
            rj = j * w + bw - j
            k0 = j - bw if j - bw > j0 else j0
            for k in range(k0, j):
                s -= band[ri + k] * band[rj + k]
            if j < i:
                band[ri + j] = s * band[rj + j]
            else:
                if not s > 0.0:
                    return False
                band[ri + i] = 1.0 / np.sqrt(s)
    return True


@njit(cache=True, _nrt=False)
def band_solve(band, n, bw, b, x):
    """Solve L L^T x = b with the banded factor (x may alias b).  The forward
    pass starts at b's first non-zero entry (a swing or a unit load touches
    one or two entries)."""
    w = bw + 1
    i0 = 0
    while i0 < n and b[i0] == 0.0:
        x[i0] = 0.0
        i0 += 1
    for i in range(i0, n):
        ri = i * w + bw - i
        s = b[i]
        k0 = i - bw if i - bw > i0 else i0
        for k in range(k0, i):
            s -= band[ri + k] * x[k]
        x[i] = s * band[ri + i]
    for i in range(n - 1, -1, -1):
        s = x[i]
        k1 = i + bw + 1 if i + bw + 1 < n else n
        for k in range(i + 1, k1):
            s -= band[k * w + bw - k + i] * x[k]
        x[i] = s * band[i * w + bw]


# Envelope (profile) versions: row i of K has its first non-zero at column
# mi[FST, i] (its chain neighbour or motor partner of lower DOF, often well
# inside the band), and the factor keeps that profile (no fill-in before a
# row's first non-zero).  They do the same floating-point operations as
# band_cholesky / band_solve in the same order, minus the products with
# entries that are exactly zero, so the results are the same bit for bit.
@njit(cache=True, _nrt=False)
def env_cholesky(band, n, bw, mi, r0):
    """band_cholesky restricted to the rows' envelopes (mi[FST]), from row
    r0 on: rows before it must already hold their factor (row i of L
    depends only on rows 0..i of A)."""
    w = bw + 1
    for i in range(r0, n):
        fi = mi[FST, i]
        ri = i * w + bw - i
        for j in range(fi, i + 1):
            s = band[ri + j]
            rj = j * w + bw - j
            fj = mi[FST, j]
            k0 = fj if fj > fi else fi
            for k in range(k0, j):
                s -= band[ri + k] * band[rj + k]
            if j < i:
                band[ri + j] = s * band[rj + j]
            else:
                if not s > 0.0:
                    return False
                band[ri + i] = 1.0 / np.sqrt(s)
    return True


@njit(cache=True, inline="always")
def _env_forward(band, n, bw, mi, x):
    """Forward pass L y = b in place, from b's first non-zero entry."""
    w = bw + 1
    i0 = 0
    while i0 < n and x[i0] == 0.0:
        x[i0] = 0.0
        i0 += 1
    for i in range(i0, n):
        ri = i * w + bw - i
        s = x[i]
        f = mi[FST, i]
        k0 = f if f > i0 else i0
        for k in range(k0, i):
            s -= band[ri + k] * x[k]
        x[i] = s * band[ri + i]


@njit(cache=True, _nrt=False)
def env_solve(band, n, bw, mi, x):
    """band_solve in place (x holds b on entry) over the envelopes."""
    _env_forward(band, n, bw, mi, x)
    w = bw + 1
    for i in range(n - 1, -1, -1):
        s = x[i]
        for k in range(i + 1, mi[LST, i] + 1):
            s -= band[k * w + bw - k + i] * x[k]
        x[i] = s * band[i * w + bw]


@njit(cache=True, _nrt=False)
def env_solve2(band, n, bw, mi, x, y):
    """env_solve of two right-hand sides at once (the same operations on
    each; the two back passes interleaved)."""
    _env_forward(band, n, bw, mi, x)
    _env_forward(band, n, bw, mi, y)
    w = bw + 1
    for i in range(n - 1, -1, -1):
        s = x[i]
        t = y[i]
        for k in range(i + 1, mi[LST, i] + 1):
            lki = band[k * w + bw - k + i]
            s -= lki * x[k]
            t -= lki * y[k]
        r = band[i * w + bw]
        x[i] = s * r
        y[i] = t * r


# ---- reduced system ---------------------------------------------------------
@njit(cache=True, _nrt=False)
def mech_build(p, force_ctl, motor_node, site, d, shift, mi, mf, band):
    """Rebuild the reduced system for the current attachments, factorise it
    and solve for z_bc and z_pre (then call mech_combine).  `shift` (the
    thin filament's current sliding, e.g. the loaded node's displacement)
    only sets the numbering: thick node m at m lm, thin node j at
    j la + shift.  Returns False if K is singular (force control with no
    motor attached: no equilibrium, docs/model/mechanics.md)."""
    nm = motor_node.shape[0]
    ns = mi[CNT, 5]
    n_thick = mi[CNT, 6]
    nc = n_thick + ns + 1  # node codes (the signatures below): thick m -> m, thin j -> n_thick + j; nc - 1: none
    anchored = np.isfinite(p.k_anchor)
    # active thick nodes: node 0 always (fixed or grounded), then motor nodes;
    # mi[LST] holds the code of each one's motor's site (scratch, until LST's own use)
    nth = 1
    mi[ATH, 0] = 0
    mi[LST, 0] = nc - 1
    n_att = 0
    for i in range(nm):
        mi[POS_TH, i] = -1
        mi[POS_TN, i] = -1
        if site[i] >= 0:
            mi[AIDX, n_att] = i
            m = motor_node[i]
            if m == 0:
                mi[POS_TH, i] = 0
                mi[LST, 0] = n_thick + site[i]
            else:
                mi[ATH, nth] = m
                mi[POS_TH, i] = nth
                mi[LST, nth] = n_thick + site[i]
                nth += 1
            # insertion sort of the (few) attached sites into ATN, their motors along (ATM)
            s = site[i]
            k = n_att
            while k > 0 and mi[ATN, k - 1] > s:
                mi[ATN, k] = mi[ATN, k - 1]
                mi[ATM, k] = mi[ATM, k - 1]
                k -= 1
            mi[ATN, k] = s
            mi[ATM, k] = i
            n_att += 1
    ntn = n_att
    mi[CNT, 7] = n_att
    if ntn == 0 or mi[ATN, ntn - 1] != ns - 1:
        mi[ATN, ntn] = ns - 1
        mi[ATM, ntn] = -1
        ntn += 1
    for k in range(n_att):
        mi[POS_TN, mi[ATM, k]] = k
    # DOF numbering: merge of the two position-sorted lists.
    # Row i of the factor depends only on rows 0..i of K, so the rows before
    # the first row of K that differs from the last build's keep their
    # factor: the same bits as a factorisation from row 0, for about half
    # its cost at a binding or a detachment (K changes from that motor's
    # neighbours on).  When the DOFs before it are the same nodes, a row of
    # K is the same if its node, the next active node along its filament
    # (the element's length) and its motor's other end are the same: the
    # row's signature, kept per DOF in mi[SIG]; r0 is the first DOF whose
    # signature changed.  (So one work array serves one parameter record
    # and one motor layout, as in the engine's runs.)
    nd_old = mi[CNT, 0]  # the last build's
    r0 = -1
    a = 0
    b = 0
    nd = 0
    while a < nth or b < ntn:
        take_th = b >= ntn or (a < nth and mi[ATH, a] * p.lm <= mi[ATN, b] * p.la + shift)
        if take_th:
            if a == 0 and not anchored:
                mi[DTH, a] = -1
                a += 1
                continue
            mi[DTH, a] = nd
            nxt = mi[ATH, a + 1] if a + 1 < nth else nc - 1
            sg = (mi[ATH, a] * nc + nxt) * nc + mi[LST, a]
            a += 1
        else:
            if b == ntn - 1 and not force_ctl:
                mi[DTN, b] = -1
                b += 1
                continue
            mi[DTN, b] = nd
            nxt = n_thick + mi[ATN, b + 1] if b + 1 < ntn else nc - 1
            other = motor_node[mi[ATM, b]] if mi[ATM, b] >= 0 else nc - 1
            sg = ((n_thick + mi[ATN, b]) * nc + nxt) * nc + other
            b += 1
        if r0 < 0 and (nd >= nd_old or sg != mi[SIG, nd]):
            r0 = nd
        mi[SIG, nd] = sg
        nd += 1
    if r0 < 0:  # every row the same (the last build had as many or more)
        r0 = nd
    # bandwidth over every spring of the reduced system (chain elements of
    # the thick, then the thin filament, then the motors), and each row's
    # envelope (first column of a non-zero entry).  Written out, without
    # helpers: every array passed to a Numba function costs reference counting.
    for k in range(nd):
        mi[FST, k] = k
    bw = 0
    n1 = nth - 1
    n2 = n1 + ntn - 1
    for e in range(n2 + n_att):
        if e < n1:
            da, db = mi[DTH, e], mi[DTH, e + 1]
        elif e < n2:
            da, db = mi[DTN, e - n1], mi[DTN, e - n1 + 1]
        else:
            i = mi[AIDX, e - n2]
            da, db = mi[DTN, mi[POS_TN, i]], mi[DTH, mi[POS_TH, i]]
        if da >= 0 and db >= 0:
            if abs(da - db) > bw:
                bw = abs(da - db)
            if da < db:
                if da < mi[FST, db]:
                    mi[FST, db] = da
            elif db < mi[FST, da]:
                mi[FST, da] = db
    sw = mi[CNT, SW]  # the rows' layout in the band, kept while it is wide enough
    if bw > sw:
        sw = bw
        mi[CNT, SW] = sw
        r0 = 0
    elif mi[CNT, 4] != 1:  # the last build has no factor
        r0 = 0
    # each column's envelope in L: the last row whose envelope reaches it,
    # LST[j] = max(j, max{k : FST[k] <= j}) (a running maximum)
    for k in range(nd):
        mi[LST, k] = k
    for k in range(nd):
        f = mi[FST, k]
        if k > mi[LST, f]:
            mi[LST, f] = k
    top = 0
    for k in range(nd):
        if mi[LST, k] > top:
            top = mi[LST, k]
        mi[LST, k] = top
    wd = sw + 1
    for k in range(r0 * wd, nd * wd):
        band[k] = 0.0
    for k in range(nd):
        mf[RHS, k] = 0.0
    # assemble K's rows from r0 on, and F_bc (band[_bi(..)] += v: A[a, b] += v,
    # lower triangle: row max(a, b))
    if anchored and mi[DTH, 0] >= r0:
        band[_bi(wd, sw, mi[DTH, 0], mi[DTH, 0])] += p.k_anchor
    # chain elements between nodes a (DOF da) and b (DOF db), extension
    # x_b - x_a; a fixed node (DOF -1) is at 0 in F_pre, and the held loaded
    # node (length control) has the unit displacement vb of F_bc
    for e in range(n2):
        if e < n1:
            da, db = mi[DTH, e], mi[DTH, e + 1]
        else:
            k = e - n1 + 1
            da, db = mi[DTN, k - 1], mi[DTN, k]
        if db >= 0 and da < r0 and db < r0:
            continue  # both its rows kept (a held end, db < 0, has its F_bc term below)
        if e < n1:
            kk = p.k_thick / (mi[ATH, e + 1] - mi[ATH, e])
            vb = 0.0
        else:
            kk = p.k_thin / (mi[ATN, k] - mi[ATN, k - 1])
            vb = 1.0 if (k == ntn - 1 and not force_ctl) else 0.0
        if da >= 0:
            if da >= r0:
                band[_bi(wd, sw, da, da)] += kk
            if db >= 0:  # its row, max(da, db), is >= r0 (else skipped above)
                band[_bi(wd, sw, da, db)] += -kk
            else:
                mf[RHS, da] += kk * vb
        if db >= r0:
            band[_bi(wd, sw, db, db)] += kk
    for a in range(n_att):
        i = mi[AIDX, a]
        # thin end A = site, thick end B = motor node, extension xA - xB + c
        ia = mi[DTN, mi[POS_TN, i]]
        ib = mi[DTH, mi[POS_TH, i]]
        if ia >= 0 and ia < r0 and ib < r0:
            continue  # both its rows kept (a held thin end, ia < 0, has its F_bc term below)
        va = 1.0 if (mi[POS_TN, i] == ntn - 1 and not force_ctl) else 0.0
        if ia >= 0:
            if ia >= r0:
                band[_bi(wd, sw, ia, ia)] += p.q
            if ib >= 0:  # its row, max(ia, ib), is >= r0 (else skipped above)
                band[_bi(wd, sw, ia, ib)] += -p.q
        if ib >= 0:
            if ib >= r0:
                band[_bi(wd, sw, ib, ib)] += p.q
            if ia < 0:
                mf[RHS, ib] += p.q * va
    if force_ctl:
        mf[RHS, mi[DTN, ntn - 1]] += 1.0
    mi[CNT, 0] = nd
    mi[CNT, 1] = bw
    mi[CNT, 2] = nth
    mi[CNT, 3] = ntn
    ok = env_cholesky(band, nd, sw, mi, r0)
    if force_ctl and n_att == 0:
        ok = False
    mi[CNT, KEPT] = r0
    mi[CNT, 4] = 1 if ok else 0
    if not ok:
        return False
    _pre_rhs(p, motor_node, site, d, mi, mf, ZPRE)
    for k in range(nd):  # z_bc and z_pre in one pair of passes, in place
        mf[ZBC, k] = mf[RHS, k]
    env_solve2(band, nd, sw, mi, mf[ZBC], mf[ZPRE])
    return True


@njit(cache=True, inline="always")
def _bi(w, bw, a, b):
    """Index of A[a, b] (symmetric, lower triangle) in band storage."""
    if a < b:
        a, b = b, a
    return a * w + (b - a + bw)


@njit(cache=True, inline="always")
def _pre_rhs(p, motor_node, site, d, mi, mf, row):
    """The motors' pre-strain right-hand side into mf[row]."""
    nd = mi[CNT, 0]
    for k in range(nd):
        mf[row, k] = 0.0
    q = p.q
    for a in range(mi[CNT, 7]):  # the attached motors only: O(n_attached)
        i = mi[AIDX, a]
        c = site[i] * p.la - motor_node[i] * p.lm + d[i]  # extension at zero displacement
        ia = mi[DTN, mi[POS_TN, i]]
        ib = mi[DTH, mi[POS_TH, i]]
        # dE/dxA = q (xA - xB + c), dE/dxB = -q (...): q c moves to the RHS
        if ia >= 0:
            mf[row, ia] -= q * c
        if ib >= 0:
            mf[row, ib] += q * c


@njit(cache=True, _nrt=False)
def mech_solve_pre(p, motor_node, site, d, mi, mf, band):
    """Right-hand side of the motors' pre-strains and its solve (a swing
    only changes this; the factor is reused)."""
    _pre_rhs(p, motor_node, site, d, mi, mf, ZPRE)
    env_solve(band, mi[CNT, 0], mi[CNT, SW], mi, mf[ZPRE])


@njit(cache=True, _nrt=False)
def mech_swing_combine(p, i, dd, val, mi, mf, band):
    """Motor i's swing memory grew by dd: its pre-strain term changes at its
    two DOFs only, so z_pre changes by the solve of that two-entry vector
    (linearity; the factor is reused), and z = z_pre + val z_bc follows in
    the same pass (env_solve's operations, each z entry combined as soon as
    its back substitution is done)."""
    nd = mi[CNT, 0]
    bw = mi[CNT, SW]  # the storage half-width
    w = bw + 1
    ia = mi[DTN, mi[POS_TN, i]]
    ib = mi[DTH, mi[POS_TH, i]]
    va = -p.q * dd
    vb = p.q * dd
    # the right-hand side's first non-zero entry (both are non-zero: dd != 0);
    # the entries before it are zero and stay zero in the forward pass
    i0 = nd
    if ia >= 0:
        i0 = ia
    if ib >= 0 and ib < i0:
        i0 = ib
    for r in range(i0):
        mf[RHS, r] = 0.0
    # forward pass from there (as _env_forward)
    for r in range(i0, nd):
        ri = r * w + bw - r
        s = va if r == ia else (vb if r == ib else 0.0)
        f = mi[FST, r]
        k0 = f if f > i0 else i0
        for k in range(k0, r):
            s -= band[ri + k] * mf[RHS, k]
        mf[RHS, r] = s * band[ri + r]
    # back pass (as env_solve), then z_pre and z of that entry
    mf[VAL, 0] = val
    for r in range(nd - 1, -1, -1):
        s = mf[RHS, r]
        for k in range(r + 1, mi[LST, r] + 1):
            s -= band[k * w + bw - k + r] * mf[RHS, k]
        x = s * band[r * w + bw]
        mf[RHS, r] = x
        zp = mf[ZPRE, r] + x
        mf[ZPRE, r] = zp
        mf[Z, r] = zp + val * mf[ZBC, r]


@njit(cache=True, _nrt=False)
def mech_combine(val, mi, mf):
    """z = z_pre + val z_bc (val: load T under force control, held
    displacement under length control)."""
    mf[VAL, 0] = val
    for k in range(mi[CNT, 0]):
        mf[Z, k] = mf[ZPRE, k] + val * mf[ZBC, k]


@njit(cache=True, _nrt=False)
def _val_tn(k, mi, mf):
    dof = mi[DTN, k]
    return mf[Z, dof] if dof >= 0 else mf[VAL, 0]  # fixed: the held loaded node


@njit(cache=True, _nrt=False)
def _val_th(k, mi, mf):
    dof = mi[DTH, k]
    return mf[Z, dof] if dof >= 0 else 0.0  # fixed: the paper's M-line node


@njit(cache=True, _nrt=False)
def disp_thin(j, mi, mf):
    """Displacement u_j of thin node j: linear between the active nodes
    bracketing it, constant before the first (force-free end).  The bracket
    (first active node k with ATN[k] >= j) by binary search."""
    n = mi[CNT, 3]
    if mi[ATN, n - 1] == j:
        k = n - 1  # the loaded node
    else:
        lo, hi = 0, n - 1
        while lo < hi:
            mid = (lo + hi) >> 1
            if mi[ATN, mid] < j:
                lo = mid + 1
            else:
                hi = mid
        k = lo
    vk = _val_tn(k, mi, mf)
    if k == 0:
        return vk
    a = mi[ATN, k - 1]
    b = mi[ATN, k]
    va = _val_tn(k - 1, mi, mf)
    return va + (j - a) / (b - a) * (vk - va)


@njit(cache=True, _nrt=False)
def disp_thick(m, mi, mf):
    """Displacement w_m of thick node m (constant beyond the last active
    node, the force-free end); bracket by binary search, values as in _val_th."""
    nth = mi[CNT, 2]
    if mi[ATH, nth - 1] < m:
        return _val_th(nth - 1, mi, mf)
    lo, hi = 0, nth - 1
    while lo < hi:
        mid = (lo + hi) >> 1
        if mi[ATH, mid] < m:
            lo = mid + 1
        else:
            hi = mid
    k = lo
    vk = _val_th(k, mi, mf)
    if k == 0:
        return vk
    a = mi[ATH, k - 1]
    b = mi[ATH, k]
    va = _val_th(k - 1, mi, mf)
    return va + (m - a) / (b - a) * (vk - va)


@njit(cache=True, _nrt=False)
def attached_force(p, i, m, j, d, mi, mf):
    """Force of attached motor i (node m, site j, swing d), docs/model/mechanics.md."""
    ua = _val_tn(mi[POS_TN, i], mi, mf)
    wb = _val_th(mi[POS_TH, i], mi, mf)
    return p.q * (j * p.la + ua - m * p.lm - wb + d)


@njit(cache=True, _nrt=False)
def mech_fill(p, val, mi, mf, u, w):
    """Full displacement fields u (thin), w (thick) at val."""
    mech_combine(val, mi, mf)
    for j in range(u.shape[0]):
        u[j] = disp_thin(j, mi, mf)
    for m in range(w.shape[0]):
        w[m] = disp_thick(m, mi, mf)


@njit(cache=True, _nrt=False)
def motor_force(p, m, j, d, u, w):
    """f = q ((X_j + u_j) - (Y_m + w_m) + d) from full fields, docs/model/mechanics.md."""
    return p.q * (j * p.la + u[j] - m * p.lm - w[m] + d)


def dense_system(ps_or_rec, force_ctl, site, d, val):
    """Full K U = F over every node (thick nodes first, then thin), with the
    fixed nodes eliminated.  Returns (K, F, free_thick, free_thin) where
    free_* are the node indices of the unknowns.  `val`: load (force
    control) or held displacement of the loaded node (length control)."""
    p = ps_or_rec
    n_thick, motor_node = geometry(p)
    ns = int(round(float(p["N_sites"])))
    anchored = np.isfinite(float(p["k_anchor"]))
    n = n_thick + ns
    K = np.zeros((n, n))
    F = np.zeros(n)
    kt, ka, q = float(p["k_thick"]), float(p["k_thin"]), float(p["q"])
    for m in range(1, n_thick):
        a, b = m - 1, m
        K[a, a] += kt; K[b, b] += kt; K[a, b] -= kt; K[b, a] -= kt
    for j in range(1, ns):
        a, b = n_thick + j - 1, n_thick + j
        K[a, a] += ka; K[b, b] += ka; K[a, b] -= ka; K[b, a] -= ka
    if anchored:
        K[0, 0] += float(p["k_anchor"])
    for i, s in enumerate(site):
        if s < 0:
            continue
        A, B = n_thick + s, motor_node[i]
        c = s * float(p["la"]) - motor_node[i] * float(p["lm"]) + d[i]
        K[A, A] += q; K[B, B] += q; K[A, B] -= q; K[B, A] -= q
        F[A] -= q * c
        F[B] += q * c
    load = n_thick + ns - 1
    fixed = {} if anchored else {0: 0.0}
    if force_ctl:
        F[load] += val
    else:
        fixed[load] = val
    free = [k for k in range(n) if k not in fixed]
    fix = list(fixed)
    xf = np.array([fixed[k] for k in fix])
    Kff = K[np.ix_(free, free)]
    Ff = F[free] - (K[np.ix_(free, fix)] @ xf if fix else 0.0)
    free = np.array(free)
    return Kff, Ff, free, fixed, n_thick, ns


def equilibrium_dense(ps_or_rec, force_ctl, site, d, val):
    """(u, w) by numpy.linalg.solve of the full system (tests only)."""
    K, F, free, fixed, n_thick, ns = dense_system(ps_or_rec, force_ctl, site, d, val)
    x = np.zeros(n_thick + ns)
    x[free] = np.linalg.solve(K, F)
    for k, v in fixed.items():
        x[k] = v
    return x[n_thick:], x[:n_thick]
