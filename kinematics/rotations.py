"""Rotations as unit quaternions (w, x, y, z): conversions, products and interpolation.

Every function is vectorised over leading dimensions and broadcasts them the way numpy does:
quaternions are ``(..., 4)``, vectors and rotation vectors ``(..., 3)``, matrices ``(..., 3, 3)``,
angles and interpolation parameters ``(...)``. Everything is float64 and in radians unless a
``degrees`` flag says otherwise. Products are Hamilton products, and a quaternion ``q`` rotates a
vector ``v`` as ``q v q*`` (an active rotation, the same convention as scipy and MuJoCo).

The one boundary with the scalar-last (x, y, z, w) layout of scipy, glTF and USD is
:func:`to_xyzw` / :func:`from_xyzw` (used by :func:`as_scipy` / :func:`from_scipy`); nothing else
in Kinetoscope reorders quaternion components.

Unit quaternions are required wherever a rotation is meant (matrices, Euler angles, rotating
vectors, interpolation). Inputs whose norm is within :data:`UNIT_TOLERANCE` of 1 are accepted
and renormalised, so that values typed with four decimals in a scene file still work; anything
further from unit norm raises :class:`~kinematics.errors.ShapeError` naming the offending index
(call :func:`quat_normalize` first if you mean "the rotation this quaternion points at").
That check is :func:`check_unit_quat`, the one unit-quaternion validator of the project (its
``tolerance=None`` form is the lenient one: any non-zero quaternion is normalised).

Examples
--------
>>> import numpy as np
>>> from kinematics.rotations import quat_from_euler, euler_from_quat, quat_rotate, slerp
>>> q = quat_from_euler([90.0, 0.0, 0.0], "ZYX", degrees=True)   # yaw a quarter turn
>>> np.round(quat_rotate(q, [1.0, 0.0, 0.0]), 12)
array([0., 1., 0.])
>>> np.round(euler_from_quat(slerp([1.0, 0, 0, 0], q, 0.5), "ZYX", degrees=True), 9)
array([45.,  0.,  0.])
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING

import numpy as np

from .errors import ShapeError, unknown_name
from .validate import check_finite, check_shape

if TYPE_CHECKING:  # scipy.spatial is imported where a function needs it: it costs ~0.3 s to import
    from scipy.spatial.transform import Rotation

__all__ = [
    "UNIT_TOLERANCE",
    "EULER_ORDERS",
    "INTRINSIC_ORDERS",
    "EXTRINSIC_ORDERS",
    "GIMBAL_LOCK_TOLERANCE",
    "quat_identity",
    "quat_normalize",
    "check_unit_quat",
    "skew",
    "quat_canonical",
    "quat_continuous",
    "quat_multiply",
    "quat_conjugate",
    "quat_inverse",
    "quat_rotate",
    "quat_angle",
    "quat_dot",
    "quat_log",
    "quat_exp",
    "quat_from_rotvec",
    "rotvec_from_quat",
    "quat_from_axis_angle",
    "axis_angle_from_quat",
    "quat_from_matrix",
    "matrix_from_quat",
    "orthonormalize_matrix",
    "quat_from_euler",
    "euler_from_quat",
    "gimbal_lock_distance",
    "is_gimbal_locked",
    "as_scipy",
    "from_scipy",
    "to_xyzw",
    "from_xyzw",
    "slerp",
    "nlerp",
    "squad",
    "squad_control_points",
    "quat_bezier",
    "quat_bezier_control_points",
    "quat_from_two_vectors",
    "axis_angle_inbetween",
    "quat_axis_angle_inbetween",
]

#: Largest accepted deviation of a quaternion's norm from 1 where a unit quaternion is required.
UNIT_TOLERANCE = 1e-3

_TAIT_BRYAN = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
_PROPER = ("XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ")
#: The 12 intrinsic orders (rotating axes), upper case as in scipy.
INTRINSIC_ORDERS = _TAIT_BRYAN + _PROPER
#: The 12 extrinsic orders (fixed axes, "fixed angles"), lower case as in scipy.
EXTRINSIC_ORDERS = tuple(o.lower() for o in INTRINSIC_ORDERS)
#: All 24 accepted ``order`` strings.
EULER_ORDERS = INTRINSIC_ORDERS + EXTRINSIC_ORDERS

#: Distance (radians) of the middle Euler angle from its singular value below which
#: :func:`euler_from_quat` treats the rotation as gimbal locked (scipy's threshold).
GIMBAL_LOCK_TOLERANCE = 1e-7

# Below this angle (radians) sin(theta) is replaced by its series / the lerp limit.
_SMALL_ANGLE = 1e-8


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _quat(q, field: str = "q") -> np.ndarray:
    """Any quaternion (..., 4) as finite float64."""
    return check_shape(q, (4,), field)


def check_unit_quat(q, field: str = "q", tolerance: float | None = UNIT_TOLERANCE) -> np.ndarray:
    """The one check of unit quaternions: every function that needs a rotation calls it.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Quaternions (w, x, y, z), finite.
    field : str, optional
        Name of the argument or file field, used in the error message (``"joint 'knee'
        rest_rotation"``, ``"key 3"``).
    tolerance : float or None, optional
        Strict (the default, :data:`UNIT_TOLERANCE` = 1e-3): the norm of each quaternion must lie
        within ``tolerance`` of 1, so that values typed with four decimals pass while a quaternion
        that is not a rotation is refused; accepted ones are renormalised (to 1e-14).
        Lenient (``None``): any non-zero quaternion is scaled to unit norm, i.e. read as the
        rotation it points at (the largest component divided out first, so that huge and tiny
        ones normalise too); only a zero quaternion is refused. Skeleton rest rotations and IK
        rotation targets use the lenient form.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions, float64 (a new array when anything was rescaled).

    Raises
    ------
    ShapeError
        If the trailing shape is not (4,), a value is not finite, a quaternion is zero, or (strict)
        its norm is further than ``tolerance`` from 1. The message names ``field``, the index of
        the first offending quaternion, its value and its norm.

    Examples
    --------
    >>> check_unit_quat([0.7071, 0.7071, 0.0, 0.0]).round(6)
    array([0.707107, 0.707107, 0.      , 0.      ])
    >>> check_unit_quat([2.0, 0.0, 0.0, 0.0], "rest", tolerance=None)
    array([1., 0., 0., 0.])
    """
    q = check_shape(q, (4,), field)
    if tolerance is None:
        big = np.max(np.abs(q), axis=-1)
        zero = big == 0.0
        if np.any(zero):
            _refuse_quat(q, np.zeros(big.shape), zero, field, "any non-zero quaternion is normalised")
        # |q|^2 of (1e200, 0, 0, 0) overflows and of (1e-200, 0, 0, 0) underflows; the quaternion
        # scaled by its largest component has a norm in [1, 2].
        scaled = q / big[..., None]
        return scaled / _norm(scaled, keepdims=True)
    n = _norm(q)
    dev = np.abs(n - 1.0)
    worst = float(np.max(dev)) if dev.size else 0.0
    if not worst <= tolerance:
        _refuse_quat(q, n, ~(dev <= tolerance), field,
                     f"norm within {tolerance:g} of 1; use quat_normalize first")
    # Renormalise only when it changes something: saves a full pass over large batches.
    if worst > 1e-14:
        q = q / n[..., None]
    return q


def _refuse_quat(q: np.ndarray, n: np.ndarray, bad: np.ndarray, field: str, valid: str):
    """Raise the ShapeError of :func:`check_unit_quat` for the first ``bad`` quaternion."""
    idx = tuple(int(i) for i in np.argwhere(bad)[0]) if n.ndim else ()
    where = f" at index {idx}" if idx else ""
    kind = "zero" if n[idx] < 1e-12 else "non-unit"
    value = np.array2string(np.asarray(q[idx]), precision=6)
    raise ShapeError(f"{field}: {kind} quaternion {value}{where} has norm {float(n[idx]):.6g}; "
                     f"a unit quaternion (w, x, y, z) is required ({valid})")


def _norm(x: np.ndarray, keepdims: bool = False) -> np.ndarray:
    """Euclidean norm over the last axis (einsum: faster than np.linalg.norm for short rows)."""
    n = np.sqrt(np.einsum("...i,...i->...", x, x))
    return n[..., None] if keepdims else n


def _safe_norm(x: np.ndarray) -> np.ndarray:
    """Norm over the last axis without overflow or underflow (the largest component divided out
    first: |(1e200, 0, 0)|^2 overflows, |(1e-200, 0, 0)|^2 underflows)."""
    big = np.max(np.abs(x), axis=-1)
    safe = np.where(big > 0, big, 1.0)
    return big * np.sqrt(np.einsum("...i,...i->...", x / safe[..., None], x / safe[..., None]))


def _unit_rows(x: np.ndarray) -> np.ndarray:
    """``x / |x|`` over the last axis with the largest component divided out first, so that
    neither ``|x|`` of (1.7e308, 1.7e308, 1.7e308) (inf) nor of (5e-324, 0, 0) (0) is formed.
    Zero rows stay zero (callers refuse them first)."""
    big = np.max(np.abs(x), axis=-1, keepdims=True)
    y = x / np.where(big > 0, big, 1.0)
    n = _norm(y, keepdims=True)
    return y / np.where(n > 0, n, 1.0)


def _vec3(v, field: str) -> np.ndarray:
    return check_shape(v, (3,), field)


def _broadcast(fn: str, **shapes) -> tuple[int, ...]:
    """The common leading shape of several inputs, or a ShapeError naming them."""
    try:
        return np.broadcast_shapes(*shapes.values())
    except ValueError:
        listing = ", ".join(f"{k} {v}" for k, v in shapes.items())
        raise ShapeError(f"{fn}: leading dimensions do not broadcast ({listing})") from None


def _check_order(order) -> str:
    if not isinstance(order, str) or order not in EULER_ORDERS:
        raise unknown_name(
            "Euler order", order, EULER_ORDERS,
            where="order (upper case = intrinsic / rotating axes, lower case = extrinsic / fixed axes)",
        )
    return order


# --------------------------------------------------------------------------------------------
# basics
# --------------------------------------------------------------------------------------------


def quat_identity(shape=()) -> np.ndarray:
    """Identity quaternions.

    Parameters
    ----------
    shape : int or tuple of int, optional
        Leading batch shape.

    Returns
    -------
    ndarray, shape ``shape + (4,)``
        ``(1, 0, 0, 0)`` repeated.
    """
    shape = (shape,) if np.isscalar(shape) else tuple(shape)
    q = np.zeros(shape + (4,))
    q[..., 0] = 1.0
    return q


def quat_normalize(q) -> np.ndarray:
    """Scale quaternions to unit norm.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Any non-zero quaternions.

    Returns
    -------
    ndarray, shape (..., 4)
        ``q / |q|``.

    Raises
    ------
    ShapeError
        If a quaternion is zero: it names no rotation. Any other finite quaternion, however large
        or small, normalises (the largest component is divided out first). The same as
        ``check_unit_quat(q, tolerance=None)``.
    """
    return check_unit_quat(q, "q", tolerance=None)


def quat_canonical(q) -> np.ndarray:
    """The canonical sign of each quaternion (q and -q are the same rotation).

    The result has ``w >= 0``; when ``w == 0`` exactly, the first non-zero of x, y, z is made
    positive, so the choice is deterministic for every input.

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 4)
    """
    q = _quat(q)
    # The first non-zero component (in w, x, y, z order) decides the sign.
    nz = q != 0.0
    first = np.argmax(nz, axis=-1)
    lead = np.take_along_axis(q, first[..., None], axis=-1)
    sign = np.where(lead < 0.0, -1.0, 1.0)
    return q * sign


def quat_continuous(q, axis: int = -2) -> np.ndarray:
    """Flip signs along a sequence so that neighbouring quaternions lie in one hemisphere.

    Keys that are not sign-aligned make slerp/squad spin the long way round; this is the cure.
    The first quaternion keeps its sign; each following one is negated when its dot product with
    the (already aligned) previous one is negative.

    Parameters
    ----------
    q : array_like, shape (..., N, 4)
        A sequence of quaternions along ``axis``.
    axis : int, optional
        The sequence axis (default -2, the one before the components).

    Returns
    -------
    ndarray, same shape as ``q``
    """
    q = _quat(q)
    q = np.moveaxis(q, axis, -2)
    if q.shape[-2] < 2:
        return np.moveaxis(q.copy(), -2, axis)
    d = np.sum(q[..., 1:, :] * q[..., :-1, :], axis=-1)
    flips = np.where(d < 0.0, -1.0, 1.0)
    # sign_i = prod_{k<=i} flip_k, because each flip is relative to the unflipped neighbour.
    signs = np.concatenate([np.ones(flips.shape[:-1] + (1,)), np.cumprod(flips, axis=-1)], axis=-1)
    return np.moveaxis(q * signs[..., None], -2, axis)


def quat_dot(a, b) -> np.ndarray:
    """Four-dimensional dot product of quaternions (a dot b), shape ``(...)`` (cosine of half the relative angle)."""
    return np.sum(_quat(a, "a") * _quat(b, "b"), axis=-1)


def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product ``a b`` (apply ``b`` first, then ``a``).

    Parameters
    ----------
    a, b : array_like, shape (..., 4)
        Quaternions (w, x, y, z); any norm, leading dimensions broadcast.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    a = _quat(a, "a")
    b = _quat(b, "b")
    _broadcast("quat_multiply", a=a.shape[:-1], b=b.shape[:-1])
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.stack(
            [
                aw * bw - ax * bx - ay * by - az * bz,
                aw * bx + ax * bw + ay * bz - az * by,
                aw * by - ax * bz + ay * bw + az * bx,
                aw * bz + ax * by - ay * bx + az * bw,
            ],
            axis=-1,
        )
    if not np.isfinite(out).all():  # non-unit inputs whose product overflows float64
        raise ShapeError("quat_multiply: the product overflows float64 (quaternions with components near "
                         "1e154 or more); normalise them first")
    return out


def quat_conjugate(q) -> np.ndarray:
    """Conjugate ``(w, -x, -y, -z)``; the inverse rotation for unit quaternions. Shape (..., 4)."""
    q = _quat(q)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_inverse(q) -> np.ndarray:
    """Multiplicative inverse (the conjugate over the squared norm), shape (..., 4).

    Raises
    ------
    ShapeError
        For a zero quaternion.
    """
    q = _quat(q)
    n2 = np.sum(q * q, axis=-1)
    if np.any(n2 < 1e-24):
        idx = tuple(int(i) for i in np.argwhere(n2 < 1e-24)[0]) if n2.ndim else ()
        raise ShapeError(f"q: zero quaternion at index {idx} has no inverse")
    return quat_conjugate(q) / n2[..., None]


def quat_rotate(q, v) -> np.ndarray:
    """Rotate vectors by unit quaternions (the active rotation, q v q^-1).

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.
    v : array_like, shape (..., 3)
        Vectors; leading dimensions broadcast with ``q``'s.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    q = check_unit_quat(q)
    v = _vec3(v, "v")
    _broadcast("quat_rotate", q=q.shape[:-1], v=v.shape[:-1])
    w = q[..., :1]
    u = q[..., 1:]
    if v.size and np.abs(v).max() > _ROTATE_SCALED_ABOVE:
        # 2 (u x v) of components near 1e308 overflows (NaN / inf from finite input): rotate
        # v / 2^e, exactly, and scale back; a rotated vector beyond float64 is refused
        _, e = np.frexp(np.abs(v).max(axis=-1, keepdims=True))
        vs = np.ldexp(v, -e)
        t = 2.0 * np.cross(u, vs)
        with np.errstate(over="ignore"):
            out = np.ldexp(vs + w * t + np.cross(u, t), e)
        if not np.isfinite(out).all():
            raise ShapeError("quat_rotate: the rotated vector overflows float64 (components near 1.8e308); "
                             "scale v down")
        return out
    # v' = v + 2 w (u x v) + 2 u x (u x v): two cross products instead of a 3x3 matrix.
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


#: Vector components above this (2^1000) are rotated scaled (see :func:`quat_rotate`).
_ROTATE_SCALED_ABOVE = 2.0 ** 1000


def quat_angle(a, b=None) -> np.ndarray:
    """Rotation angle (radians, in [0, pi]) from ``a`` to ``b``, or of ``a`` itself.

    Parameters
    ----------
    a : array_like, shape (..., 4)
        Unit quaternions.
    b : array_like, shape (..., 4), optional
        Unit quaternions; when given, the angle of the relative rotation ``a* b``.

    Returns
    -------
    ndarray, shape (...)
        The shortest angle, whatever the signs of ``a`` and ``b``.
    """
    a = check_unit_quat(a, "a")
    r = a if b is None else quat_multiply(quat_conjugate(a), check_unit_quat(b, "b"))
    # atan2 of |vector| and |w| is accurate near 0 and pi, unlike arccos of a dot product.
    return 2.0 * np.arctan2(np.linalg.norm(r[..., 1:], axis=-1), np.abs(r[..., 0]))


# --------------------------------------------------------------------------------------------
# exponential map: log / exp, rotation vectors, axis-angle
# --------------------------------------------------------------------------------------------


def quat_log(q) -> np.ndarray:
    """Logarithm of unit quaternions, as the pure vector part ``(theta/2) n``.

    The principal value: for ``q = (cos a, sin a n)`` with ``a`` in [0, pi] the result is ``a n``,
    so ``quat_exp(quat_log(q)) == q`` including the sign (no canonicalisation here), and
    ``2 quat_log(q)`` is the rotation vector when ``w >= 0``.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.

    Returns
    -------
    ndarray, shape (..., 3)
        Half rotation vectors (radians). The identity maps to zero; ``-1`` maps to ``(pi, 0, 0)``.
    """
    q = check_unit_quat(q)
    v = q[..., 1:]
    s = _norm(v)
    a = np.arctan2(s, q[..., 0])
    # Near the identity a / sin(a) -> 1 (series); near -1 a/s is large but v a/s is still exact
    # while s > 0; only q = -1 exactly (s = 0) has no direction: the x axis, deterministically.
    small = (s < _SMALL_ANGLE) & (q[..., 0] > 0)
    scale = np.where(small, 1.0 + a * a / 6.0, a / np.where(small | (s == 0), 1.0, s))
    out = v * scale[..., None]
    neg_one = (s == 0) & (q[..., 0] < 0)
    if np.any(neg_one):
        out = np.where(neg_one[..., None], np.array([np.pi, 0.0, 0.0]), out)
    return out


def quat_exp(v) -> np.ndarray:
    """Exponential of pure quaternions (0, v), the inverse of :func:`quat_log`.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        Half rotation vectors (radians), as returned by :func:`quat_log`.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions.
    """
    v = _vec3(v, "v")
    with np.errstate(over="ignore"):
        a = _safe_norm(v)
    if not np.isfinite(a).all():
        raise ShapeError("v: the rotation angle |v| overflows float64 (components near 1e308); "
                         "give an angle in radians of a sensible size")
    small = a < 1e-4
    # sin(a)/a by its Taylor series near zero (error < 1e-17 for a < 1e-4).
    with np.errstate(over="ignore", invalid="ignore"):  # the unused branch of a huge angle
        sinc = np.where(small, 1.0 - a * a / 6.0 + a**4 / 120.0, np.sin(a) / np.where(small, 1.0, a))
    return np.concatenate([np.cos(a)[..., None], v * sinc[..., None]], axis=-1)


def quat_from_rotvec(v) -> np.ndarray:
    """Unit quaternions from rotation vectors (axis times angle, radians), shape (..., 3) -> (..., 4)."""
    return quat_exp(0.5 * _vec3(v, "rotvec"))


def rotvec_from_quat(q) -> np.ndarray:
    """Rotation vectors (axis times angle, angle in [0, pi]) of unit quaternions, (..., 4) -> (..., 3).

    The quaternion is canonicalised first (``w >= 0``), so ``q`` and ``-q`` give the same vector.
    """
    return 2.0 * quat_log(quat_canonical(check_unit_quat(q)))


def quat_from_axis_angle(axis, angle) -> np.ndarray:
    """Unit quaternions from rotation axes and angles.

    Parameters
    ----------
    axis : array_like, shape (..., 3)
        Non-zero axes (normalised here).
    angle : array_like, shape (...)
        Angles in radians (right-hand rule about ``axis``); broadcasts with ``axis[..., 0]``.

    Returns
    -------
    ndarray, shape (..., 4)

    Raises
    ------
    ShapeError
        For a zero axis.
    """
    axis = _vec3(axis, "axis")
    angle = check_finite(angle, "angle")
    with np.errstate(over="ignore"):  # only its zero test matters here
        n = _safe_norm(axis)
    if np.any(n < 1e-12):
        idx = tuple(int(i) for i in np.argwhere(n < 1e-12)[0]) if n.ndim else ()
        raise ShapeError(f"axis: zero rotation axis at index {idx}; an axis must be a non-zero 3-vector")
    axis = _unit_rows(axis)  # not axis / |axis|: |axis| of components near 1e308 overflows
    h = 0.5 * angle
    vec = axis * np.sin(h)[..., None]
    w = np.broadcast_to(np.cos(h), vec.shape[:-1])[..., None]
    return np.concatenate([w, vec], axis=-1)


def axis_angle_from_quat(q):
    """Axes and angles of unit quaternions.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.

    Returns
    -------
    axis : ndarray, shape (..., 3)
        Unit axes. For the identity (angle 0) the axis is ``(1, 0, 0)`` by convention.
    angle : ndarray, shape (...)
        Angles in [0, pi] radians (``q`` is canonicalised first).
    """
    rv = rotvec_from_quat(q)
    angle = np.linalg.norm(rv, axis=-1)
    tiny = angle < 1e-15
    axis = np.where(tiny[..., None], np.array([1.0, 0.0, 0.0]), rv / np.where(tiny, 1.0, angle)[..., None])
    return axis, angle


# --------------------------------------------------------------------------------------------
# matrices
# --------------------------------------------------------------------------------------------


def _matrix_drift(m: np.ndarray, tol: float, field: str = "matrix") -> np.ndarray:
    """max |m^T m - I| per matrix, shape (...); raises unless every m is a rotation within tol."""
    # Elementwise on the nine entries: much faster than batched 3x3 matmul / det for many matrices.
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = (
        (m[..., i, 0], m[..., i, 1], m[..., i, 2]) for i in range(3))
    g00 = m00 * m00 + m10 * m10 + m20 * m20 - 1.0
    g11 = m01 * m01 + m11 * m11 + m21 * m21 - 1.0
    g22 = m02 * m02 + m12 * m12 + m22 * m22 - 1.0
    g01 = m00 * m01 + m10 * m11 + m20 * m21
    g02 = m00 * m02 + m10 * m12 + m20 * m22
    g12 = m01 * m02 + m11 * m12 + m21 * m22
    err = np.max(np.abs(np.stack([g00, g11, g22, g01, g02, g12], axis=-1)), axis=-1)
    det = m00 * (m11 * m22 - m12 * m21) - m01 * (m10 * m22 - m12 * m20) + m02 * (m10 * m21 - m11 * m20)
    bad = (err > tol) | (det <= 0.0)
    if np.any(bad):
        idx = tuple(int(i) for i in np.argwhere(bad)[0]) if bad.ndim else ()
        raise ShapeError(
            f"{field}: at index {idx} is not a rotation matrix (det {float(np.asarray(det)[idx]):.6g}, "
            f"max |M^T M - I| = {float(np.asarray(err)[idx]):.3g}); a rotation needs det +1 and "
            f"orthonormal columns (drift up to {tol:g} is accepted)"
        )
    return err


def orthonormalize_matrix(m, tol: float = 0.1) -> np.ndarray:
    """The nearest proper rotation matrix (polar decomposition by SVD).

    Products of many rotation matrices drift away from orthonormality; this projects them back.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)
        Approximately orthonormal matrices with positive determinant.
    tol : float, optional
        Largest accepted ``max |m^T m - I|``; beyond it the input is not "a drifting rotation"
        and :class:`ShapeError` is raised.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``U V^T`` from ``m = U S V^T``, the orthonormal matrix closest to ``m`` in Frobenius norm.
    """
    m = check_shape(m, (3, 3), "matrix")
    _matrix_drift(m, tol)
    u, _, vt = np.linalg.svd(m)
    return u @ vt


def quat_from_matrix(m, orthonormalize: bool = True) -> np.ndarray:
    """Unit quaternions (canonical, ``w >= 0``) from rotation matrices.

    Parameters
    ----------
    m : array_like, shape (..., 3, 3)
        Rotation matrices (active: ``m @ v`` rotates ``v``).
    orthonormalize : bool, optional
        Project drifting matrices (``max |m^T m - I| > 1e-12``) onto the nearest rotation first
        (:func:`orthonormalize_matrix`; drift up to 0.1 is repaired). Matrices already orthonormal
        to rounding skip the SVD. With False the input must be a rotation within 1e-6.

    Returns
    -------
    ndarray, shape (..., 4)

    Notes
    -----
    Shepperd's method: the quaternion component of largest magnitude is found from the trace and
    diagonal and the other three from off-diagonal sums / differences, which is well conditioned
    for every rotation (no division by a small number).
    """
    m = check_shape(m, (3, 3), "matrix")
    err = _matrix_drift(m, 0.1 if orthonormalize else 1e-6)
    if orthonormalize and np.any(err > 1e-12):
        drift = err > 1e-12
        m = m.copy()
        u, _, vt = np.linalg.svd(m[drift])
        m[drift] = u @ vt
    m00, m01, m02 = m[..., 0, 0], m[..., 0, 1], m[..., 0, 2]
    m10, m11, m12 = m[..., 1, 0], m[..., 1, 1], m[..., 1, 2]
    m20, m21, m22 = m[..., 2, 0], m[..., 2, 1], m[..., 2, 2]
    # 4 |q_k|^2 for k = w, x, y, z; the largest is the pivot.
    d = np.stack([1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], axis=-1)
    k = np.argmax(d, axis=-1)
    s = np.sqrt(np.maximum(np.take_along_axis(d, k[..., None], axis=-1)[..., 0], 1e-300))  # 2 |q_k|
    a, b, c = m21 - m12, m02 - m20, m10 - m01  # 4 w x, 4 w y, 4 w z
    e, f, g = m01 + m10, m02 + m20, m12 + m21  # 4 x y, 4 x z, 4 y z
    cand = np.stack(
        [
            np.stack([s * s, a, b, c], axis=-1),
            np.stack([a, s * s, e, f], axis=-1),
            np.stack([b, e, s * s, g], axis=-1),
            np.stack([c, f, g, s * s], axis=-1),
        ],
        axis=-2,
    )  # row k holds 4 q_k q (each component times 4 q_k)
    q = np.take_along_axis(cand, k[..., None, None], axis=-2)[..., 0, :]
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return quat_canonical(q)


def skew(v) -> np.ndarray:
    """Cross-product matrices: ``skew(a) @ b == cross(a, b)``, (..., 3) -> (..., 3, 3)."""
    a = np.asarray(v, dtype=np.float64)
    z = np.zeros(a.shape[:-1])
    return np.stack([np.stack([z, -a[..., 2], a[..., 1]], -1),
                     np.stack([a[..., 2], z, -a[..., 0]], -1),
                     np.stack([-a[..., 1], a[..., 0], z], -1)], -2)


def matrix_from_quat(q) -> np.ndarray:
    """Rotation matrices of unit quaternions, (..., 4) -> (..., 3, 3) (active: ``R @ v``)."""
    q = check_unit_quat(q)
    w, x, y, z = np.moveaxis(q, -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    m = np.stack(
        [
            1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
            2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
            2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy),
        ],
        axis=-1,
    )
    return m.reshape(q.shape[:-1] + (3, 3))


# --------------------------------------------------------------------------------------------
# scipy boundary (the only place that reorders components)
# --------------------------------------------------------------------------------------------


def as_scipy(q) -> Rotation:
    """A :class:`scipy.spatial.transform.Rotation` from unit quaternions (w, x, y, z).

    Parameters
    ----------
    q : array_like, shape (4,) or (N, 4)
        Leading dimensions beyond one are flattened (older scipy holds 1-D stacks only).

    Returns
    -------
    scipy.spatial.transform.Rotation
        A single rotation for shape (4,), else a stack of ``prod(leading)`` rotations.
    """
    from scipy.spatial.transform import Rotation

    q = check_unit_quat(q)
    xyzw = to_xyzw(q)
    return Rotation.from_quat(xyzw if q.ndim == 1 else xyzw.reshape(-1, 4))


def from_scipy(r: Rotation) -> np.ndarray:
    """Quaternions (w, x, y, z) of a scipy ``Rotation``: shape (4,) or (N, 4)."""
    return from_xyzw(np.asarray(r.as_quat(), dtype=np.float64))


def to_xyzw(q) -> np.ndarray:
    """Reorder (..., 4) scalar-first (w, x, y, z) to scalar-last (x, y, z, w) (scipy, glTF, USD).

    No normalisation: quaternion *derivatives* (glTF cubic-spline tangents) cross this
    boundary too.
    """
    q = check_shape(q, (4,), "q")
    return q[..., [1, 2, 3, 0]]


def from_xyzw(q) -> np.ndarray:
    """Reorder (..., 4) scalar-last (x, y, z, w) to scalar-first (w, x, y, z); no normalisation."""
    q = check_shape(q, (4,), "q")
    return q[..., [3, 0, 1, 2]]


# --------------------------------------------------------------------------------------------
# Euler angles
# --------------------------------------------------------------------------------------------


def quat_from_euler(angles, order: str, degrees: bool = False) -> np.ndarray:
    """Unit quaternions from Euler angles.

    Parameters
    ----------
    angles : array_like, shape (..., 3)
        The three angles, in the order named by ``order``.
    order : str
        One of the 12 sequences; upper case (``"XYZ"``) = intrinsic (each rotation about the axes
        of the already-rotated frame), lower case (``"xyz"``) = extrinsic (about the fixed world
        axes: "fixed angles"), exactly as scipy. ``"XYZ"`` gives ``Rx(a) Ry(b) Rz(c)``;
        ``"xyz"`` gives ``Rz(c) Ry(b) Rx(a)``. An intrinsic order equals the reversed extrinsic.
    degrees : bool, optional
        Angles in degrees instead of radians.

    Returns
    -------
    ndarray, shape (..., 4)
        Canonical (``w >= 0``) unit quaternions.
    """
    order = _check_order(order)
    angles = _vec3(angles, "angles")
    shape = angles.shape[:-1]
    from scipy.spatial.transform import Rotation

    q = from_scipy(Rotation.from_euler(order, angles.reshape(-1, 3), degrees=degrees))
    return quat_canonical(q.reshape(shape + (4,)))


def euler_from_quat(q, order: str, degrees: bool = False) -> np.ndarray:
    """Euler angles of unit quaternions.

    Ranges (scipy's): first and third angle in (-pi, pi]; the middle angle in [-pi/2, pi/2] for
    the Tait-Bryan orders (three different axes) and in [0, pi] for the proper orders (first axis
    repeated).

    Gimbal lock: when the middle angle is within :data:`GIMBAL_LOCK_TOLERANCE` of its singular
    value (+-pi/2 Tait-Bryan, 0 or pi proper) only the sum or difference of the outer angles is
    determined. The choice is deterministic: the **third angle is set to 0** and the whole
    remaining rotation goes into the first angle, so ``quat_from_euler`` of the result still
    reproduces ``q``. (No warning is emitted; ask :func:`gimbal_lock_distance` if it matters.)

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.
    order : str
        See :func:`quat_from_euler`.
    degrees : bool, optional
        Return degrees instead of radians.

    Returns
    -------
    ndarray, shape (..., 3)
    """
    order = _check_order(order)
    r = as_scipy(q)
    shape = np.shape(q)[:-1]
    with warnings.catch_warnings():
        # scipy warns at gimbal lock; our documented convention is the same choice, silently.
        warnings.simplefilter("ignore", UserWarning)
        e = r.as_euler(order, degrees=degrees)
    return np.asarray(e, dtype=np.float64).reshape(shape + (3,))


def gimbal_lock_distance(q, order: str) -> np.ndarray:
    """How far (radians) each rotation is from gimbal lock for an Euler order.

    Parameters
    ----------
    q : array_like, shape (..., 4)
        Unit quaternions.
    order : str
        One of :data:`EULER_ORDERS`.

    Returns
    -------
    ndarray, shape (...)
        The middle angle's distance from its singular value: ``pi/2 - |b|`` for Tait-Bryan orders,
        ``min(b, pi - b)`` for proper orders. 0 means locked (one degree of freedom lost);
        ``pi/2`` is as far from lock as possible.
    """
    order = _check_order(order)
    b = euler_from_quat(q, order)[..., 1]
    if order[0].lower() == order[2].lower():
        return np.minimum(np.abs(b), np.pi - np.abs(b))
    return np.pi / 2 - np.abs(b)


def is_gimbal_locked(q, order: str, tol: float = GIMBAL_LOCK_TOLERANCE) -> np.ndarray:
    """True where :func:`gimbal_lock_distance` is below ``tol`` radians, shape (...)."""
    return gimbal_lock_distance(q, order) < tol


# --------------------------------------------------------------------------------------------
# interpolation
# --------------------------------------------------------------------------------------------


def _interp_param(u, field: str = "u") -> np.ndarray:
    return check_finite(u, field)


def slerp(q0, q1, u, shortest: bool = True) -> np.ndarray:
    """Spherical linear interpolation between unit quaternions.

    ``slerp(q0, q1, u) = sin((1-u)t)/sin t q0 + sin(ut)/sin t q1`` with ``cos t = q0 . q1``: a
    constant angular speed along the great circle, ``q0`` at ``u = 0`` and ``q1`` at ``u = 1``
    (``u`` outside [0, 1] extrapolates along the same circle).

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Unit quaternions; leading dimensions broadcast.
    u : array_like, shape (...)
        Interpolation parameters; broadcast against the quaternions' leading dimensions (so a
        pair of (4,) quaternions and a (N,) ``u`` give (N, 4)).
    shortest : bool, optional
        Negate ``q1`` where ``q0 . q1 < 0`` so the path is the short one (the same rotation
        either way; without it the interpolation may turn by more than pi).

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions, computed as ``cos(u t) q0 + sin(u t) e`` (``e`` the unit tangent at
        ``q0`` toward ``q1``), which is well conditioned for every angle: equal keys give
        ``q0``, and with ``shortest=False`` nearly opposite keys turn smoothly the long way
        round; exactly opposite keys (``q1 = -q0``, a full turn) turn about ``q0``'s local x axis.
    """
    q0 = check_unit_quat(q0, "q0")
    q1 = check_unit_quat(q1, "q1")
    u = _interp_param(u)
    _broadcast("slerp", q0=q0.shape[:-1], q1=q1.shape[:-1], u=u.shape)
    d = np.einsum("...i,...i->...", q0, q1)
    if shortest:
        # Flip q1 into q0's hemisphere with a (..., 1) sign: cheaper than a where on (..., 4).
        sign = np.where(d < 0.0, -1.0, 1.0)
        q1 = q1 * sign[..., None]
        d = d * sign
    # q1 = cos(t) q0 + sin(t) e with e the unit tangent at q0 toward q1; then
    # slerp = cos(u t) q0 + sin(u t) e. Unlike sin((1-u)t)/sin(t), this stays well conditioned
    # as t -> pi (nearly opposite keys with shortest=False: no 0/0, no snap through zero).
    perp = q1 - d[..., None] * q0
    sn = _norm(perp)
    if np.any(sn < 1e-6):
        # Nearly (anti)parallel keys: perp is small and its rounding along q0 is not; a second
        # Gram-Schmidt pass keeps the tangent perpendicular to q0 (and the result unit).
        perp = perp - np.einsum("...i,...i->...", perp, q0)[..., None] * q0
        sn = _norm(perp)
    # atan2 of sine and cosine: accurate near 0 and near pi (arccos(d) is not).
    t = np.arctan2(sn, d)
    # below a few ulps perp is rounding alone and names no direction
    tiny = sn < 4e-16
    if np.any(tiny):
        # No direction to go: q1 = q0 (nothing to turn) or q1 = -q0 exactly (a full turn, any
        # great circle will do). Take a fixed tangent, q0 (0, 1, 0, 0): a turn about q0's local x
        # axis (deterministic, so the same keys always give the same in-betweens).
        fixed = np.stack([-q0[..., 1], q0[..., 0], q0[..., 3], -q0[..., 2]], axis=-1)
        fixed = np.broadcast_to(fixed, np.broadcast_shapes(fixed.shape, perp.shape))
        e = np.where(tiny[..., None], fixed, perp / np.where(tiny, 1.0, sn)[..., None])
        ut = u * t
        out = q0 * np.cos(ut)[..., None]
        return out + e * np.sin(ut)[..., None]
    ut = u * t
    out = q0 * np.cos(ut)[..., None]
    # e = perp / sn folded into one (..., 1) factor; not in place: q0 may broadcast smaller
    return out + perp * (np.sin(ut) / sn)[..., None]


def nlerp(q0, q1, u, shortest: bool = True) -> np.ndarray:
    """Normalised linear interpolation (cheap, not constant speed), same shapes as :func:`slerp`."""
    q0 = check_unit_quat(q0, "q0")
    q1 = check_unit_quat(q1, "q1")
    u = _interp_param(u)
    _broadcast("nlerp", q0=q0.shape[:-1], q1=q1.shape[:-1], u=u.shape)
    u = u[..., None]
    if shortest:
        q1 = np.where(np.sum(q0 * q1, axis=-1, keepdims=True) < 0.0, -q1, q1)
    out = (1.0 - u) * q0 + u * q1
    n = np.linalg.norm(out, axis=-1, keepdims=True)
    if np.any(n < 1e-12):
        raise ShapeError("nlerp: the interpolated quaternion passed through zero (opposite keys with shortest=False)")
    return out / n


def squad_control_points(keys, closed: bool = False) -> np.ndarray:
    """Shoemake's inner control quaternions (the s_i) for a key sequence.

    ``s_i = q_i exp(-(log(q_i* q_{i+1}) + log(q_i* q_{i-1})) / 4)``, computed after sign-aligning
    the sequence (:func:`quat_continuous`). At the ends of an open sequence the missing neighbour
    is taken equal to the end key, which reduces to ``s_0 = q_0`` style tangents (zero angular
    velocity change at the end, the usual choice).

    Parameters
    ----------
    keys : array_like, shape (..., N, 4)
        Unit key quaternions, N >= 1, in time order.
    closed : bool, optional
        Treat the sequence as a loop (the neighbour of the last key is the first).

    Returns
    -------
    ndarray, shape (..., N, 4)
        The control points, sign-consistent with the (aligned) keys. Use them with the aligned
        keys (``quat_continuous(keys)``) in :func:`squad`.
    """
    q = quat_continuous(check_unit_quat(keys, "keys"))
    if q.ndim < 2:
        raise ShapeError(f"keys: shape {q.shape} is not (..., N, 4)")
    if closed:
        prev = np.roll(q, 1, axis=-2)
        nxt = np.roll(q, -1, axis=-2)
    else:
        prev = np.concatenate([q[..., :1, :], q[..., :-1, :]], axis=-2)
        nxt = np.concatenate([q[..., 1:, :], q[..., -1:, :]], axis=-2)
    inv = quat_conjugate(q)

    def rel(n):
        r = quat_multiply(inv, n)
        # Sign-align each relative rotation to the short way (matters for closed loops' wrap).
        return np.where(r[..., :1] < 0.0, -r, r)

    t = -(quat_log(rel(nxt)) + quat_log(rel(prev))) / 4.0
    return quat_multiply(q, quat_exp(t))


def squad(q0, q1, s0, s1, u) -> np.ndarray:
    """Spherical cubic (Shoemake's squad) between ``q0`` and ``q1`` with inner controls ``s0, s1``.

    ``squad = slerp(slerp(q0, q1, u), slerp(s0, s1, u), 2u(1-u))``. Passes through ``q0`` at
    ``u = 0`` and ``q1`` at ``u = 1``; with controls from :func:`squad_control_points` the curve is
    C1 across keys for uniformly spaced key times.

    Parameters
    ----------
    q0, q1, s0, s1 : array_like, shape (..., 4)
        Unit quaternions (keys and their control points), sign-aligned with each other; the
        inner slerps do not flip signs (doing so would break the cubic's tangents).
    u : array_like, shape (...)
        Parameters in [0, 1]; broadcast as in :func:`slerp`.

    Returns
    -------
    ndarray, shape (..., 4)
    """
    u = _interp_param(u)
    a = slerp(q0, q1, u, shortest=False)
    b = slerp(s0, s1, u, shortest=False)
    return slerp(a, b, 2.0 * u * (1.0 - u), shortest=False)


def quat_bezier(controls, u) -> np.ndarray:
    """Quaternion Bezier curve by spherical de Casteljau (Shoemake 1985): slerp in place of lerp.

    Parameters
    ----------
    controls : array_like, shape (..., n+1, 4)
        Unit control quaternions of a degree-n curve (n >= 1), sign-aligned (the curve follows
        the signs it is given; no short-path flips, which would break the construction).
    u : array_like, shape (...)
        Parameters in [0, 1]; broadcast against ``controls``' leading dimensions.

    Returns
    -------
    ndarray, shape (..., 4)
        ``controls[..., 0, :]`` at ``u = 0``, ``controls[..., -1, :]`` at ``u = 1``.
    """
    p = check_unit_quat(controls, "controls")
    if p.ndim < 2 or p.shape[-2] < 2:
        raise ShapeError(f"controls: shape {p.shape} is not (..., n+1, 4) with n >= 1")
    u = _interp_param(u)[..., None]
    # One de Casteljau level per degree: a loop over the degree (3 for cubic), never over samples.
    while p.shape[-2] > 1:
        p = slerp(p[..., :-1, :], p[..., 1:, :], u, shortest=False)
    return p[..., 0, :]


def quat_bezier_control_points(keys) -> tuple[np.ndarray, np.ndarray]:
    """Inner Bezier control quaternions from neighbouring keys (Shoemake 1985).

    With ``double(p, q) = 2 (p . q) q - p`` (reflect p through q) and ``bisect(p, q) = (p + q)/|p + q|``,
    the direction out of key n is ``a_n = bisect(double(q_{n-1}, q_n), q_{n+1})``, the quaternion
    analogue of a Catmull-Rom tangent; the out-handle sits a third of the way from ``q_n`` toward it
    and the in-handle is its reflection through ``q_n``, so the curve is C1 at every key (for
    uniform key spacing). A missing neighbour at an open end is mirrored (``q_{-1} = double(q_1, q_0)``).

    Parameters
    ----------
    keys : array_like, shape (..., N, 4)
        Unit keys in time order, N >= 2 (sign-aligned here with :func:`quat_continuous`).

    Returns
    -------
    out_handles, in_handles : ndarray, shape (..., N, 4)
        Segment n -> n+1 is ``quat_bezier([q_n, out_handles[n], in_handles[n+1], q_{n+1}], u)``
        with ``q = quat_continuous(keys)``.
    """
    q = quat_continuous(check_unit_quat(keys, "keys"))
    if q.ndim < 2 or q.shape[-2] < 2:
        raise ShapeError(f"keys: shape {q.shape} is not (..., N, 4) with N >= 2")

    def double(p, r):
        return 2.0 * np.sum(p * r, axis=-1, keepdims=True) * r - p

    first = double(q[..., 1:2, :], q[..., 0:1, :])
    last = double(q[..., -2:-1, :], q[..., -1:, :])
    prev = np.concatenate([first, q[..., :-1, :]], axis=-2)
    nxt = np.concatenate([q[..., 1:, :], last], axis=-2)
    a = double(prev, q) + nxt
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    out_h = slerp(q, a, 1.0 / 3.0, shortest=False)
    in_h = double(out_h, q)
    return out_h, in_h / np.linalg.norm(in_h, axis=-1, keepdims=True)


def quat_from_two_vectors(a, b) -> np.ndarray:
    """The shortest rotation turning direction ``a`` onto direction ``b``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3)
        Non-zero vectors (only their directions matter); leading dimensions broadcast.

    Returns
    -------
    ndarray, shape (..., 4)
        Unit quaternions with ``quat_rotate(q, a/|a|) == b/|b|``. For opposite vectors the turn
        is by pi about a deterministic perpendicular of ``a``.
    """
    a = _vec3(a, "a")
    b = _vec3(b, "b")
    with np.errstate(over="ignore"):
        na = _safe_norm(a)[..., None]
        nb = _safe_norm(b)[..., None]
    if np.any(na < 1e-12) or np.any(nb < 1e-12):
        raise ShapeError("quat_from_two_vectors: zero vector; both directions must be non-zero 3-vectors")
    # directions with the largest component divided out first: |a| of components near 1e308 overflows
    a, b = np.broadcast_arrays(_unit_rows(a), _unit_rows(b))
    # Half-way quaternion: (1 + a.b, a x b) normalised; degenerate only for opposite vectors.
    w = 1.0 + np.sum(a * b, axis=-1, keepdims=True)
    v = np.cross(a, b)
    e = np.eye(3)[np.argmin(np.abs(a), axis=-1)]
    perp = np.cross(a, e)
    opposite = w < 1e-12
    q = np.where(opposite, np.concatenate([np.zeros_like(w), perp], axis=-1), np.concatenate([w, v], axis=-1))
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _rotate_about(v, axis, angle):
    """Rodrigues: rotate vectors v (..., 3) about unit axes (..., 3) by angles (...)."""
    c = np.cos(angle)[..., None]
    s = np.sin(angle)[..., None]
    dot = np.sum(axis * v, axis=-1, keepdims=True)
    return v * c + np.cross(axis, v) * s + axis * dot * (1.0 - c)


def axis_angle_inbetween(axis0, angle0, axis1, angle1, u):
    """The classic axis-angle in-betweening (Parent): turn the axis, interpolate the angle.

    The in-between axis is ``axis0`` rotated by ``u * phi`` about ``axis0 x axis1`` (``phi`` the
    angle between the two axes), and the in-between angle is ``(1-u) angle0 + u angle1``. Unlike
    slerp this is not the shortest path and not constant speed; it is here so users can compare.

    Parameters
    ----------
    axis0, axis1 : array_like, shape (..., 3)
        Non-zero rotation axes (normalised here).
    angle0, angle1 : array_like, shape (...)
        Rotation angles in radians.
    u : array_like, shape (...)
        Parameters; all leading dimensions broadcast.

    Returns
    -------
    axis : ndarray, shape (..., 3)
        Unit in-between axes. For antiparallel axes the turn is about a deterministic
        perpendicular (``axis0`` crossed with the coordinate axis least aligned with it).
    angle : ndarray, shape (...)
    """
    a0 = _vec3(axis0, "axis0")
    a1 = _vec3(axis1, "axis1")
    for name, a in (("axis0", a0), ("axis1", a1)):
        n = np.linalg.norm(a, axis=-1)
        if np.any(n < 1e-12):
            raise ShapeError(f"{name}: zero rotation axis; an axis must be a non-zero 3-vector")
    a0 = a0 / np.linalg.norm(a0, axis=-1, keepdims=True)
    a1 = a1 / np.linalg.norm(a1, axis=-1, keepdims=True)
    th0 = check_finite(angle0, "angle0")
    th1 = check_finite(angle1, "angle1")
    u = _interp_param(u)
    c = np.cross(a0, a1)
    sn = np.linalg.norm(c, axis=-1)
    phi = np.arctan2(sn, np.sum(a0 * a1, axis=-1))
    # Fallback perpendicular for (anti)parallel axes: a0 x (least-aligned coordinate axis).
    e = np.eye(3)[np.argmin(np.abs(a0), axis=-1)]
    perp = np.cross(a0, e)
    perp = perp / np.linalg.norm(perp, axis=-1, keepdims=True)
    n = np.where((sn < 1e-12)[..., None], perp, c / np.where(sn < 1e-12, 1.0, sn)[..., None])
    axis = _rotate_about(a0, n, u * phi)
    angle = (1.0 - u) * th0 + u * th1
    axis, angle = np.broadcast_arrays(axis, angle[..., None])
    return axis / np.linalg.norm(axis, axis=-1, keepdims=True), angle[..., 0]


def quat_axis_angle_inbetween(q0, q1, u) -> np.ndarray:
    """:func:`axis_angle_inbetween` on quaternions: decompose, in-between, recompose.

    Parameters
    ----------
    q0, q1 : array_like, shape (..., 4)
        Unit quaternions (canonicalised, so angles lie in [0, pi]).
    u : array_like, shape (...)

    Returns
    -------
    ndarray, shape (..., 4)
        Equals ``q0`` at ``u = 0`` and ``q1`` at ``u = 1``.
    """
    ax0, th0 = axis_angle_from_quat(q0)
    ax1, th1 = axis_angle_from_quat(q1)
    axis, angle = axis_angle_inbetween(ax0, th0, ax1, th1, u)
    return quat_from_axis_angle(axis, angle)
