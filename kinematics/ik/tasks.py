"""IK tasks: each gives an error vector and its Jacobian over the solved DOFs.

A task is a small object with one job (as in mink): it names a joint or site, holds a target, and
turns a model evaluation into ``(error (F, r), jacobian (F, r, k))`` with ``error = desired -
current`` so that a step ``dq`` with ``J dq = error`` removes it. Targets may carry a leading target
axis ``F`` (one row per independent solve); a target of shape (3,) is shared by every solve.

``level`` sets strict priority (0 is served first; a lower level only acts in the null space of the
ones above); ``weight`` weighs rows against the other tasks of the same level.
"""

from __future__ import annotations

import abc
import math
import weakref
from collections.abc import Mapping

import numpy as np

from .. import validate
from ..errors import ShapeError, SolverError, unknown_name
from ..rotations import check_unit_quat, matrix_from_quat
from ..validate import check_finite
from .model import KinematicModel, ModelState, matrix_from_wxyz

__all__ = [
    "Task",
    "Position",
    "Orientation",
    "Frame",
    "Aim",
    "Pin",
    "CenterOfMass",
    "Posture",
    "rotvec_from_matrix",
    "rotvec_one",
]

#: Default angular tolerance of an :class:`Aim` task (rad): 0.1 degree.
AIM_TOLERANCE = float(np.radians(0.1))


def rotvec_one(R: np.ndarray):
    """Rotation vector (3,) of one rotation matrix with scalar arithmetic; None near pi."""
    (r00, r01, r02), (r10, r11, r12), (r20, r21, r22) = R.tolist()
    c = max(-1.0, min(1.0, (r00 + r11 + r22 - 1.0) / 2.0))
    s = math.sqrt(max(1.0 - c * c, 0.0))
    if s < 1e-6:
        if c > 0:
            return np.array([r21 - r12, r02 - r20, r10 - r01]) * 0.5
        return None
    f = math.acos(c) / (2.0 * s)
    return np.array([(r21 - r12) * f, (r02 - r20) * f, (r10 - r01) * f])


def rotvec_from_matrix(R: np.ndarray) -> np.ndarray:
    """Rotation vectors (..., 3) of rotation matrices (..., 3, 3), robust up to pi."""
    R = np.asarray(R, dtype=float)
    if R.shape == (1, 3, 3):
        v = rotvec_one(R[0])
        if v is not None:
            return v[None]
    tr = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    cos = np.clip((tr - 1.0) / 2.0, -1.0, 1.0)
    ang = np.arccos(cos)
    v = np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0], R[..., 1, 0] - R[..., 0, 1]], -1)
    s = np.sqrt(np.maximum(1.0 - cos * cos, 0.0))
    small = s < 1e-6
    if not small.any():
        return v * (ang / (2.0 * s))[..., None]
    out = v * np.where(small, 0.5, ang / (2.0 * np.where(small, 1.0, s)))[..., None]
    # Near pi, v vanishes: take the axis from the symmetric part instead.
    near_pi = small & (cos < 0)
    if np.any(near_pi):
        Rp = R[near_pi]
        B = (Rp + np.swapaxes(Rp, -1, -2)) / 2.0 + np.eye(3)
        col = np.argmax(np.linalg.norm(B, axis=-2), axis=-1)
        axis = B[np.arange(len(B)), :, col]
        axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
        out[near_pi] = axis * ang[near_pi][..., None]
    return out


_FK_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _world_cached(skeleton, pose: np.ndarray) -> np.ndarray:
    """``skeleton.fk(pose)`` remembered for the last few poses of each skeleton: every pin of a
    reach reads the same start pose, and repeated reaches start from the same one."""
    try:
        cache = _FK_CACHE.setdefault(skeleton, {})
    except TypeError:  # not weak-referenceable
        return np.ascontiguousarray(skeleton.fk(pose), dtype=float)
    key = (pose.shape, pose.tobytes())
    W = cache.get(key)
    if W is None:
        if len(cache) > 8:
            cache.clear()
        W = cache[key] = np.ascontiguousarray(skeleton.fk(pose), dtype=float)
        W.flags.writeable = False  # shared by every later call with this pose
    return W


def _as_target(value, trailing, field) -> np.ndarray:
    if (type(value) is np.ndarray and value.dtype == np.float64 and value.ndim == len(trailing)
            and value.shape == trailing and np.isfinite(value).all()):
        return value  # the common case (a float (3,) target), as the checks below would return it
    arr = validate.real_array(value, field)
    n = len(trailing)
    if arr.ndim < n or tuple(arr.shape[arr.ndim - n:]) != tuple(trailing) or arr.ndim > n + 1:
        raise ShapeError(f"{field}: shape {arr.shape} is not {trailing} or (F, {', '.join(map(str, trailing))})")
    return check_finite(arr, field)


def _rows(arr: np.ndarray, rows, n_trail: int) -> np.ndarray:
    """Select target rows for the solves still running (a shared target broadcasts)."""
    if arr.ndim == n_trail or rows is None:
        return arr
    return arr[rows]


def _rotation_target(value, field) -> np.ndarray:
    arr = validate.real_array(value, field)
    if arr.shape[-1:] == (4,):
        if arr.ndim > 2:
            raise ShapeError(f"{field}: shape {arr.shape} is not (4,) or (F, 4)")
        # any non-zero quaternion names a rotation (the lenient form of the one check); a zero
        # one names none and is refused
        return matrix_from_quat(check_unit_quat(arr, field, tolerance=None))
    return _as_target(arr, (3, 3), field)


class Task(abc.ABC):
    """Base class: a named error with a Jacobian.

    Parameters
    ----------
    weight : float
        Row weight inside the task's level (> 0).
    level : int
        Priority level, 0 first.
    tolerance : float
        Residual below which the task counts as reached (metres or radians).
    name : str, optional
        Key of the task in ``IKResult.residuals``.
    """

    kind = "task"
    goal = True  # counts toward ``reached``
    inequality = False  # only acts while violated (rows are zero otherwise)

    def __init__(self, weight=1.0, level=0, tolerance=1e-4, name=None):
        if (type(weight) is float and 0.0 < weight < math.inf and type(level) is int and 0 <= level <= 1000
                and type(tolerance) is float and 0.0 <= tolerance <= math.inf):
            # plain in-range floats and ints (every task a reach builds): what the checks below
            # would return, without their per-call cost (a third of building a task)
            self.weight, self.level, self.tolerance = weight, level, tolerance
        else:
            cls = type(self).__name__
            with validate.as_error(SolverError):
                self.weight = validate.positive(weight, f"{cls}.weight")
                self.level = validate.count(level, f"{cls}.level", lo=0, hi=1000)
                # inf is a valid tolerance: a wish that is never "unreached" (Posture)
                self.tolerance = (float("inf") if tolerance == float("inf")
                                  else validate.positive(tolerance, f"{cls}.tolerance", allow_zero=True))
        self.name = name
        self.joints: list[int] = []

    # subclasses fill these
    def bind(self, skeleton, pose: np.ndarray) -> None:
        """Resolve names against ``skeleton``; ``pose`` (Fb, D) is the start pose."""

    @property
    def batch(self) -> int:
        """Number of independent targets this task carries (1 if shared)."""
        return 1

    @abc.abstractmethod
    def evaluate(self, model: KinematicModel, state: ModelState, rows=None):
        """Return ``(error (F, r), jacobian (F, r, k), residuals)``.

        ``error`` may be clamped (a bounded request per iteration); ``residuals`` maps a name
        suffix ('' for the main one, '.rotation' for a rotation part) to the true remaining error
        (F,) in metres / radians. Every concrete task defines this.
        """

    def residuals(self, model: KinematicModel, state: ModelState, rows=None) -> dict[str, np.ndarray]:
        """Residuals (F,) in metres / radians, keyed by name suffix ('' for the main one)."""
        return self.evaluate(model, state, rows)[2]

    @property
    def tolerances(self) -> dict[str, float]:
        return {"": self.tolerance}

    def _resolve_point(self, skeleton, joint, site, point, rotation=None):
        """(joint index, local point (3,), local rotation (3, 3)) of a joint/site reference."""
        if (joint is None) == (site is None):
            raise SolverError(f"{type(self).__name__}: give exactly one of joint= or site=")
        if site is not None:
            sites = skeleton.sites
            if site not in sites:
                raise unknown_name("site", site, list(sites), where=type(self).__name__)
            s = sites[site]
            j = _joint_index(skeleton, s.joint)
            off = np.asarray(s.offset, dtype=float)
            rot = _site_rotation(s)
            if point is not None:
                off = off + rot @ np.asarray(point, dtype=float)
            return j, off, rot
        j = _joint_index(skeleton, joint)
        off = np.zeros(3) if point is None else check_finite(point, f"{type(self).__name__}.point")
        rot = np.eye(3) if rotation is None else _rotation_target(rotation, "rotation")
        return j, off, rot

    def label(self, ref) -> str:
        return self.name or f"{self.kind}:{ref}"


_SITE_ROT: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _site_rotation(site) -> np.ndarray:
    """A site's rotation matrix, computed once per Site object."""
    try:
        R = _SITE_ROT.get(site)
    except TypeError:
        return matrix_from_wxyz(getattr(site, "rotation", (1.0, 0.0, 0.0, 0.0)))
    if R is None:
        R = _SITE_ROT[site] = matrix_from_wxyz(getattr(site, "rotation", (1.0, 0.0, 0.0, 0.0)))
        R.setflags(write=False)
    return R


def _joint_index(skeleton, joint) -> int:
    if isinstance(joint, (int, np.integer)):
        if not 0 <= int(joint) < len(skeleton.joints):
            raise SolverError(f"joint index {joint} out of range 0..{len(skeleton.joints) - 1}")
        return int(joint)
    joints = skeleton.joints
    try:
        got = _JOINT_NAMES.get(skeleton)
    except TypeError:  # not weak-referenceable
        got = None
    if got is None or got[0] != len(joints):
        index: dict = {}
        for i, j in enumerate(joints):
            index.setdefault(j.name, i)  # the first of a repeated name, as list.index
        got = (len(joints), index)
        try:
            _JOINT_NAMES[skeleton] = got
        except TypeError:
            pass
    try:
        found = got[1].get(joint)
    except TypeError:  # an unhashable value is no joint name
        found = None
    if found is None:
        raise unknown_name("joint", joint, list(got[1]))
    return found


#: skeleton -> (joint count, joint name -> index): every task bound to it looks its joint up
_JOINT_NAMES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class Position(Task):
    """Bring a point on a joint (or a site) to a target position.

    Parameters
    ----------
    target : array_like, shape (3,) or (F, 3)
        World position, metres.
    joint, site : str
        Exactly one: the joint carrying the point, or a site name.
    point : array_like, shape (3,), optional
        Point in the joint's (or site's) frame, metres.
    clamp : float
        Error clamping (Buss & Kim): at most this many metres are asked for per iteration.
    """

    kind = "position"

    def __init__(self, target, joint=None, site=None, point=None, weight=1.0, level=0,
                 tolerance=1e-4, clamp=0.5, name=None):
        super().__init__(weight, level, tolerance, name)
        self.target = _as_target(target, (3,), "Position.target")
        self._ref = (joint, site, point)
        self.clamp = float(clamp)

    def bind(self, skeleton, pose):
        joint, site, point = self._ref
        self.joint, self.point, _ = self._resolve_point(skeleton, joint, site, point)
        self.joints = [self.joint]
        self.name = self.label(site or joint)

    @property
    def batch(self):
        return self.target.shape[0] if self.target.ndim == 2 else 1

    def current(self, model, state):
        return model.point_jacobian(state, self.joint, self.point)

    def evaluate(self, model, state, rows=None):
        x, Jv, _ = self.current(model, state)
        e = _rows(self.target, rows, 1) - x
        n = np.sqrt(np.einsum("fi,fi->f", e, e))
        if np.any(n > self.clamp):
            e = e * np.minimum(1.0, self.clamp / np.maximum(n, 1e-300))[:, None]
        return e, Jv, {"": n}


class Orientation(Task):
    """Turn a joint's (or site's) frame to a target world orientation.

    Parameters
    ----------
    target : array_like, shape (4,) / (F, 4) wxyz quaternion or (3, 3) / (F, 3, 3) matrix
    joint, site : str
        Exactly one.
    rotation : array_like, optional
        Extra local rotation (wxyz or matrix) of the controlled frame in the joint frame.
    clamp : float
        Error clamping, radians per iteration.
    """

    kind = "orientation"

    def __init__(self, target, joint=None, site=None, rotation=None, weight=1.0, level=0,
                 tolerance=1e-3, clamp=0.6, name=None):
        super().__init__(weight, level, tolerance, name)
        self.target = _rotation_target(target, "Orientation.target")
        self._ref = (joint, site, rotation)
        self.clamp = float(clamp)

    def bind(self, skeleton, pose):
        joint, site, rotation = self._ref
        self.joint, _, self.rot = self._resolve_point(skeleton, joint, site, None, rotation)
        self.joints = [self.joint]
        self.name = self.label(site or joint)

    @property
    def batch(self):
        return self.target.shape[0] if self.target.ndim == 3 else 1

    def _error(self, model, state, rows):
        R = model.rotation(state, self.joint) @ self.rot
        T = _rows(self.target, rows, 2)
        return rotvec_from_matrix(T @ np.swapaxes(R, -1, -2))

    def evaluate(self, model, state, rows=None):
        _, _, Jw = model.point_jacobian(state, self.joint, np.zeros(3))
        e = self._error(model, state, rows)
        e = np.broadcast_to(e, (Jw.shape[0], 3))
        n = np.linalg.norm(e, axis=-1)
        ce = e * np.minimum(1.0, self.clamp / np.maximum(n, 1e-300))[:, None]
        return ce, Jw, {"": n}


class Frame(Task):
    """Position and orientation together (6 rows): a point on a joint/site to a target pose.

    Parameters
    ----------
    position : array_like, shape (3,) or (F, 3)
    orientation : array_like, wxyz (4,) / (F, 4) or matrix (3, 3) / (F, 3, 3)
    joint, site, point : as :class:`Position`.
    rotation_weight : float
        Weight of the three rotation rows relative to the position rows (metres per radian).
    """

    kind = "frame"

    def __init__(self, position, orientation, joint=None, site=None, point=None, weight=1.0,
                 level=0, tolerance=1e-4, rotation_tolerance=1e-3, rotation_weight=0.3, name=None):
        super().__init__(weight, level, tolerance, name)
        self.pos = Position(position, joint, site, point, tolerance=tolerance)
        self.ori = Orientation(orientation, joint, site, tolerance=rotation_tolerance)
        self.rotation_weight = float(rotation_weight)
        self._label = site or joint

    def bind(self, skeleton, pose):
        self.pos.bind(skeleton, pose)
        self.ori.bind(skeleton, pose)
        self.joints = [self.pos.joint]
        self.name = self.label(self._label)

    @property
    def batch(self):
        return max(self.pos.batch, self.ori.batch)

    def evaluate(self, model, state, rows=None):
        pos, ori = self.pos, self.ori
        x, Jv, Jw = model.point_jacobian(state, pos.joint, pos.point)
        e1 = _rows(pos.target, rows, 1) - x
        n1 = np.sqrt(np.einsum("fi,fi->f", e1, e1))
        if np.any(n1 > pos.clamp):
            e1 = e1 * np.minimum(1.0, pos.clamp / np.maximum(n1, 1e-300))[:, None]
        R = state.rot[:, model.ext(ori.joint)] @ ori.rot
        e2 = rotvec_from_matrix(_rows(ori.target, rows, 2) @ np.swapaxes(R, -1, -2))
        if e2.shape != e1.shape:
            e2 = np.broadcast_to(e2, e1.shape)
        n2 = np.sqrt(np.einsum("fi,fi->f", e2, e2))
        if np.any(n2 > ori.clamp):
            e2 = e2 * np.minimum(1.0, ori.clamp / np.maximum(n2, 1e-300))[:, None]
        w = self.rotation_weight
        return (np.concatenate([e1, w * e2], -1), np.concatenate([Jv, w * Jw], -2),
                {"": n1, ".rotation": n2})

    @property
    def tolerances(self):
        return {"": self.pos.tolerance, ".rotation": self.ori.tolerance}


class Pin(Frame):
    """Hold a point (and by default its frame) where it is in the start pose: planted feet.

    Parameters
    ----------
    joint, site, point : as :class:`Position`.
    orientation : bool
        Also hold the frame's orientation (a planted foot does not roll).
    """

    kind = "pin"

    def __init__(self, joint=None, site=None, point=None, orientation=True, weight=1.0, level=0,
                 tolerance=1e-5, rotation_tolerance=1e-4, name=None):
        Task.__init__(self, weight, level, tolerance, name)
        self._pin_ref = (joint, site, point)
        self.orient = bool(orientation)
        self.rotation_weight = 1.0
        self._rt = rotation_tolerance
        self._label = site or joint

    def bind(self, skeleton, pose):
        joint, site, point = self._pin_ref
        j, off, rot = self._resolve_point(skeleton, joint, site, point)
        W = _world_cached(skeleton, np.atleast_2d(pose))[:, j]  # (Fb, 4, 4)
        x = W[:, :3, :3] @ off + W[:, :3, 3]
        R = W[:, :3, :3] @ rot
        self.pos = Position(x if len(x) > 1 else x[0], joint, site, point, tolerance=self.tolerance)
        self.ori = Orientation(R if len(R) > 1 else R[0], joint, site, tolerance=self._rt)
        super().bind(skeleton, pose)

    def evaluate(self, model, state, rows=None):
        if self.orient:
            return super().evaluate(model, state, rows)
        return self.pos.evaluate(model, state, rows)

    @property
    def tolerances(self):
        if self.orient:
            return {"": self.pos.tolerance, ".rotation": self.ori.tolerance}
        return {"": self.pos.tolerance}


class Aim(Task):
    """Point an axis of a joint at a target (look-at: head, eyes, palm).

    The controlled direction is ``R_joint @ axis``, from the point ``origin`` on the joint; the
    error is ``d - a`` on the unit sphere (``d`` the unit direction to the target), whose Jacobian
    includes both the axis turning and the origin moving. The residual is the angle, radians.

    Parameters
    ----------
    target : array_like, shape (3,) or (F, 3)
        World point to look at, metres.
    joint, site : str
        Exactly one.
    axis : array_like, shape (3,)
        Direction in the joint (site) frame; default +X (the figure's forward).
    origin : array_like, shape (3,), optional
        Point the direction starts from, in the joint (site) frame.
    clamp : float
        Error clamping: at most this much of the unit-sphere error ``|d - a|`` (at most 2) is
        asked for per iteration; an unclamped half-turn look asks the neck for radians at once.
    """

    kind = "aim"

    def __init__(self, target, joint=None, site=None, axis=(1.0, 0.0, 0.0), origin=None,
                 weight=1.0, level=0, tolerance=AIM_TOLERANCE, clamp=0.4, name=None):
        super().__init__(weight, level, tolerance, name)
        self.clamp = float(clamp)
        self.target = _as_target(target, (3,), "Aim.target")
        a = check_finite(axis, "Aim.axis")
        if a.shape != (3,) or np.linalg.norm(a) < 1e-12:
            raise ShapeError(f"Aim.axis must be a non-zero (3,) vector, got {a}")
        self._axis = a / np.linalg.norm(a)
        self._ref = (joint, site, origin)

    def bind(self, skeleton, pose):
        joint, site, origin = self._ref
        self.joint, self.origin, rot = self._resolve_point(skeleton, joint, site, origin)
        self.axis = rot @ self._axis
        self.joints = [self.joint]
        self.name = self.label(site or joint)

    @property
    def batch(self):
        return self.target.shape[0] if self.target.ndim == 2 else 1

    def _geometry(self, model, state, rows):
        p, Jv, Jw = model.point_jacobian(state, self.joint, self.origin)
        a = model.rotation(state, self.joint) @ self.axis
        r = _rows(self.target, rows, 1) - p
        dist = np.maximum(np.linalg.norm(r, axis=-1, keepdims=True), 1e-9)
        d = r / dist
        return a, d, dist, Jv, Jw

    def evaluate(self, model, state, rows=None):
        a, d, dist, Jv, Jw = self._geometry(model, state, rows)
        # d(a)/dq = -[a]x Jw ; d(d)/dq = -(I - d d^T) Jv / dist ; current = a - d.
        ax = np.zeros(a.shape + (3,))
        ax[..., 0, 1], ax[..., 0, 2] = -a[..., 2], a[..., 1]
        ax[..., 1, 0], ax[..., 1, 2] = a[..., 2], -a[..., 0]
        ax[..., 2, 0], ax[..., 2, 1] = -a[..., 1], a[..., 0]
        P = (np.eye(3) - d[..., :, None] * d[..., None, :]) / dist[..., None]
        J = -ax @ Jw + P @ Jv
        e = d - a
        n = np.linalg.norm(e, axis=-1, keepdims=True)
        if np.any(n > self.clamp):
            e = e * np.minimum(1.0, self.clamp / np.maximum(n, 1e-300))
        return e, J, {"": np.arccos(np.clip(np.sum(a * d, -1), -1.0, 1.0))}


class CenterOfMass(Task):
    """Keep the centre of mass's ground projection inside a support polygon (balance).

    The skeleton carries no masses, so they are given here (``figures`` passes them from
    ``Figure.segments``). Two rows (x, y), active only while the projection lies outside the
    polygon shrunk by ``margin``; the error points to the nearest point of the shrunk polygon.

    Parameters
    ----------
    masses : mapping joint name -> kg
    coms : mapping joint name -> (3,) local centre of mass, metres
    support : array_like, shape (n, 2) or callable
        Convex support polygon in world x, y (metres), counter-clockwise or not; or a callable
        ``support(model, state) -> (F, n, 2)`` (e.g. the current feet outline).
    margin : float
        Distance the projection must stay inside the polygon's edges, metres.
    """

    kind = "com"
    inequality = True

    def __init__(self, masses, coms, support, margin=0.01, weight=1.0, level=0, tolerance=1e-4,
                 name=None):
        super().__init__(weight, level, tolerance, name)
        if set(masses) != set(coms):
            raise SolverError(f"CenterOfMass: masses and coms name different joints: "
                              f"{sorted(set(masses) ^ set(coms))}")
        self._masses = {k: float(v) for k, v in masses.items()}
        self._coms = {k: check_finite(v, f"CenterOfMass.coms[{k!r}]") for k, v in coms.items()}
        if callable(support):
            self.support = support
        else:
            poly = check_finite(support, "CenterOfMass.support")
            if poly.ndim != 2 or poly.shape[1] != 2 or len(poly) < 3:
                raise ShapeError(f"CenterOfMass.support: shape {poly.shape} is not (n >= 3, 2)")
            self.support = poly
        self.margin = float(margin)

    def bind(self, skeleton, pose):
        self._items = [(_joint_index(skeleton, j), m, self._coms[j]) for j, m in self._masses.items()]
        self.total = sum(m for _, m, _ in self._items)
        if self.total <= 0:
            raise SolverError("CenterOfMass: total mass must be positive")
        self.joints = [j for j, _, _ in self._items]
        self.name = self.name or "com"

    def com(self, model, state):
        """World centre of mass (F, 3) and its Jacobian (F, 3, k)."""
        c = 0.0
        J = 0.0
        for j, m, local in self._items:
            x, Jv, _ = model.point_jacobian(state, j, local)
            c = c + m * x
            J = J + m * Jv
        return c / self.total, J / self.total

    def _polygon(self, model, state):
        if callable(self.support):
            return np.asarray(self.support(model, state), dtype=float)
        return self.support[None]

    def _outside(self, model, state):
        c, J = self.com(model, state)
        poly = self._polygon(model, state)
        e = _to_polygon(c[:, :2], poly, self.margin)
        return e, J

    def evaluate(self, model, state, rows=None):
        e, J = self._outside(model, state)
        return e, J[:, :2, :], {"": np.linalg.norm(e, axis=-1)}


def _to_polygon(p: np.ndarray, poly: np.ndarray, margin: float) -> np.ndarray:
    """Vector from points p (F, 2) to the nearest point of convex polygons (F|1, n, 2) shrunk
    by ``margin``; zero for points inside."""
    centre = poly.mean(axis=1, keepdims=True)
    a = poly
    b = np.roll(poly, -1, axis=1)
    edge = b - a
    nrm = np.stack([edge[..., 1], -edge[..., 0]], -1)
    nrm /= np.maximum(np.linalg.norm(nrm, axis=-1, keepdims=True), 1e-12)
    # Orient normals outward (works for either winding of a convex polygon).
    sign = np.sign(np.sum((a - centre) * nrm, -1, keepdims=True))
    nrm = nrm * np.where(sign == 0, 1.0, sign)
    d = np.sum((p[:, None, :] - a) * nrm, -1) + margin  # (F, n) signed distance past each edge
    if np.all(d <= 0):
        return np.zeros_like(p)
    # Outside: the nearest point of the shrunk polygon, by projecting onto the shrunk edges.
    a2 = a - nrm * margin
    b2 = b - nrm * margin
    seg = b2 - a2
    t = np.clip(np.sum((p[:, None, :] - a2) * seg, -1) / np.maximum(np.sum(seg * seg, -1), 1e-12), 0, 1)
    q = a2 + t[..., None] * seg
    dist = np.linalg.norm(q - p[:, None, :], axis=-1)
    best = np.argmin(dist, axis=1)
    near = q[np.arange(len(p)), best] if q.shape[0] == len(p) else q[0, best]
    inside = np.all(d <= 0, axis=1)
    return np.where(inside[:, None], 0.0, near - p)


class Posture(Task):
    """Pull the solved DOFs toward a reference pose (a preference, never "reached").

    Parameters
    ----------
    reference : array_like, shape (D,)
        Full reference pose (radians / metres).
    weight : float
        Usually small (1e-3 .. 1e-1) or on a lower level.
    dof_weights : mapping of str to float, or array_like (D,), optional
        Relative weight per DOF (default 1 for every DOF), like mink's per-DOF posture cost:
        ``{"right_clavicle.flexion": 20}`` holds that DOF nearer its reference than the others,
        0 frees a DOF from the pull. The residual stays the unweighted distance (radians).
    """

    kind = "posture"
    goal = False

    def __init__(self, reference, weight=0.05, level=0, clamp=0.03, name=None, dof_weights=None):
        super().__init__(weight, level, np.inf, name)
        self.reference = check_finite(reference, "Posture.reference")
        # A small pull per iteration: a big null-space move knocks the goals off at second order.
        self.clamp = float(clamp)
        self._dof_weights = dof_weights
        self.dof_weights = None  # (D,) after bind, None when uniform

    def bind(self, skeleton, pose):
        if self.reference.shape != (len(skeleton.dofs),):
            raise ShapeError(f"Posture.reference: shape {self.reference.shape} is not ({len(skeleton.dofs)},)")
        self.joints = []
        self.name = self.name or "posture"
        self.dof_weights = _dof_weight_vector(skeleton, self._dof_weights)

    def evaluate(self, model, state, rows=None):
        ref = self.reference[model.active]
        e = ref[None, :] - state.q
        F, k = state.q.shape
        n = np.linalg.norm(e, axis=-1)
        ce = e * np.minimum(1.0, self.clamp / np.maximum(n, 1e-300))[:, None]
        if self.dof_weights is None:
            return ce, np.broadcast_to(np.eye(k), (F, k, k)), {"": n}
        s = np.sqrt(self.dof_weights[model.active])
        return ce * s, np.broadcast_to(np.diag(s), (F, k, k)), {"": n}


def _dof_weight_vector(skeleton, weights):
    """Per-DOF posture weights (D,) from a mapping or an array; None when absent or all 1."""
    if weights is None:
        return None
    D = len(skeleton.dofs)
    if isinstance(weights, Mapping):
        out = np.ones(D)
        for name, w in weights.items():
            i = skeleton.dof_index(name)
            try:
                w = float(w)
            except (TypeError, ValueError):
                w = np.nan
            if not (np.isfinite(w) and w >= 0):
                raise SolverError(f"Posture.dof_weights[{name!r}]: {weights[name]!r} is not a finite weight >= 0")
            out[i] = w
    else:
        try:
            out = np.asarray(weights, dtype=np.float64)
        except (TypeError, ValueError):
            raise SolverError(f"Posture.dof_weights: {weights!r} is neither a mapping of DOF names to "
                              f"weights nor an array of {D} weights") from None
        out = check_finite(out, "Posture.dof_weights")
        if out.shape != (D,):
            raise ShapeError(f"Posture.dof_weights: shape {out.shape} is not ({D},) (or give a mapping of DOF names)")
        bad = np.flatnonzero(out < 0)
        if bad.size:
            raise SolverError(f"Posture.dof_weights: {skeleton.dofs[int(bad[0])]!r} has weight {out[bad[0]]}; "
                              "weights must be >= 0")
    return None if np.all(out == 1.0) else out
