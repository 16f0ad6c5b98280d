"""Compiled two-bone step of the IK's analytic start (numba).

Not imported by ``import kinematics``: :func:`kinematics.kernels.ik_module` loads it the first
time a single-target Jacobian solve starts analytically. :func:`two_bone_seed` is the
law-of-cosines solve of :func:`kinematics.ik.analytic.two_bone_core` for the analytic start's
case (the current bending plane kept, no softening, root axes along signed coordinate axes,
finite limits) on plain arrays: the same operations in the same order, so the two agree to
round-off (``tests/kinematics/test_ik_seed.py`` holds them equal). Where the closed form does not
apply (a degenerate frame, gimbal lock) it returns a status and the caller takes the Python core,
which handles those cases.

The scalar Python core costs about 70-360 us a call (numpy's per-call overhead on ~150 scalar
operations); this kernel a few microseconds: it was a third of a single-target ``reach``.

Layout of a limb (:func:`kinematics.ik.seed` packs it once per compiled model):

``LI`` (int64): ``[ext(root's parent) or -1, ext(root), ext(effector joint), hinge DOF,
root DOF 0, 1, 2, axis code 0, 1, 2, n root-before, n hinge-before, then (DOF, is_translation)
pairs of the root's DOFs before its first rotation DOF, then those of the hinge's joint before
the hinge]``.

``LF`` (float64): ``[root rest rotation (9, rows), root offset (3), hinge joint's rest
rotation (9), its offset (3), hinge axis (3), hinge lower, hinge upper, root lower (3), root
upper (3), axis signs (3), then the before-DOF axes (3 each, root's first)]``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

_TWO_PI = 2.0 * math.pi

# status codes of two_bone_seed
DONE = 1  #: placed: ``out`` holds the hinge angle and the root's three angles
THERE = 2  #: the effector is already within tolerance of the target: nothing to do
FALLBACK = 0  #: a case the kernel leaves to the Python core (degenerate frame, gimbal lock)

_LI_HEAD = 12
_LF_HEAD = 42


@njit(cache=True, nogil=True)
def _rot(ax, ay, az, ang, M):
    c, s = math.cos(ang), math.sin(ang)
    C = 1.0 - c
    M[0, 0], M[0, 1], M[0, 2] = c + ax * ax * C, ax * ay * C - az * s, ax * az * C + ay * s
    M[1, 0], M[1, 1], M[1, 2] = ay * ax * C + az * s, c + ay * ay * C, ay * az * C - ax * s
    M[2, 0], M[2, 1], M[2, 2] = az * ax * C - ay * s, az * ay * C + ax * s, c + az * az * C


@njit(cache=True, nogil=True)
def _mm(A, B, out):
    for i in range(3):
        for j in range(3):
            out[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]


@njit(cache=True, nogil=True)
def _frame(WR, WP, pe, LF, f0, LI, b0, nb, a0, pose, R, t):
    """World rotation R and origin t of a joint's frame right before one of its DOFs (the
    kernel twin of ``analytic._frame_before``); returns the index of the next before-axis."""
    rest = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            rest[i, j] = LF[f0 + 3 * i + j]
    if pe >= 0:
        _mm(WR[pe], rest, R)
        for i in range(3):
            t[i] = (WR[pe, i, 0] * LF[f0 + 9] + WR[pe, i, 1] * LF[f0 + 10] + WR[pe, i, 2] * LF[f0 + 11]) + WP[pe, i]
    else:
        R[:, :] = rest
        for i in range(3):
            t[i] = LF[f0 + 9 + i]
    M = np.empty((3, 3))
    T = np.empty((3, 3))
    for b in range(nb):
        d, is_t = LI[b0 + 2 * b], LI[b0 + 2 * b + 1]
        ax, ay, az = LF[a0], LF[a0 + 1], LF[a0 + 2]
        a0 += 3
        v = pose[d]
        if is_t:
            for i in range(3):
                t[i] = t[i] + (R[i, 0] * ax + R[i, 1] * ay + R[i, 2] * az) * v
        else:
            _rot(ax, ay, az, v, M)
            _mm(R, M, T)
            R[:, :] = T
    return a0


@njit(cache=True, nogil=True)
def _round12(x):
    # the Python core's round(x, 12) tie-break key (to 1e-12: only near-ties can differ)
    return np.round(x, 12)


@njit(cache=True, nogil=True)
def two_bone_seed(WR, WP, pose, LI, LF, ep, target, tol, out):
    """Place one limb's effector point ``ep`` (on the effector joint) on ``target``.

    Parameters
    ----------
    WR, WP : ndarray, shape (n, 3, 3) / (n, 3)
        World rotations / origins by ext index (:meth:`KinematicModel.fk_one`).
    pose : ndarray, shape (D,)
        The full start pose (the root's and hinge's current values, the before-DOFs).
    LI, LF : ndarray
        The packed limb (module docstring).
    ep, target : ndarray, shape (3,)
        Effector point (joint frame) and world target, metres.
    tol : float
        The task's tolerance: an effector already this close returns :data:`THERE`.
    out : ndarray, shape (4,)
        Written on :data:`DONE`: hinge angle, the root's three angles (clamped to the limits).

    Returns
    -------
    int
        :data:`DONE`, :data:`THERE` or :data:`FALLBACK`.
    """
    pr, r, ej, h = LI[0], LI[1], LI[2], LI[3]
    nbr, nbm = LI[10], LI[11]
    # effector and the distance to the target
    E = np.empty(3)
    for i in range(3):
        E[i] = (WR[ej, i, 0] * ep[0] + WR[ej, i, 1] * ep[1] + WR[ej, i, 2] * ep[2]) + WP[ej, i]
    dx, dy, dz = target[0] - E[0], target[1] - E[1], target[2] - E[2]
    if math.sqrt(dx * dx + dy * dy + dz * dz) <= tol:
        return THERE
    R0 = np.empty((3, 3))
    S = np.empty(3)
    HR = np.empty((3, 3))
    Hp = np.empty(3)
    a0 = _frame(WR, WP, pr, LF, 0, LI, _LI_HEAD, nbr, _LF_HEAD, pose, R0, S)
    _frame(WR, WP, r, LF, 12, LI, _LI_HEAD + 2 * nbr, nbm, a0, pose, HR, Hp)
    Wr = WR[r]
    ax, ay, az = LF[24], LF[25], LF[26]
    q_h = pose[h]
    # w0 = Rot(a, -q_h) HR^T (E - Hp)
    v = np.empty(3)
    for i in range(3):
        v[i] = HR[0, i] * (E[0] - Hp[0]) + HR[1, i] * (E[1] - Hp[1]) + HR[2, i] * (E[2] - Hp[2])
    M = np.empty((3, 3))
    _rot(ax, ay, az, -q_h, M)
    w0 = np.empty(3)
    u = np.empty(3)
    for i in range(3):
        w0[i] = M[i, 0] * v[0] + M[i, 1] * v[1] + M[i, 2] * v[2]
        u[i] = Wr[0, i] * (Hp[0] - S[0]) + Wr[1, i] * (Hp[1] - S[1]) + Wr[2, i] * (Hp[2] - S[2])
    R_rH = np.empty((3, 3))  # Wr^T HR
    for i in range(3):
        for j in range(3):
            R_rH[i, j] = Wr[0, i] * HR[0, j] + Wr[1, i] * HR[1, j] + Wr[2, i] * HR[2, j]
    ut = np.empty(3)
    for i in range(3):
        ut[i] = R_rH[0, i] * u[0] + R_rH[1, i] * u[1] + R_rH[2, i] * u[2]
    aw = ax * w0[0] + ay * w0[1] + az * w0[2]
    wp0, wp1, wp2 = ax * aw, ay * aw, az * aw
    A = ut[0] * wp0 + ut[1] * wp1 + ut[2] * wp2
    B = ut[0] * (w0[0] - wp0) + ut[1] * (w0[1] - wp1) + ut[2] * (w0[2] - wp2)
    cx = ay * w0[2] - az * w0[1]
    cy = az * w0[0] - ax * w0[2]
    cz = ax * w0[1] - ay * w0[0]
    C = ut[0] * cx + ut[1] * cy + ut[2] * cz
    t0, t1, t2 = target[0] - S[0], target[1] - S[1], target[2] - S[2]
    dist_t = math.sqrt(t0 * t0 + t1 * t1 + t2 * t2)
    n_u = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    n_w = w0[0] * w0[0] + w0[1] * w0[1] + w0[2] * w0[2]
    rho = math.hypot(B, C)
    d_max = math.sqrt(max(n_u + n_w + 2 * (A + rho), 0.0))
    d_min = math.sqrt(max(n_u + n_w + 2 * (A - rho), 0.0))
    d = min(max(dist_t, d_min), d_max)
    K = (d * d - n_u - n_w) / 2.0 - A
    phi = math.atan2(C, B)
    c = min(max(K / rho, -1.0), 1.0) if rho > 1e-15 else 1.0
    delta = math.acos(c)
    lo, hi = LF[27], LF[28]
    # the in-limit hinge angle nearest the current one (lexicographic: violation, distance, value)
    bv, bd, bx = np.inf, np.inf, np.inf
    for s in range(2):
        th = phi + delta if s == 0 else phi - delta
        for k in range(-1, 2):
            x = th + _TWO_PI * k
            vv = _round12(max(lo - x, 0.0) + max(x - hi, 0.0))
            dd = abs(x - q_h)
            if vv < bv or (vv == bv and (dd < bd or (dd == bd and x < bx))):
                bv, bd, bx = vv, dd, x
    theta = min(max(bx, lo), hi)
    # e_vec = u + R_rH Rot(a, theta) w0
    _rot(ax, ay, az, theta, M)
    for i in range(3):
        v[i] = M[i, 0] * w0[0] + M[i, 1] * w0[1] + M[i, 2] * w0[2]
    e = np.empty(3)
    for i in range(3):
        e[i] = u[i] + (R_rH[i, 0] * v[0] + R_rH[i, 1] * v[1] + R_rH[i, 2] * v[2])
    # L_cur = R0^T Wr, t_loc = R0^T t_dir, p_loc = L_cur u
    Lc = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            Lc[i, j] = R0[0, i] * Wr[0, j] + R0[1, i] * Wr[1, j] + R0[2, i] * Wr[2, j]
    tl = np.empty(3)
    pl = np.empty(3)
    for i in range(3):
        tl[i] = R0[0, i] * t0 + R0[1, i] * t1 + R0[2, i] * t2
        pl[i] = Lc[i, 0] * u[0] + Lc[i, 1] * u[1] + Lc[i, 2] * u[2]
    tn = math.sqrt(tl[0] * tl[0] + tl[1] * tl[1] + tl[2] * tl[2])
    en = math.sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
    if not (tn >= 1e-12 and en > 1e-300):
        return FALLBACK
    th_ = np.empty(3)
    eh = np.empty(3)
    for i in range(3):
        th_[i] = tl[i] / tn
        eh[i] = e[i] / en
    pt = pl[0] * th_[0] + pl[1] * th_[1] + pl[2] * th_[2]
    ue = u[0] * eh[0] + u[1] * eh[1] + u[2] * eh[2]
    pp = np.empty(3)
    nv = np.empty(3)
    for i in range(3):
        pp[i] = pl[i] - th_[i] * pt
        nv[i] = u[i] - eh[i] * ue
    pn = math.sqrt(pp[0] * pp[0] + pp[1] * pp[1] + pp[2] * pp[2])
    nn = math.sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2])
    if pn < 1e-12 or nn < 1e-12:
        return FALLBACK  # straight limb or pole on the axis: the Python core's minimal rotation
    Fd = np.empty((3, 3))  # rows: t, p, t x p
    Fe = np.empty((3, 3))  # rows: e, n, e x n
    for i in range(3):
        Fd[0, i] = th_[i]
        Fd[1, i] = pp[i] / pn
        Fe[0, i] = eh[i]
        Fe[1, i] = nv[i] / nn
    for F_ in (Fd, Fe):
        F_[2, 0] = F_[0, 1] * F_[1, 2] - F_[0, 2] * F_[1, 1]
        F_[2, 1] = F_[0, 2] * F_[1, 0] - F_[0, 0] * F_[1, 2]
        F_[2, 2] = F_[0, 0] * F_[1, 1] - F_[0, 1] * F_[1, 0]
    L = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            L[i, j] = Fd[0, i] * Fe[0, j] + Fd[1, i] * Fe[1, j] + Fd[2, i] * Fe[2, j]
    # Euler / Tait-Bryan angles of L about the root's signed coordinate axes (both solutions)
    i_, j_, k_ = LI[7], LI[8], LI[9]
    si, sj, sk = LF[35], LF[36], LF[37]
    if i_ == j_ or j_ == k_:
        return FALLBACK
    if i_ != k_:
        eps = 1.0 if ((i_ == 0 and j_ == 1) or (i_ == 1 and j_ == 2) or (i_ == 2 and j_ == 0)) else -1.0
        sb = eps * L[i_, k_]
        if abs(sb) > 1.0 - 1e-12:
            return FALLBACK
        b = math.asin(max(-1.0, min(1.0, sb)))
        a = math.atan2(-eps * L[j_, k_], L[k_, k_])
        cc = math.atan2(-eps * L[i_, j_], L[i_, i_])
        alt0, alt1, alt2 = a + math.pi, math.pi - b, cc + math.pi
    else:
        m = 3 - i_ - j_
        eps = 1.0 if ((i_ == 0 and j_ == 1) or (i_ == 1 and j_ == 2) or (i_ == 2 and j_ == 0)) else -1.0
        cb = L[i_, i_]
        if abs(cb) > 1.0 - 1e-12:
            return FALLBACK
        b = math.acos(max(-1.0, min(1.0, cb)))
        a = math.atan2(L[j_, i_], -eps * L[m, i_])
        cc = math.atan2(L[i_, j_], eps * L[i_, m])
        alt0, alt1, alt2 = a + math.pi, -b, cc + math.pi
    cand = np.empty((2, 3))
    cand[0, 0], cand[0, 1], cand[0, 2] = a * si, b * sj, cc * sk
    cand[1, 0], cand[1, 1], cand[1, 2] = alt0 * si, alt1 * sj, alt2 * sk
    # per angle the +-2 pi shift with the least violation, then nearest the current value
    # (analytic._pick_finite), then the candidate with the least total violation, then distance
    best_v, best_d = np.inf, np.inf
    pick = np.empty(3)
    best = np.empty(3)
    for ci in range(2):
        tot_v = 0.0
        tot_d = 0.0
        for ang in range(3):
            lo_a, hi_a = LF[29 + ang], LF[32 + ang]
            q0 = pose[LI[4 + ang]]
            x = (cand[ci, ang] + math.pi) % _TWO_PI - math.pi
            kv, kd, ky = np.inf, np.inf, 0.0
            for sh in range(-1, 2):
                y = x + _TWO_PI * sh
                vv = max(lo_a - y, 0.0) + max(y - hi_a, 0.0)
                if not vv > 1e-12:
                    vv = 0.0
                dd = abs(y - q0)
                if vv < kv or (vv == kv and dd < kd):
                    kv, kd, ky = vv, dd, y
            tot_v += kv
            tot_d += kd
            pick[ang] = ky
        if not tot_v > 1e-12:
            tot_v = 0.0
        if tot_v < best_v or (tot_v == best_v and tot_d < best_d):
            best_v, best_d = tot_v, tot_d
            best[:] = pick
    out[0] = theta
    for ang in range(3):
        out[1 + ang] = min(max(best[ang], LF[29 + ang]), LF[32 + ang])
    return DONE
