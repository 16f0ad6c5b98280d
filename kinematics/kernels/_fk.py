"""Compiled forward kinematics and point Jacobians: one generic kernel each, over a packed plan.

Not imported by ``import kinematics``: :mod:`kinematics.kernels` loads this module (and numba) the
first time a kernel is needed. Every function here is compiled once per machine and cached on
disk (``cache=True``); the plan is data (one float64 array, see :func:`kinematics.fk.pack_plan`),
so one compiled kernel serves every tree. ``nogil=True``: two threads evaluating two batches run
at once.

Layout: frames LAST, ``W[j, r, c, f]`` is row ``r``, column ``c`` of joint ``j``'s world
transform in frame ``f`` (``Skeleton.fk`` returns the (F, J, 4, 4) view). Two evaluation orders
share the plan and give the same numbers bit for bit (the same operations in the same order):

* :func:`_chunk`, frame by frame (one pose and batches under :data:`SOA_MIN`): the chunk's
  rotation angles gathered into one array and their cos / sin computed in ONE vectorised loop,
  then each frame walks the tree parents first with a joint's rotation and position in scalar
  locals (a rotation about a coordinate axis mixes two columns: 12 flops), writing each
  transform once. No per-loop set-up: the one-pose call is as cheap as the walk.
* :func:`_chunk_soa`, frames innermost (batches): per chunk of :data:`CHUNK_SOA` frames, per
  joint one loop over the frames for the parent's frame and one per DOF, each vectorised over
  contiguous frames; faster per pose on large batches (``bench/RESULTS.md``).

The trig is evaluated here too, branch-free so that it vectorises (libm's ``sin``/``cos`` are
scalar calls; their cost per pose is in ``bench/RESULTS.md``): Cody-Waite reduction by pi/2 in three parts (exact
products for ``|k| < 2**20``), then the Taylor series of sin (to r^17) and cos (to r^16) on
``|r| <= pi/4``, whose truncation error (< 1e-19) is far below an ulp, and the quadrant picked
by selects. Within 1-2 ulp of libm; angles beyond ``1e5`` rad take ``math.sin``/``math.cos``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types

#: frames per chunk of the frame-by-frame walk (its trig pass is vectorised over the chunk)
CHUNK = 64
#: from this many poses per call, chunks of CHUNK_SOA frames with the frames innermost
SOA_MIN = 16
CHUNK_SOA = 64

_LIM = 1.0e5  # |angle| above this: libm trig (the 3-part reduction is exact to |k| < 2**20)
_P1 = 1.5707963267341256  # pi/2 in three parts: 33 + 33 + 53 bits (k * _P1, k * _P2 exact)
_P2 = 6.077100506303966e-11
_P3 = 2.0222662487959506e-21
_TWO_OVER_PI = 0.6366197723675814
_SHIFT = 6755399441055744.0  # 1.5 * 2**52: (x + _SHIFT) - _SHIFT rounds x to an integer
_S1, _S2, _S3, _S4 = -0.16666666666666666, 0.008333333333333333, -0.0001984126984126984, 2.7557319223985893e-06
_S5, _S6, _S7, _S8 = -2.505210838544172e-08, 1.6059043836821613e-10, -7.647163731819816e-13, 2.8114572543455206e-15
_C1, _C2, _C3, _C4 = -0.5, 0.041666666666666664, -0.001388888888888889, 2.48015873015873e-05
_C5, _C6, _C7, _C8 = -2.755731922398589e-07, 2.08767569878681e-09, -1.1470745597729725e-11, 4.779477332387385e-14

_HEADER = 8  # P[0] joints, P[1] DOFs, P[2] rotation DOFs; sections follow (see kinematics.fk.pack_plan)
_OP = 6  # per DOF op: pose index, kind, sign, axis x, y, z



@njit(inline="always")
def _sincos_reduced(x):
    """(cos x, sin x) for ``|x| < _LIM``: x reduced by pi/2 in three parts, then the two
    polynomials and the quadrant's swap and signs. The one copy of this arithmetic: numba inlines
    it into each loop (IR level), so the loops stay branch-free and vectorise as when it was
    written out in each of them."""
    k = (x * _TWO_OVER_PI + _SHIFT) - _SHIFT
    r = ((x - k * _P1) - k * _P2) - k * _P3
    z = r * r
    sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * (_S6 + z * (_S7 + z * _S8)))))))
    cr = 1.0 + z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * (_C6 + z * (_C7 + z * _C8)))))))
    m = np.int64(k)
    odd = (m & 1) == 1
    sb = 1.0 - 2.0 * ((m >> 1) & 1)  # quadrants 2, 3: sin negated
    cb = 1.0 - 2.0 * (((m >> 1) ^ m) & 1)  # quadrants 1, 2: cos negated
    return (sr if odd else cr) * cb, (cr if odd else sr) * sb


@njit(cache=True, nogil=True)
def _sincos(x, c, s, n, big):
    """``c[:n], s[:n] = cos(x[:n]), sin(x[:n])``: branch-free (vectorised) unless ``big``."""
    if big:
        for i in range(n):
            c[i] = math.cos(x[i])
            s[i] = math.sin(x[i])
        return
    for i in range(n):
        c[i], s[i] = _sincos_reduced(x[i])


@njit(cache=True, nogil=True)
def _sincos1(x):
    """(cos x, sin x) of one angle: the same arithmetic as :func:`_sincos`, libm beyond 1e5."""
    if not abs(x) < _LIM:
        return math.cos(x), math.sin(x)
    return _sincos_reduced(x)


@njit(inline="always")
def _sections(P):
    """The plan's sizes and where its sections start (the layout of
    :func:`kinematics.fk.pack_plan`): J joints, D DOFs, R rotation DOFs, then the offsets of the
    parents, the per-joint op ranges, the has-rest flags, the offsets (J, 3), the rest
    rotations (J, 3, 3) and the per-DOF ops."""
    J = int(P[0])
    D = int(P[1])
    R = int(P[2])
    o_par = _HEADER
    o_ops = o_par + J
    o_rf = o_ops + J + 1
    o_off = o_rf + J
    o_rest = o_off + 3 * J
    o_op = o_rest + 9 * J
    return J, D, R, o_par, o_ops, o_rf, o_off, o_rest, o_op


@njit(cache=True, nogil=True)
def _chunk(q, f0, n, P, W, w0, want, direct, AX, ang, cs, sn):
    """Evaluate frames ``f0 .. f0+n-1`` of the flat poses ``q`` (F * D,) into ``W[..., w0:w0+n]``,
    one frame at a time (the path for one pose and small batches).

    With ``want``, each DOF's world axis and pivot of the LAST frame go to ``AX[d, 0:3]`` and
    ``AX[d, 3:6]`` (the Jacobian kernel calls this one frame at a time). ``direct``: compute
    each cos / sin where it is used (one frame: no scratch, no set-up); otherwise ``ang``,
    ``cs``, ``sn`` are scratch of at least ``n * R`` values for the vectorised trig pass.
    Returns 0, or ``1 + f * D + d`` for the first non-finite pose value (frame f, DOF d).
    """
    J, D, R, o_par, o_ops, o_rf, o_off, o_rest, o_op = _sections(P)
    big = False
    for b in range(f0 * D, (f0 + n) * D):  # check the chunk's values
        v = q[b]
        if not abs(v) < _LIM:
            if not abs(v) < np.inf:
                return 1 + b
            big = True
    if not direct:
        # gather the rotation angles (signs folded in: cos is even, sin odd), frame-major, then
        # their trig in one loop
        for i in range(n):
            b = (f0 + i) * D
            rr = i * R
            for k in range(D):
                e = o_op + _OP * k
                if P[e + 1] <= 3.0:
                    ang[rr] = q[b + int(P[e])] * P[e + 2]
                    rr += 1
        _sincos(ang, cs, sn, n * R, big)
    for i in range(n):
        f = w0 + i
        b = (f0 + i) * D
        rr = i * R
        for j in range(J):
            p = int(P[o_par + j])
            o = o_off + 3 * j
            ox, oy, oz = P[o], P[o + 1], P[o + 2]
            if p < 0:
                g = o_rest + 9 * j
                r00, r01, r02 = P[g], P[g + 1], P[g + 2]
                r10, r11, r12 = P[g + 3], P[g + 4], P[g + 5]
                r20, r21, r22 = P[g + 6], P[g + 7], P[g + 8]
                t0, t1, t2 = ox, oy, oz
            else:
                a00, a01, a02 = W[p, 0, 0, f], W[p, 0, 1, f], W[p, 0, 2, f]
                a10, a11, a12 = W[p, 1, 0, f], W[p, 1, 1, f], W[p, 1, 2, f]
                a20, a21, a22 = W[p, 2, 0, f], W[p, 2, 1, f], W[p, 2, 2, f]
                t0 = W[p, 0, 3, f] + a00 * ox + a01 * oy + a02 * oz
                t1 = W[p, 1, 3, f] + a10 * ox + a11 * oy + a12 * oz
                t2 = W[p, 2, 3, f] + a20 * ox + a21 * oy + a22 * oz
                if P[o_rf + j] != 0.0:
                    g = o_rest + 9 * j
                    m00, m01, m02 = P[g], P[g + 1], P[g + 2]
                    m10, m11, m12 = P[g + 3], P[g + 4], P[g + 5]
                    m20, m21, m22 = P[g + 6], P[g + 7], P[g + 8]
                    r00 = a00 * m00 + a01 * m10 + a02 * m20
                    r01 = a00 * m01 + a01 * m11 + a02 * m21
                    r02 = a00 * m02 + a01 * m12 + a02 * m22
                    r10 = a10 * m00 + a11 * m10 + a12 * m20
                    r11 = a10 * m01 + a11 * m11 + a12 * m21
                    r12 = a10 * m02 + a11 * m12 + a12 * m22
                    r20 = a20 * m00 + a21 * m10 + a22 * m20
                    r21 = a20 * m01 + a21 * m11 + a22 * m21
                    r22 = a20 * m02 + a21 * m12 + a22 * m22
                else:
                    r00, r01, r02 = a00, a01, a02
                    r10, r11, r12 = a10, a11, a12
                    r20, r21, r22 = a20, a21, a22
            for k in range(int(P[o_ops + j]), int(P[o_ops + j + 1])):
                e = o_op + _OP * k
                kind = int(P[e + 1])
                d = int(P[e])
                ux, uy, uz = P[e + 3], P[e + 4], P[e + 5]
                if want:  # world axis (R u: unchanged by its own rotation) and pivot
                    AX[d, 0] = r00 * ux + r01 * uy + r02 * uz
                    AX[d, 1] = r10 * ux + r11 * uy + r12 * uz
                    AX[d, 2] = r20 * ux + r21 * uy + r22 * uz
                    AX[d, 3], AX[d, 4], AX[d, 5] = t0, t1, t2
                if kind == 4:  # translation along R u
                    v = q[b + d]
                    t0 += (r00 * ux + r01 * uy + r02 * uz) * v
                    t1 += (r10 * ux + r11 * uy + r12 * uz) * v
                    t2 += (r20 * ux + r21 * uy + r22 * uz) * v
                    continue
                if direct:
                    c, s = _sincos1(q[b + d] * P[e + 2])
                else:
                    c = cs[rr]
                    s = sn[rr]
                    rr += 1
                if kind == 0:  # R @ Rot(e_0): columns 1, 2 mix (the sign is in the angle)
                    r01, r02 = r01 * c + r02 * s, r02 * c - r01 * s
                    r11, r12 = r11 * c + r12 * s, r12 * c - r11 * s
                    r21, r22 = r21 * c + r22 * s, r22 * c - r21 * s
                elif kind == 1:  # columns 2, 0
                    r02, r00 = r02 * c + r00 * s, r00 * c - r02 * s
                    r12, r10 = r12 * c + r10 * s, r10 * c - r12 * s
                    r22, r20 = r22 * c + r20 * s, r20 * c - r22 * s
                elif kind == 2:  # columns 0, 1
                    r00, r01 = r00 * c + r01 * s, r01 * c - r00 * s
                    r10, r11 = r10 * c + r11 * s, r11 * c - r10 * s
                    r20, r21 = r20 * c + r21 * s, r21 * c - r20 * s
                else:  # general axis: R' = R (c I + s [u]x + (1 - c) u u^T)
                    h = 1.0 - c
                    n00, n01, n02 = c + h * ux * ux, h * ux * uy - s * uz, h * ux * uz + s * uy
                    n10, n11, n12 = h * uy * ux + s * uz, c + h * uy * uy, h * uy * uz - s * ux
                    n20, n21, n22 = h * uz * ux - s * uy, h * uz * uy + s * ux, c + h * uz * uz
                    r00, r01, r02 = (r00 * n00 + r01 * n10 + r02 * n20, r00 * n01 + r01 * n11 + r02 * n21,
                                     r00 * n02 + r01 * n12 + r02 * n22)
                    r10, r11, r12 = (r10 * n00 + r11 * n10 + r12 * n20, r10 * n01 + r11 * n11 + r12 * n21,
                                     r10 * n02 + r11 * n12 + r12 * n22)
                    r20, r21, r22 = (r20 * n00 + r21 * n10 + r22 * n20, r20 * n01 + r21 * n11 + r22 * n21,
                                     r20 * n02 + r21 * n12 + r22 * n22)
            W[j, 0, 0, f], W[j, 0, 1, f], W[j, 0, 2, f], W[j, 0, 3, f] = r00, r01, r02, t0
            W[j, 1, 0, f], W[j, 1, 1, f], W[j, 1, 2, f], W[j, 1, 3, f] = r10, r11, r12, t1
            W[j, 2, 0, f], W[j, 2, 1, f], W[j, 2, 2, f], W[j, 2, 3, f] = r20, r21, r22, t2
            W[j, 3, 0, f], W[j, 3, 1, f], W[j, 3, 2, f], W[j, 3, 3, f] = 0.0, 0.0, 0.0, 1.0
    return 0


@njit(cache=True, nogil=True)
def _trig_row(qt, d, sign, cs, sn, rr, n, big):
    """cos / sin of ``sign * qt[d, :n]`` into ``cs[rr, :n]``, ``sn[rr, :n]``."""
    if big:
        for i in range(n):
            x = qt[d, i] * sign
            cs[rr, i] = math.cos(x)
            sn[rr, i] = math.sin(x)
        return
    for i in range(n):
        cs[rr, i], sn[rr, i] = _sincos_reduced(qt[d, i] * sign)


@njit(cache=True, nogil=True)
def _chunk_soa(q, f0, n, P, W, qt, cs, sn):
    """:func:`_chunk` for a chunk of many frames, frames innermost: the chunk's poses transposed
    (``qt`` (D, n)), the trig one row of frames per DOF, then per joint one loop over the frames
    for its parent's frame and one per DOF (a column pair mixed in place), each vectorised over
    contiguous frames. Faster per pose than the frame-by-frame walk on large batches and slower
    for a few (its ~200 short loops have set-up costs; figures in ``bench/RESULTS.md``). No axes.
    Returns 0, or ``1 + f * D + d`` for the first non-finite pose value (frame f, DOF d).
    """
    w0 = f0
    J, D, _, o_par, o_ops, o_rf, o_off, o_rest, o_op = _sections(P)
    big = False
    for i in range(n):  # transpose the chunk's poses (frames last) and check them
        b = (f0 + i) * D
        for d in range(D):
            v = q[b + d]
            qt[d, i] = v
            if not abs(v) < _LIM:
                if not abs(v) < np.inf:
                    return 1 + b + d
                big = True
    rr = 0
    for k in range(D):
        kind = int(P[o_op + _OP * k + 1])
        if kind <= 3:
            _trig_row(qt, int(P[o_op + _OP * k]), P[o_op + _OP * k + 2], cs, sn, rr, n, big)
            rr += 1
    rr = 0
    for j in range(J):
        p = int(P[o_par + j])
        o = o_off + 3 * j
        ox, oy, oz = P[o], P[o + 1], P[o + 2]
        has_rest = P[o_rf + j] != 0.0
        g = o_rest + 9 * j
        m00, m01, m02 = P[g], P[g + 1], P[g + 2]
        m10, m11, m12 = P[g + 3], P[g + 4], P[g + 5]
        m20, m21, m22 = P[g + 6], P[g + 7], P[g + 8]
        if p < 0:
            for i in range(n):
                f = w0 + i
                W[j, 0, 0, f], W[j, 0, 1, f], W[j, 0, 2, f], W[j, 0, 3, f] = m00, m01, m02, ox
                W[j, 1, 0, f], W[j, 1, 1, f], W[j, 1, 2, f], W[j, 1, 3, f] = m10, m11, m12, oy
                W[j, 2, 0, f], W[j, 2, 1, f], W[j, 2, 2, f], W[j, 2, 3, f] = m20, m21, m22, oz
        elif has_rest:
            for i in range(n):
                f = w0 + i
                for r in range(3):
                    a0, a1, a2 = W[p, r, 0, f], W[p, r, 1, f], W[p, r, 2, f]
                    W[j, r, 3, f] = W[p, r, 3, f] + a0 * ox + a1 * oy + a2 * oz
                    W[j, r, 0, f] = a0 * m00 + a1 * m10 + a2 * m20
                    W[j, r, 1, f] = a0 * m01 + a1 * m11 + a2 * m21
                    W[j, r, 2, f] = a0 * m02 + a1 * m12 + a2 * m22
        else:
            for i in range(n):
                f = w0 + i
                for r in range(3):
                    a0, a1, a2 = W[p, r, 0, f], W[p, r, 1, f], W[p, r, 2, f]
                    W[j, r, 3, f] = W[p, r, 3, f] + a0 * ox + a1 * oy + a2 * oz
                    W[j, r, 0, f] = a0
                    W[j, r, 1, f] = a1
                    W[j, r, 2, f] = a2
        for i in range(n):
            f = w0 + i
            W[j, 3, 0, f], W[j, 3, 1, f], W[j, 3, 2, f], W[j, 3, 3, f] = 0.0, 0.0, 0.0, 1.0
        for k in range(int(P[o_ops + j]), int(P[o_ops + j + 1])):
            e = o_op + _OP * k
            d = int(P[e])
            kind = int(P[e + 1])
            P[e + 2]
            ux, uy, uz = P[e + 3], P[e + 4], P[e + 5]
            if kind <= 2:  # rotation about sign * e_kind: mixes the other two columns
                a = kind
                cb = (a + 1) % 3
                ce = (a + 2) % 3
                for i in range(n):
                    f = w0 + i
                    c = cs[rr, i]
                    s = sn[rr, i]
                    for r in range(3):
                        xb = W[j, r, cb, f]
                        xe = W[j, r, ce, f]
                        W[j, r, cb, f] = xb * c + xe * s
                        W[j, r, ce, f] = xe * c - xb * s
                rr += 1
            elif kind == 3:  # general axis: R' = R (c I + s [u]x + (1 - c) u u^T)
                for i in range(n):
                    f = w0 + i
                    c = cs[rr, i]
                    s = sn[rr, i]
                    t = 1.0 - c
                    n00, n01, n02 = c + t * ux * ux, t * ux * uy - s * uz, t * ux * uz + s * uy
                    n10, n11, n12 = t * uy * ux + s * uz, c + t * uy * uy, t * uy * uz - s * ux
                    n20, n21, n22 = t * uz * ux - s * uy, t * uz * uy + s * ux, c + t * uz * uz
                    for r in range(3):
                        a0, a1, a2 = W[j, r, 0, f], W[j, r, 1, f], W[j, r, 2, f]
                        W[j, r, 0, f] = a0 * n00 + a1 * n10 + a2 * n20
                        W[j, r, 1, f] = a0 * n01 + a1 * n11 + a2 * n21
                        W[j, r, 2, f] = a0 * n02 + a1 * n12 + a2 * n22
                rr += 1
            else:  # translation along the axis (in the current frame): p += (R u) q
                for i in range(n):
                    f = w0 + i
                    v = qt[d, i]
                    for r in range(3):
                        ax = W[j, r, 0, f] * ux + W[j, r, 1, f] * uy + W[j, r, 2, f] * uz
                        W[j, r, 3, f] += ax * v
    return 0


# Explicit signatures: compiled (or loaded) when this module is imported, and a call with other
# array types raises TypeError instead of compiling another specialisation (the callers convert).
# Inputs are typed read-only, which also accepts writable arrays (Skeleton.defaults is read-only).
_IN1 = types.Array(types.float64, 1, "C", readonly=True)
_IN2 = types.Array(types.float64, 2, "C", readonly=True)
_OUT4 = types.Array(types.float64, 4, "C")


@njit(types.int64(_IN1, _IN1, _OUT4), cache=True, nogil=True)
def fk(q, P, W):
    """World transforms ``W`` (J, 4, 4, F), frames last, of the flat poses ``q`` (F * D,);
    returns a status (0, or ``1 + f * D + d`` for the first non-finite value).

    Fewer than :data:`SOA_MIN` poses go frame by frame (:func:`_chunk`), more in chunks with
    the frames innermost (:func:`_chunk_soa`)."""
    F = W.shape[3]
    if F == 0:
        return 0
    J = int(P[0])
    D = int(P[1])
    R = int(P[2])
    if F >= SOA_MIN:
        ch = min(F, CHUNK_SOA)
        qt = np.empty((max(D, 1), ch))
        cs = np.empty((max(R, 1), ch))
        sn = np.empty((max(R, 1), ch))
        for f0 in range(0, F, CHUNK_SOA):
            st = _chunk_soa(q, f0, min(CHUNK_SOA, F - f0), P, W, qt, cs, sn)
            if st:
                return st
        return 0
    AX = W[0, 0]  # not written (want is False)
    # Arguments that could be typed as literals are passed as plain runtime values, so that
    # both kernels share ONE compiled _chunk (numba would type and compile it once per literal
    # combination: ~1/3 of the first compile each)
    direct = J < 0  # False, as a runtime value
    want = direct
    m = max(1, min(F, CHUNK) * R)
    scratch = np.empty(3 * m)  # one allocation: angles, cos, sin
    ang, cs, sn = scratch[:m], scratch[m:2 * m], scratch[2 * m:]
    for f0 in range(0, F, CHUNK):
        n = min(CHUNK, F - f0)
        st = _chunk(q, f0, n, P, W, f0, want, direct, AX, ang, cs, sn)
        if st:
            return st
    return 0


@njit(types.int64(_IN1, _IN1, _IN2, _OUT4), cache=True, nogil=True)
def jacobians(q, P, S, out):
    """Geometric Jacobians ``out`` (F, S, 6, D) of the points ``S`` (S, 4): joint index and a
    point in that joint's frame, per row. Rows 0-2 linear, 3-5 angular; columns of DOFs that do
    not move the joint are zero. Returns a status as :func:`fk`."""
    F = out.shape[0]
    J = int(P[0])
    D = int(P[1])
    R = int(P[2])
    o_par = _HEADER
    o_ops = o_par + J
    o_op = o_ops + J + 1 + J + 3 * J + 9 * J
    m = max(1, R)
    W = np.empty((J, 4, 4, 1))
    scratch = np.empty(3 * m)
    ang, cs, sn = scratch[:m], scratch[m:2 * m], scratch[2 * m:]
    AX = np.empty((max(D, 1), 6))
    ns = S.shape[0]
    out[:] = 0.0
    direct = ns < 0  # False, as a runtime value
    want = ns >= 0  # True
    one = ns - ns + 1
    z = one - 1
    for f in range(F):
        st = _chunk(q, f, one, P, W, z, want, direct, AX, ang, cs, sn)
        if st:
            return st
        for s in range(ns):
            js = int(S[s, 0])
            px, py, pz = S[s, 1], S[s, 2], S[s, 3]
            T = W[js]
            x0 = T[0, 0, 0] * px + T[0, 1, 0] * py + T[0, 2, 0] * pz + T[0, 3, 0]
            x1 = T[1, 0, 0] * px + T[1, 1, 0] * py + T[1, 2, 0] * pz + T[1, 3, 0]
            x2 = T[2, 0, 0] * px + T[2, 1, 0] * py + T[2, 2, 0] * pz + T[2, 3, 0]
            o = out[f, s]
            j = js
            while j >= 0:  # the DOFs of the joint and its ancestors move the point
                for k in range(int(P[o_ops + j]), int(P[o_ops + j + 1])):
                    e = o_op + _OP * k
                    d = int(P[e])
                    v0, v1, v2 = AX[d, 0], AX[d, 1], AX[d, 2]
                    if P[e + 1] <= 3.0:  # rotation: [v x (x - pivot); v]
                        r0, r1, r2 = x0 - AX[d, 3], x1 - AX[d, 4], x2 - AX[d, 5]
                        o[0, d] = v1 * r2 - v2 * r1
                        o[1, d] = v2 * r0 - v0 * r2
                        o[2, d] = v0 * r1 - v1 * r0
                        o[3, d] = v0
                        o[4, d] = v1
                        o[5, d] = v2
                    else:  # translation: [v; 0]
                        o[0, d] = v0
                        o[1, d] = v1
                        o[2, d] = v2
                j = int(P[o_par + j])
    return 0


@njit(types.int64(_IN1, _IN1, _OUT4, types.Array(types.float64, 3, "C")), cache=True, nogil=True)
def fk_axes(q, P, W, AX):
    """:func:`fk` plus each DOF's world axis and pivot: ``AX[f, d, 0:3]`` the axis (R u at the
    moment the DOF acts), ``AX[f, d, 3:6]`` the joint origin then (what an IK step reads)."""
    F = W.shape[3]
    R = int(P[2])
    m = max(1, R)
    scratch = np.empty(3 * m)
    ang, cs, sn = scratch[:m], scratch[m:2 * m], scratch[2 * m:]
    direct = F < 0  # False, as a runtime value
    want = F >= 0  # True
    one = F - F + 1
    for f in range(F):
        st = _chunk(q, f, one, P, W, f, want, direct, AX[f], ang, cs, sn)
        if st:
            return st
    return 0
