"""Rotation channels: quaternion keys interpolated on the sphere (slerp, squad, quaternion Bezier).

Component-wise interpolation of Euler angles or of quaternion components is what makes keyed
rotations swing through unnatural orientations; a :class:`RotationChannel` interpolates unit
quaternions ``(w, x, y, z)`` with the functions of :mod:`kinematics.rotations`:

* ``constant``: hold the key's rotation;
* ``slerp`` (alias ``linear``): constant angular speed along the shortest arc;
* the easing names (``quad_in_out``, ``sinusoidal``, ...): slerp with the eased parameter;
* ``squad``: Shoemake's spherical cubic through the keys (C1 for uniformly spaced keys);
* ``bezier``: quaternion Bezier by spherical de Casteljau, control points from the
  neighbouring keys (Shoemake 1985).

Keys are sign-aligned at construction (each key is negated if it lies in the opposite hemisphere
of its predecessor), so no segment spins the long way round.

Examples
--------
>>> import numpy as np
>>> from kinematics.curves import Key
>>> from kinematics.rotation_channel import RotationChannel
>>> from kinematics.rotations import quat_from_axis_angle
>>> q1 = quat_from_axis_angle([0, 0, 1], np.pi / 2)
>>> ch = RotationChannel([Key(0.0, [1, 0, 0, 0], "slerp"), Key(1.0, q1)])
>>> np.round(ch(0.5), 6)
array([0.92388 , 0.      , 0.      , 0.382683])
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from kinematics import rotations as rot
from kinematics import validate
from kinematics.curves import (
    EXTRAPOLATION_CODES,
    as_key,
    check_increasing,
    map_times,
    parse_extrapolation,
)
from kinematics.easing import EASINGS
from kinematics.easing import ease_unchecked as _ease_raw
from kinematics.errors import KeyframeError, ShapeError, unknown_name
from kinematics.validate import check_finite

__all__ = ["RotationChannel", "ROTATION_INTERPOLATIONS"]

#: Valid interpolation names of a rotation channel.
ROTATION_INTERPOLATIONS: tuple[str, ...] = ("constant", "slerp", "linear", "squad", "bezier") + tuple(
    e for e in EASINGS if e != "linear")


def _mul(a, b):
    return rot.quat_multiply(a, b)


def _power(q, n):
    """``q^n`` for unit quaternions and real ``n`` (exp(n log q)); shapes broadcast."""
    return rot.quat_exp(np.asarray(n, dtype=np.float64)[..., None] * rot.quat_log(q))


class RotationChannel:
    """A keyframed rotation: unit quaternion keys, evaluated on the sphere.

    Parameters
    ----------
    keys : sequence of Key
        Keys whose values are unit quaternions ``(w, x, y, z)`` (norm within 1e-3 of 1; they are
        renormalised), strictly increasing in time. A key's ``interpolation`` (one of
        :data:`ROTATION_INTERPOLATIONS`) names the segment starting at it; easing parameters
        come from ``Key(easing=...)`` as for :class:`~kinematics.curves.Channel`.
    extrapolation : str or (str, str)
        ``constant``, ``linear`` (keep turning with the end angular velocity), ``cycle``,
        ``cycle_offset`` (each repeat adds the rotation ``q_last q_first^-1``) or ``mirror``.

    Raises
    ------
    KeyframeError
        Unsorted or duplicate times, no keys.
    ShapeError
        A value that is not a 4-vector, non-finite, zero or non-unit (naming the key index).
    UnknownNameError
        Unknown interpolation or extrapolation name.
    """

    def __init__(self, keys: Iterable, extrapolation="constant"):
        keys = [as_key(k, i) for i, k in enumerate(keys)]
        if not keys:
            raise KeyframeError("a RotationChannel needs at least one key, got none")
        self.keys = tuple(keys)
        self.extrapolation = parse_extrapolation(extrapolation)
        n = len(keys)
        t = np.empty(n)
        q = np.empty((n, 4))
        codes = np.empty(n, dtype=int)
        for i, k in enumerate(keys):
            try:
                t[i] = float(k.time)
            except (TypeError, ValueError):
                raise KeyframeError(f"key {i}: time {k.time!r} is not a number") from None
            if not np.isfinite(t[i]):
                raise KeyframeError(f"key {i}: time {t[i]} is not finite")
            v = validate.real_array(k.value, f"key {i} value")
            if v.shape != (4,):
                raise ShapeError(f"key {i}: rotation value shape {v.shape} is not (4,) (w, x, y, z)")
            q[i] = rot.check_unit_quat(v, f"key {i}")
            if not isinstance(k.interpolation, str):
                raise unknown_name("rotation interpolation", k.interpolation, ROTATION_INTERPOLATIONS, f"key {i}")
            name = "slerp" if k.interpolation == "linear" else k.interpolation
            if name not in ROTATION_INTERPOLATIONS:
                raise unknown_name("rotation interpolation", k.interpolation, ROTATION_INTERPOLATIONS, f"key {i}")
            k.validate(f"key {i}", ROTATION_INTERPOLATIONS)
            codes[i] = ROTATION_INTERPOLATIONS.index(name)
        check_increasing(t)
        self._t = t
        self._q = rot.quat_continuous(q)
        self._code = codes
        self._easing = [k.easing for k in keys]
        self._before = EXTRAPOLATION_CODES[self.extrapolation[0]]
        self._after = EXTRAPOLATION_CODES[self.extrapolation[1]]
        # The rotation one cycle adds (cycle_offset), as a left factor: q(t + T) = D q(t).
        self._cycle_delta = _mul(self._q[-1], rot.quat_conjugate(self._q[0]))
        if n >= 2:
            self._controls()

    # ------------------------------------------------------------------ construction
    def _neighbours(self):
        """Phantom neighbour keys before the first and after the last (sign-aligned)."""
        q = self._q
        d = self._cycle_delta
        before, after = self.extrapolation
        if before in ("cycle", "cycle_offset"):
            prev = _mul(rot.quat_conjugate(d), q[-2]) if before == "cycle_offset" else q[-2]
        elif before == "mirror":
            prev = q[1]
        else:
            prev = q[0]
        if after in ("cycle", "cycle_offset"):
            nxt = _mul(d, q[1]) if after == "cycle_offset" else q[1]
        elif after == "mirror":
            nxt = q[-2]
        else:
            nxt = q[-1]
        return _align(prev, q[0]), _align(nxt, q[-1])

    def _controls(self):
        q = self._q
        prev, nxt = self._neighbours()
        qp = np.vstack([prev, q[:-1]])
        qn = np.vstack([q[1:], nxt])
        inv = rot.quat_conjugate(q)

        def rel(other):
            r = _mul(inv, other)
            return np.where(r[:, :1] < 0.0, -r, r)

        # Shoemake's squad inner points s_i = q_i exp(-(log(q_i* q_{i+1}) + log(q_i* q_{i-1})) / 4).
        self._s = _mul(q, rot.quat_exp(-(rot.quat_log(rel(qn)) + rot.quat_log(rel(qp))) / 4.0))
        # Bezier handles: a_i = bisect(double(q_{i-1}, q_i), q_{i+1}), out = slerp(q_i, a_i, 1/3),
        # in = double(out, q_i) (Shoemake 1985) — the quaternion Catmull-Rom.
        qp = _align_rows(qp, q)
        qn = _align_rows(qn, q)
        a = _double(qp, q) + qn
        na = np.linalg.norm(a, axis=1, keepdims=True)
        # The bisector vanishes when the reflected previous key is opposite the next one: the
        # neighbours are the same rotation a half turn away (identity -> 180 deg -> identity).
        # The Catmull-Rom tangent there is zero, i.e. the handle is the key itself.
        flat = na[:, 0] < 1e-9
        a = np.where(flat[:, None], q, a / np.where(flat, 1.0, na[:, 0])[:, None])
        self._out = rot.slerp(q, a, np.full(len(q), 1.0 / 3.0), shortest=False)
        inh = _double(self._out, q)
        self._in = inh / np.linalg.norm(inh, axis=1, keepdims=True)

    # ------------------------------------------------------------------ evaluation
    @property
    def times(self) -> np.ndarray:
        """Key times, shape (N,), seconds."""
        return self._t.copy()

    @property
    def values(self) -> np.ndarray:
        """Sign-aligned unit key quaternions, shape (N, 4)."""
        return self._q.copy()

    def __len__(self) -> int:
        return int(self._t.shape[0])

    def __repr__(self) -> str:
        return f"RotationChannel({len(self)} keys, {self._t[0]:g}..{self._t[-1]:g} s, extrapolation={self.extrapolation})"

    def __call__(self, times) -> np.ndarray:
        """Evaluate at times.

        Parameters
        ----------
        times : float or array_like, shape (...)
            Seconds.

        Returns
        -------
        ndarray, shape (..., 4)
            Unit quaternions (w, x, y, z).
        """
        t = check_finite(times, "times")
        shape = t.shape
        t = t.ravel()
        if len(self._t) == 1:
            return np.broadcast_to(self._q[0], shape + (4,)).copy()
        tm, ncyc, _sign, linear, _outside = map_times(t, self._t[0], self._t[-1], self._before, self._after)
        q = self._inside(tm)
        if ncyc is not None:
            q = _mul(_power(self._cycle_delta, ncyc), q)
        if linear is not None:
            w = self._end_velocity(tm[linear])
            q[linear] = _mul(rot.quat_from_rotvec(w * (t[linear] - tm[linear])[:, None]), q[linear])
        return q.reshape(shape + (4,))

    def _inside(self, tm):
        t, q = self._t, self._q
        s = len(t) - 1
        idx = np.clip(np.searchsorted(t, tm, side="right") - 1, 0, s - 1)
        u = np.clip((tm - t[idx]) / (t[idx + 1] - t[idx]), 0.0, 1.0)
        code = self._code[idx]
        out = np.empty((tm.shape[0], 4))
        names = ROTATION_INTERPOLATIONS
        for c in np.unique(code):
            sel = code == c
            i, uu = idx[sel], u[sel]
            name = names[c]
            if name == "constant":
                out[sel] = np.where((tm[sel] >= t[-1])[:, None], q[-1], q[i])
            elif name == "squad":
                out[sel] = rot.squad(q[i], q[i + 1], self._s[i], _align_rows(self._s[i + 1], q[i + 1]), uu)
            elif name == "bezier":
                ctrl = np.stack([q[i], self._out[i], self._in[i + 1], q[i + 1]], axis=1)
                out[sel] = rot.quat_bezier(ctrl, uu)
            else:
                if name != "slerp":
                    # Eased slerp; the easing parameters of each segment's starting key.
                    f = np.empty_like(uu)
                    for j in np.unique(i):
                        m = i == j
                        f[m] = _ease_raw(name, uu[m], self._easing[j])
                    uu = np.where(uu >= 1.0, 1.0, np.where(uu <= 0.0, 0.0, f))
                out[sel] = rot.slerp(q[i], q[i + 1], uu, shortest=False)
        return out

    def angular_velocity(self, times, step: float = 1e-6) -> np.ndarray:
        """World-frame angular velocity by a central difference on the sphere.

        ``w = 2 log(q(t + h) q(t - h)*) / (2h)`` with ``h = step`` seconds (one-sided at the ends
        of the keyed range, so that constant extrapolation does not halve the end velocity).

        Parameters
        ----------
        times : array_like, shape (...)
            Seconds.
        step : float
            Difference step, seconds.

        Returns
        -------
        ndarray, shape (..., 3)
            Radians per second.
        """
        t = check_finite(times, "times")
        shape = t.shape
        t = t.ravel()
        lo = np.maximum(t - step, np.minimum(t, self._t[0])) if self._before == 0 else t - step
        hi = np.minimum(t + step, np.maximum(t, self._t[-1])) if self._after == 0 else t + step
        lo = np.where(hi - lo <= 0, t - step, lo)
        hi = np.where(hi - lo <= 0, t + step, hi)
        w = _difference(self(lo), self(hi), hi - lo)
        return w.reshape(shape + (3,))

    def _end_velocity(self, tm, step: float = 1e-6):
        """Angular velocity at key-range times, one-sided inside the range (linear extrapolation)."""
        lo = np.maximum(tm - step, self._t[0])
        hi = np.minimum(tm + step, self._t[-1])
        return _difference(self._eval_plain(lo), self._eval_plain(hi), hi - lo)

    def _eval_plain(self, t):
        if len(self._t) == 1:
            return np.broadcast_to(self._q[0], t.shape + (4,)).copy()
        tm, ncyc, _, _, _ = map_times(t, self._t[0], self._t[-1], self._before, self._after)
        q = self._inside(tm)
        if ncyc is not None:
            q = _mul(_power(self._cycle_delta, ncyc), q)
        return q


def _difference(qa, qb, dt):
    """World angular velocity turning qa into qb in dt seconds: 2 log(qb qa*) / dt, (n, 3)."""
    r = _mul(qb, rot.quat_conjugate(qa))
    r = np.where(r[:, :1] < 0, -r, r)
    return 2.0 * rot.quat_log(r) / dt[:, None]


def _double(p, q):
    """Reflect p through q on the sphere: ``2 (p . q) q - p``."""
    return 2.0 * np.sum(p * q, axis=-1, keepdims=True) * q - p


def _align(p, q):
    return -p if np.dot(p, q) < 0 else p


def _align_rows(p, q):
    return np.where(np.sum(p * q, axis=-1, keepdims=True) < 0, -p, p)
