"""Joint trees: named joints with degrees of freedom, batched forward kinematics, Jacobians,
poses by name, limits and left/right mirroring.

Generic: nothing here knows about humans. A joint's local transform is

    T = Trans(offset) @ Rot(rest_rotation) @ M_1 @ M_2 @ ...

with ``M_k`` its DOFs in their listed order (intrinsic): ``Rot(axis_k, q_k)`` for a rotation,
``Trans(axis_k * q_k)`` for a translation, the axes given in the joint's rest frame. The world
transform is the parent's world transform times the local one; a joint's frame origin is the
joint centre.

Examples
--------
>>> import numpy as np
>>> from kinematics.skeleton import Skeleton, Joint, Dof, Site
>>> arm = Skeleton([
...     Joint("shoulder", None, dofs=[Dof("flexion", axis=(0, -1, 0))]),
...     Joint("elbow", "shoulder", offset=(0, 0, -0.3), dofs=[Dof("flexion", axis=(0, -1, 0))]),
... ], sites=[Site("hand", "elbow", offset=(0, 0, -0.25))])
>>> q = arm.pose({"shoulder.flexion": 90}, degrees=True)
>>> np.round(arm.site_positions(q, ["hand"]), 6) + 0.0
array([[0.55, 0.  , 0.  ]])
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from . import validate
from .errors import (
    LimitError,
    ShapeError,
    SkeletonError,
    UnknownNameError,
    unknown_name,
)
from .fk import FKPlan, SmallPlan, compile_plan, pack_plan
from .rotations import check_unit_quat, matrix_from_quat
from .validate import check_finite

__all__ = ["Dof", "Joint", "Site", "Skeleton", "LimitViolation", "LimitWarning", "UnknownParentError"]

_KINDS = ("rotation", "translation")
_F64 = np.dtype(np.float64)
_KFK = None  # the compiled FK / Jacobian kernels, loaded on first use (numba is imported then)


def _kernels():
    global _KFK
    if _KFK is None:
        from .kernels import fk_module

        _KFK = fk_module()
    return _KFK


# The mirror reflection: y -> -y (the figure's left/right swap in the Z-up, X-forward frame).
_MIRROR = np.diag([1.0, -1.0, 1.0])


class LimitWarning(UserWarning):
    """A pose value lies outside its DOF's range of motion (see :meth:`Skeleton.pose`)."""


class UnknownParentError(SkeletonError, UnknownNameError):
    """A joint names a parent that does not exist (both a malformed tree and an unknown name)."""


def _vec3(value, field_name: str) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,):
        raise SkeletonError(f"{field_name}: shape {arr.shape} is not (3,)")
    if not np.all(np.isfinite(arr)):
        raise SkeletonError(f"{field_name}: non-finite value {arr.tolist()}; must be finite")
    return arr.copy()


def _rest_quat(value, field_name: str) -> np.ndarray:
    """A rest or site rotation through the one unit-quaternion check, in its lenient form: any
    non-zero (w, x, y, z) is read as the rotation it points at and normalised; a zero or badly
    shaped one raises SkeletonError (the skeleton's error, as for every other field)."""
    try:
        return check_unit_quat(value, field_name, tolerance=None).copy()
    except ShapeError as exc:
        raise SkeletonError(str(exc)) from None


def _check_name(name, what: str) -> str:
    if not isinstance(name, str) or not name or "." in name or name != name.strip():
        raise SkeletonError(f"{what} name {name!r} must be a non-empty string without '.' or spaces at the ends")
    return name


@dataclass(frozen=True, eq=False)
class Dof:
    """One degree of freedom of a joint.

    Parameters
    ----------
    name : str
        Name within its joint (``"flexion"``); the skeleton calls it ``"joint.name"``.
    kind : {"rotation", "translation"}
        A rotation about ``axis`` (radians) or a translation along it (metres).
    axis : (3,) array_like
        Direction in the joint's rest frame; normalised to unit length. Default +Z.
    lower, upper : float
        Limits (radians or metres); ``-inf`` / ``inf`` for none.
    default : float
        Rest value, inside the limits.
    """

    name: str
    kind: str = "rotation"
    axis: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))
    lower: float = -np.inf
    upper: float = np.inf
    default: float = 0.0

    def __post_init__(self):
        _check_name(self.name, "DOF")
        if self.kind not in _KINDS:
            raise SkeletonError(f"DOF {self.name!r}: kind {self.kind!r} is not one of {', '.join(_KINDS)}")
        axis = np.asarray(self.axis, dtype=np.float64)
        if axis.shape != (3,) or not np.all(np.isfinite(axis)) or np.linalg.norm(axis) < 1e-12:
            raise SkeletonError(f"DOF {self.name!r}: axis {np.asarray(self.axis).tolist()} is not a finite, "
                                "non-zero 3-vector")
        object.__setattr__(self, "axis", axis / np.linalg.norm(axis))
        lo, hi, de = float(self.lower), float(self.upper), float(self.default)
        if np.isnan(lo) or np.isnan(hi) or lo > hi:
            raise SkeletonError(f"DOF {self.name!r}: limits [{lo}, {hi}] are not an ordered pair (lower <= upper)")
        if not np.isfinite(de) or not lo <= de <= hi:
            raise SkeletonError(f"DOF {self.name!r}: default {de} lies outside its limits [{lo}, {hi}]")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        object.__setattr__(self, "default", de)


@dataclass(frozen=True, eq=False)
class Joint:
    """A named joint of a tree.

    Parameters
    ----------
    name : str
        Unique joint name (``"left_elbow"``).
    parent : str or None
        Parent joint's name; ``None`` for the root.
    offset : (3,) array_like
        Joint centre in the parent joint's frame (metres).
    rest_rotation : (4,) array_like
        Rest orientation relative to the parent's frame (w, x, y, z). Default identity. Any
        non-zero quaternion is accepted and normalised (``check_unit_quat(q, tolerance=None)``);
        a zero one raises :class:`~kinematics.errors.SkeletonError`.
    dofs : sequence of Dof
        Degrees of freedom in the order they are applied (intrinsic).
    """

    name: str
    parent: str | None
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rest_rotation: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))
    dofs: Sequence[Dof] = ()

    def __post_init__(self):
        _check_name(self.name, "joint")
        if self.parent is not None and not isinstance(self.parent, str):
            raise SkeletonError(f"joint {self.name!r}: parent {self.parent!r} must be a joint name or None")
        object.__setattr__(self, "offset", _vec3(self.offset, f"joint {self.name!r} offset"))
        object.__setattr__(self, "rest_rotation", _rest_quat(self.rest_rotation, f"joint {self.name!r} rest_rotation"))
        dofs = tuple(self.dofs)
        for d in dofs:
            if not isinstance(d, Dof):
                raise SkeletonError(f"joint {self.name!r}: DOF {d!r} is not a Dof")
        names = [d.name for d in dofs]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise SkeletonError(f"joint {self.name!r}: duplicate DOF name(s) {', '.join(map(repr, dup))}")
        object.__setattr__(self, "dofs", dofs)


@dataclass(frozen=True, eq=False)
class Site:
    """A named point and frame fixed on a joint (a hand, an eye, a mount for a prop).

    Parameters
    ----------
    name : str
        Unique site name.
    joint : str
        Joint whose frame carries the site.
    offset : (3,) array_like
        Position in the joint frame (metres).
    rotation : (4,) array_like
        Orientation relative to the joint frame (w, x, y, z). Default identity; normalised as
        ``Joint.rest_rotation`` is.
    """

    name: str
    joint: str
    offset: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0, 0.0]))

    def __post_init__(self):
        _check_name(self.name, "site")
        object.__setattr__(self, "offset", _vec3(self.offset, f"site {self.name!r} offset"))
        object.__setattr__(self, "rotation", _rest_quat(self.rotation, f"site {self.name!r} rotation"))


class LimitViolation(NamedTuple):
    """One DOF value outside its range: DOF name, value, limits and frame (``None`` for a single pose)."""

    dof: str
    value: float
    lower: float
    upper: float
    frame: int | None


class Skeleton:
    """A tree of joints with degrees of freedom and sites.

    Parameters
    ----------
    joints : sequence of Joint
        Exactly one root (``parent=None``). Any order; kept when every parent precedes its
        children, otherwise sorted by depth (stable).
    sites : sequence of Site
        Named points on joints.
    mirror : mapping of str to str, optional
        Left/right joint pairs (either direction, each pair once or twice). Joints not named map
        onto themselves. Mirroring reflects y -> -y in the root's rest frame.

    Raises
    ------
    SkeletonError
        Duplicate joint or site names, a cycle, no root or several roots, an unknown parent
        (:class:`UnknownParentError`), a mirror pair whose DOF names differ.
    UnknownNameError
        A site or mirror entry names an unknown joint.

    Notes
    -----
    The tree is compiled once at construction (offsets, axes and rest rotations are copied into
    the evaluator), so changing a Joint's arrays afterwards does not change the skeleton: build a
    new one. The skeleton's own arrays (``lower``, ``defaults``, ...) are read-only.
    """

    def __init__(self, joints: Sequence[Joint], sites: Sequence[Site] = (), mirror: Mapping[str, str] | None = None):
        joints = list(joints)
        if not joints:
            raise SkeletonError("a skeleton needs at least one joint")
        for j in joints:
            if not isinstance(j, Joint):
                raise SkeletonError(f"joints: {j!r} is not a Joint")
        names = [j.name for j in joints]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise SkeletonError(f"duplicate joint name(s): {', '.join(map(repr, dup))}")
        by_name = {j.name: j for j in joints}
        for j in joints:
            if j.parent is not None and j.parent not in by_name:
                err = unknown_name("parent joint", j.parent, names, where=f"joint {j.name!r}")
                raise UnknownParentError(str(err))
            if j.parent == j.name:
                raise SkeletonError(f"joint {j.name!r} is its own parent (a cycle)")
        roots = [j.name for j in joints if j.parent is None]
        if len(roots) != 1:
            if not roots:
                raise SkeletonError("no root joint (parent=None): the parents form a cycle through "
                                    + ", ".join(map(repr, names)))
            raise SkeletonError(f"several root joints {', '.join(map(repr, roots))}; exactly one must have parent=None")
        # depth by walking up; a walk longer than the tree is a cycle
        depth: dict[str, int] = {}
        for j in joints:
            path: list[str] = []
            cur: str | None = j.name
            while cur is not None and cur not in depth:
                if cur in path:
                    cyc = path[path.index(cur):] + [cur]
                    raise SkeletonError("cycle in the joint tree: " + " -> ".join(map(repr, cyc)))
                path.append(cur)
                cur = by_name[cur].parent
            base = -1 if cur is None else depth[cur]
            for k, n in enumerate(reversed(path)):
                depth[n] = base + 1 + k
        order_ok = all(j.parent is None or names.index(j.parent) < i for i, j in enumerate(joints))
        if not order_ok:
            joints = sorted(joints, key=lambda j: depth[j.name])  # stable: ties keep the given order
        self.joints: tuple[Joint, ...] = tuple(joints)
        self.joint_names: tuple[str, ...] = tuple(j.name for j in joints)
        self._joint_index = {n: i for i, n in enumerate(self.joint_names)}
        self.parents = np.array([-1 if j.parent is None else self._joint_index[j.parent] for j in joints], dtype=np.intp)
        self.depth = np.array([depth[j.name] for j in joints], dtype=np.intp)
        self.parents.setflags(write=False)
        self.depth.setflags(write=False)

        # degrees of freedom
        dof_names: list[str] = []
        dof_joint, axes, is_tr, lo, hi, de = [], [], [], [], [], []
        specs = []
        for ji, j in enumerate(joints):
            spec = []
            for d in j.dofs:
                spec.append((len(dof_names), d.kind == "translation", d.axis))
                dof_names.append(f"{j.name}.{d.name}")
                dof_joint.append(ji)
                axes.append(d.axis)
                is_tr.append(d.kind == "translation")
                lo.append(d.lower)
                hi.append(d.upper)
                de.append(d.default)
            specs.append(spec)
        self.dofs: tuple[str, ...] = tuple(dof_names)
        self.n_dofs = len(dof_names)
        self._dof_index = {n: i for i, n in enumerate(dof_names)}
        self.dof_joint = np.array(dof_joint, dtype=np.intp)
        self.dof_axis = np.array(axes, dtype=np.float64).reshape(-1, 3)
        self.dof_is_translation = np.array(is_tr, dtype=bool)
        self.lower = np.array(lo, dtype=np.float64)
        self.upper = np.array(hi, dtype=np.float64)
        self.defaults = np.array(de, dtype=np.float64)
        for a in (self.dof_joint, self.dof_axis, self.dof_is_translation, self.lower, self.upper, self.defaults):
            a.setflags(write=False)

        self._rest_mats = np.array([matrix_from_quat(j.rest_rotation) for j in joints])
        offsets = np.array([j.offset for j in joints])
        self._plan: FKPlan = compile_plan(self.parents, offsets, self._rest_mats, specs, self.n_dofs)
        self._small = SmallPlan(self._plan, self.depth)
        # the compiled kernels' copy of the plan (validated here, once: per call only shapes are checked)
        self._packed = pack_plan(self._plan)
        self._nj = len(joints)
        self._shape1 = (self.n_dofs,)  # one pose, and its output's shape
        self._shape_w1 = (self._nj, 4, 4, 1)
        self._site_rows: dict = {}  # site names -> (S, 4) kernel rows (joint index, point)

        # ancestor matrix: _anc[j, k] is True when joint k is j or an ancestor of j
        nj = len(joints)
        anc = np.eye(nj, dtype=bool)
        for i in range(nj):
            if self.parents[i] >= 0:
                anc[i] |= anc[self.parents[i]]
        self._anc = anc

        # sites
        self.sites: dict[str, Site] = {}
        for s in sites:
            if not isinstance(s, Site):
                raise SkeletonError(f"sites: {s!r} is not a Site")
            if s.name in self.sites:
                raise SkeletonError(f"duplicate site name {s.name!r}")
            if s.joint not in self._joint_index:
                raise unknown_name("joint", s.joint, self.joint_names, where=f"site {s.name!r}")
            self.sites[s.name] = s
        self.site_names: tuple[str, ...] = tuple(self.sites)

        self._build_mirror(dict(mirror or {}))

    # ------------------------------------------------------------------ names and indices
    def __repr__(self) -> str:
        return f"Skeleton({len(self.joints)} joints, {self.n_dofs} DOFs, {len(self.sites)} sites)"

    @property
    def n_joints(self) -> int:
        """Number of joints J."""
        return len(self.joints)

    def joint_index(self, name: str) -> int:
        """Index of joint ``name`` in :attr:`joints` (UnknownNameError with a suggestion if absent)."""
        try:
            return self._joint_index[name]
        except (KeyError, TypeError):
            raise unknown_name("joint", name, self.joint_names) from None

    def joint(self, name: str) -> Joint:
        """The :class:`Joint` called ``name``."""
        return self.joints[self.joint_index(name)]

    def dof_index(self, name: str) -> int:
        """Index of DOF ``"joint.dof"`` in a pose vector (UnknownNameError with a suggestion if absent)."""
        try:
            return self._dof_index[name]
        except (KeyError, TypeError):
            raise unknown_name("DOF", name, self.dofs) from None

    def dof_indices(self, names: Sequence[str]) -> np.ndarray:
        """Indices of several DOFs, shape (k,)."""
        if isinstance(names, str):
            names = [names]
        return np.array([self.dof_index(n) for n in names], dtype=np.intp)

    def dof_indices_of_joints(self, joint_indices) -> np.ndarray:
        """DOF indices owned by the given joints (by index or name), in pose order, shape (k,)."""
        idx = {self.joint_index(j) if isinstance(j, str) else int(j) for j in joint_indices}
        bad = [j for j in idx if not 0 <= j < self.n_joints]
        if bad:
            raise UnknownNameError(f"joint index {bad[0]} out of range 0..{self.n_joints - 1}")
        return np.flatnonzero(np.isin(self.dof_joint, sorted(idx))).astype(np.intp)

    def chain(self, base_joint: str, tip_joint: str) -> list[int]:
        """Joint indices from ``base_joint`` down to ``tip_joint`` (both included).

        Raises
        ------
        SkeletonError
            If ``base_joint`` is not ``tip_joint`` or one of its ancestors.
        """
        b, t = self.joint_index(base_joint), self.joint_index(tip_joint)
        out = [t]
        while out[-1] != b:
            p = int(self.parents[out[-1]])
            if p < 0:
                raise SkeletonError(f"joint {base_joint!r} is not an ancestor of {tip_joint!r}; no chain between them")
            out.append(p)
        return out[::-1]

    def subtree(self, joint: str) -> list[int]:
        """Indices of ``joint`` and all its descendants, in topological order."""
        j = self.joint_index(joint)
        return [int(i) for i in np.flatnonzero(self._anc[:, j])]

    # ------------------------------------------------------------------ poses
    def _poses(self, poses, field_name: str = "poses") -> tuple[np.ndarray, bool]:
        # one checker for every entry point that takes poses (real, finite, (F, D) or (D,))
        return validate.poses(poses, self.n_dofs, field_name)

    def _check_world_budget(self, n_frames: int, what: str, per_frame_extra: int = 0) -> None:
        """Refuse, before FK allocates, a batch whose frame-last buffer exceeds the memory budget."""
        # world transforms (J, 4, 4, F) plus, for site queries, the gathered copy and the output
        per_frame = 8.0 * (self.n_joints * 16 * 2 + per_frame_extra)
        validate.check_budget(per_frame * n_frames, f"{what}: {n_frames} poses x {self.n_joints} joints")

    def pose(self, values: Mapping[str, float] | None = None, degrees: bool = False,
             limits: str = "warn") -> np.ndarray:
        """A pose vector from DOF values by name, starting from :attr:`defaults`.

        Parameters
        ----------
        values : mapping of str to float, optional
            ``{"left_elbow.flexion": 45, ...}``.
        degrees : bool
            Rotation values are in degrees (translations always in metres).
        limits : {"warn", "raise", "clip", "ignore"}
            What a value outside its DOF's range of motion does: a :class:`LimitWarning` naming
            the DOF, the value and the range (default; the pose keeps the value, as an animator
            may mean it), a :class:`~kinematics.errors.LimitError`, clipping into the range (with
            the warning), or nothing.

        Returns
        -------
        ndarray, shape (D,)
        """
        validate.choice(limits, "limits", ("warn", "raise", "clip", "ignore"), "limits mode")
        if values is not None and not isinstance(values, Mapping):
            raise ShapeError(f"pose: values must be a mapping {{'joint.dof': value}} or None, not "
                             f"{type(values).__name__} ({values!r:.60})")
        q = self.defaults.copy()
        for name, v in (values or {}).items():
            if not isinstance(name, str):
                raise unknown_name("DOF", name, self.dofs, where="pose")
            i = self.dof_index(name)
            v = validate.number(v, f"pose value {name!r}")
            q[i] = np.deg2rad(v) if degrees and not self.dof_is_translation[i] else v
            if limits != "ignore" and not self.lower[i] <= q[i] <= self.upper[i]:
                unit = "deg" if degrees and not self.dof_is_translation[i] else (
                    "m" if self.dof_is_translation[i] else "rad")
                conv = np.rad2deg if unit == "deg" else (lambda x: x)
                msg = (f"pose value {name!r} = {v:.6g} {unit} is outside its range of motion "
                       f"[{conv(self.lower[i]):.6g}, {conv(self.upper[i]):.6g}] {unit}")
                if limits == "raise":
                    raise LimitError(msg)
                if limits == "clip":
                    q[i] = np.clip(q[i], self.lower[i], self.upper[i])
                    msg += "; clipped to the range"
                warnings.warn(LimitWarning(msg), stacklevel=3)
        return q

    def pose_to_dict(self, pose, degrees: bool = False) -> dict[str, float]:
        """``{"joint.dof": value}`` for a (D,) pose (rotations in degrees if ``degrees``)."""
        q, single = self._poses(pose, "pose")
        if not single:
            raise ShapeError(f"pose: shape {np.shape(pose)} is not ({self.n_dofs},); pass one pose")
        q = q[0]
        out = {}
        for i, n in enumerate(self.dofs):
            v = q[i]
            out[n] = float(np.rad2deg(v) if degrees and not self.dof_is_translation[i] else v)
        return out

    # ------------------------------------------------------------------ limits
    def violations(self, poses) -> list[LimitViolation]:
        """Every DOF value outside its limits, in frame order then DOF order."""
        q, single = self._poses(poses)
        bad = (q < self.lower) | (q > self.upper)
        out = []
        for f, d in zip(*np.nonzero(bad)):
            out.append(LimitViolation(self.dofs[d], float(q[f, d]), float(self.lower[d]), float(self.upper[d]),
                                      None if single else int(f)))
        return out

    def clamp(self, poses) -> tuple[np.ndarray, list[LimitViolation]]:
        """Clamp poses into the limits.

        Returns
        -------
        clamped : ndarray, shape like ``poses``
        violations : list of LimitViolation
            What was out of range before clamping (the original values).
        """
        q, single = self._poses(poses)
        viol = self.violations(poses)
        out = np.clip(q, self.lower, self.upper)
        return (out[0] if single else out), viol

    def validate(self, poses) -> None:
        """Raise :class:`LimitError` naming the DOF, value and range of the first violations."""
        viol = self.violations(poses)
        if viol:
            first = viol[:5]
            parts = []
            for v in first:
                where = "" if v.frame is None else f"frame {v.frame}: "
                parts.append(f"{where}{v.dof} = {v.value:.6g} outside [{v.lower:.6g}, {v.upper:.6g}]")
            more = f" (and {len(viol) - len(first)} more)" if len(viol) > len(first) else ""
            raise LimitError("pose outside the limits: " + "; ".join(parts) + more)

    # ------------------------------------------------------------------ mirror
    def _build_mirror(self, mirror: dict[str, str]) -> None:
        pair = {n: n for n in self.joint_names}
        for a, b in mirror.items():
            for n in (a, b):
                if n not in self._joint_index:
                    raise unknown_name("joint", n, self.joint_names, where="mirror map")
            if pair[a] not in (a, b) or pair[b] not in (a, b):
                raise SkeletonError(f"mirror map: joint {a!r} or {b!r} is paired twice")
            pair[a], pair[b] = b, a
        self.mirror: dict[str, str] = pair
        rw = self.rest_world_rotations()
        perm = np.arange(self.n_dofs)
        sign = np.ones(self.n_dofs)
        ok = np.ones(self.n_dofs, dtype=bool)
        for ji, j in enumerate(self.joints):
            other = self.joints[self._joint_index[pair[j.name]]]
            if [d.name for d in j.dofs] != [d.name for d in other.dofs]:
                raise SkeletonError(f"mirror map: joints {j.name!r} and {other.name!r} have different DOFs "
                                    f"({[d.name for d in j.dofs]} vs {[d.name for d in other.dofs]})")
            oi = self._joint_index[other.name]
            for d, od in zip(j.dofs, other.dofs):
                i, k = self._dof_index[f"{j.name}.{d.name}"], self._dof_index[f"{other.name}.{od.name}"]
                perm[k] = i
                a = _MIRROR @ (rw[ji] @ d.axis)
                # a reflected rotation turns about -M a (pseudo-vector); a translation along M a
                want = a if d.kind == "translation" else -a
                b = rw[oi] @ od.axis
                if np.allclose(b, want, atol=1e-9):
                    sign[k] = 1.0
                elif np.allclose(b, -want, atol=1e-9):
                    sign[k] = -1.0
                else:
                    ok[k] = False
        self._mirror_perm, self._mirror_sign, self._mirror_ok = perm, sign, ok

    def rest_world_rotations(self) -> np.ndarray:
        """World rotation of every joint's rest frame (the rest rotations composed down the tree).

        Returns
        -------
        ndarray, shape (J, 3, 3)
            Rotation matrices; FK's rotations at the all-zero pose (a DOF at 0 is the identity).

        Notes
        -----
        Evaluated by the FK engine's numpy plan (:class:`kinematics.fk.SmallPlan`), not by a walk
        of its own. Not the compiled kernel: this runs while the skeleton is built, and loading the
        kernels costs a process that never calls :meth:`fk` far more than the plan's one call
        (measured: ``bench/RESULTS.md``, section "Issue 21: figures moved out of the code").
        """
        return np.ascontiguousarray(self._small.world(np.zeros((1, self.n_dofs)))[:, :3, :3, 0])

    def mirror_pose(self, poses) -> np.ndarray:
        """The left/right mirror image of poses (reflection y -> -y).

        Values move to the partner joint (``left_*`` <-> ``right_*``) with a per-DOF sign, so the
        result's world joint positions are the input's with y negated.

        Parameters
        ----------
        poses : ndarray, shape (F, D) or (D,)

        Raises
        ------
        SkeletonError
            If some DOF's axis has no mirror image among its partner's axes.
        """
        q, single = self._poses(poses)
        if not self._mirror_ok.all():
            bad = [self.dofs[k] for k in np.flatnonzero(~self._mirror_ok)]
            raise SkeletonError(f"cannot mirror DOF(s) {', '.join(bad)}: their axes are not mirror images "
                                "of their partners' axes")
        out = q[:, self._mirror_perm] * self._mirror_sign
        return out[0] if single else out

    # ------------------------------------------------------------------ forward kinematics
    def _flat(self, poses):
        """Poses as the kernels take them: (C-contiguous float64 array, frames, single pose?).

        Only shapes are checked here; the kernels check finiteness as they read the values."""
        q = poses
        if type(q) is not np.ndarray or q.dtype is not _F64 or not q.flags.c_contiguous:
            # anything but a float64 array goes through the strict conversion (real numbers only:
            # strings, complex, objects, mappings and ragged lists are refused by name)
            q = np.ascontiguousarray(validate.real_array(q, "poses"), dtype=np.float64)
        shape = q.shape
        if len(shape) == 1 and shape[0] == self.n_dofs:
            return q, 1, True
        if len(shape) == 2 and shape[1] == self.n_dofs:
            return q.reshape(-1), shape[0], False
        raise ShapeError(f"poses: shape {shape} is not (F, {self.n_dofs}) or ({self.n_dofs},) "
                         f"(this skeleton has {self.n_dofs} DOFs)")

    def _bad_value(self, q, status: int, single: bool):
        """The error for a kernel status ``1 + f * D + d`` (a non-finite value at frame f, DOF d)."""
        f, d = divmod(status - 1, self.n_dofs)
        at = (d,) if single else (f, d)
        return ShapeError(f"poses: non-finite value {q[status - 1]} at index {at} (DOF {self.dofs[d]!r}); "
                          "all values must be finite numbers")

    def _world(self, poses):
        """World transforms (J, 4, 4, F), frames last, from the compiled kernel, and whether one
        (D,) pose was given."""
        q, n, single = self._flat(poses)
        self._check_world_budget(n, "forward kinematics")  # before the (J, 4, 4, F) buffer
        K = _KFK or _kernels()
        W = np.empty((self._nj, 4, 4, n))
        st = K.fk(q, self._packed, W)
        if st:
            raise self._bad_value(q, st, single)
        return W, single

    def _world_numpy(self, poses, want_axes: bool = False):
        """The numpy twin of :meth:`_world` (the tests' oracle): :class:`~kinematics.fk.SmallPlan`
        up to :attr:`SMALL_BATCH` poses, :class:`~kinematics.fk.FKPlan` above."""
        q, single = self._poses(poses)
        self._check_world_budget(q.shape[0], "forward kinematics", 3 * self.n_joints if want_axes else 0)
        if q.shape[0] <= self.SMALL_BATCH:
            return self._small.world(q, want_axes), single
        res = self._plan.world(np.ascontiguousarray(q.T), want_axes)
        return res, single

    #: the numpy twin uses the level-by-level 4x4 evaluator up to this many frames
    SMALL_BATCH = 8

    def fk(self, poses) -> np.ndarray:
        """World transforms of every joint.

        Parameters
        ----------
        poses : ndarray, shape (F, D) or (D,)
            Radians / metres, in :attr:`dofs` order.

        Returns
        -------
        ndarray, shape (F, J, 4, 4) (or (J, 4, 4) for one pose)
            Homogeneous world transforms. A view of a frame-last buffer (the layout the batched
            kernel writes with its innermost loops over frames); ``np.ascontiguousarray`` gives
            C order.

        Notes
        -----
        One compiled kernel (:mod:`kinematics.kernels`) serves every batch size; it releases the
        GIL, so threads evaluating separate batches run in parallel.
        """
        if type(poses) is np.ndarray and poses.shape == self._shape1:
            # one (D,) array: the lean path. The kernel's signature is fixed (C-contiguous float64),
            # so anything else raises TypeError there and takes the converting path below.
            W = np.empty(self._shape_w1)
            try:
                st = (_KFK or _kernels()).fk(poses, self._packed, W)
            except TypeError:
                pass
            else:
                if st:
                    raise self._bad_value(poses, st, True)
                return W[..., 0]
        W, single = self._world(poses)
        return W[..., 0] if single else W.transpose(3, 0, 1, 2)

    def joint_positions(self, poses) -> np.ndarray:
        """World joint centres, shape (F, J, 3) (or (J, 3)), metres."""
        W, single = self._world(poses)
        out = W[:, :3, 3, :].transpose(2, 0, 1)
        return out[0] if single else out

    def _site_list(self, names) -> list[Site]:
        if names is None:
            return list(self.sites.values())
        if isinstance(names, str):
            names = [names]
        out = []
        if not isinstance(names, Sequence) or isinstance(names, bytes):
            raise unknown_name("site", names, self.site_names)
        for n in names:
            if not isinstance(n, str) or n not in self.sites:
                raise unknown_name("site", n, self.site_names)
            out.append(self.sites[n])
        return out

    def site_transforms(self, poses, names: Sequence[str] | None = None) -> np.ndarray:
        """World transforms of sites (all, or ``names`` in that order), shape (F, S, 4, 4) or (S, 4, 4)."""
        sites = self._site_list(names)
        W, single = self._world(poses)
        ji = np.array([self._joint_index[s.joint] for s in sites], dtype=np.intp)
        local = np.zeros((len(sites), 4, 4))
        local[:, :3, :3] = [matrix_from_quat(s.rotation) for s in sites]
        local[:, :3, 3] = [s.offset for s in sites]
        local[:, 3, 3] = 1.0
        out = np.einsum("sikf,skj->fsij", W[ji], local)
        return out[0] if single else out

    def site_positions(self, poses, names: Sequence[str] | None = None) -> np.ndarray:
        """World positions of sites, shape (F, S, 3) or (S, 3), metres."""
        sites = self._site_list(names)
        W, single = self._world(poses)
        ji = np.array([self._joint_index[s.joint] for s in sites], dtype=np.intp)
        off = np.array([s.offset for s in sites]).reshape(-1, 3)
        Wj = W[ji]
        out = np.einsum("sikf,sk->fsi", Wj[:, :3, :3], off) + Wj[:, :3, 3].transpose(2, 0, 1)
        return out[0] if single else out

    # ------------------------------------------------------------------ Jacobians
    def _jacobians(self, poses, rows: np.ndarray) -> tuple[np.ndarray, bool]:
        """(F, S, 6, D) Jacobians of the kernel rows (S, 4) (joint index, point) and single?"""
        if type(poses) is np.ndarray and poses.shape == self._shape1:  # the lean path, as in fk
            out = np.empty((1, rows.shape[0], 6, self.n_dofs))
            try:
                st = (_KFK or _kernels()).jacobians(poses, self._packed, rows, out)
            except TypeError:
                pass
            else:
                if st:
                    raise self._bad_value(poses, st, True)
                return out, True
        q, n, single = self._flat(poses)
        K = _KFK or _kernels()
        out = np.empty((n, rows.shape[0], 6, self.n_dofs))
        st = K.jacobians(q, self._packed, rows, out)
        if st:
            raise self._bad_value(q, st, single)
        return out, single

    def _rows(self, names) -> np.ndarray:
        """Kernel rows (S, 4) of sites (all, or ``names`` in that order), cached per name list."""
        key = names if names is None or isinstance(names, str) else tuple(names)
        rows = self._site_rows.get(key)
        if rows is None:
            sites = self._site_list(names)
            rows = np.array([[self._joint_index[s.joint], *s.offset] for s in sites],
                            dtype=np.float64).reshape(-1, 4)
            self._site_rows[key] = rows
        return rows

    def jacobian(self, poses, joint: str, point=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Geometric Jacobian of a point fixed on a joint, from the DOFs' world axes.

        Parameters
        ----------
        poses : ndarray, shape (F, D) or (D,)
        joint : str
            Joint carrying the point.
        point : (3,) array_like
            The point in the joint's local frame (metres).

        Returns
        -------
        ndarray, shape (F, 6, D) (or (6, D))
            Rows 0-2: world linear velocity of the point per unit DOF rate (m/rad or m/m);
            rows 3-5: world angular velocity of the joint frame (rad/rad). Columns of DOFs that do
            not move the joint are zero. A rotation DOF with world axis ``v`` at pivot ``p``
            contributes ``[v x (s - p); v]``, a translation ``[v; 0]``.
        """
        ji = self.joint_index(joint)
        point = check_finite(point, "point")
        if point.shape != (3,):
            raise ShapeError(f"point: shape {point.shape} is not (3,)")
        out, single = self._jacobians(poses, np.array([[ji, *point]], dtype=np.float64))
        return out[0, 0] if single else out[:, 0]

    def _jacobian_from(self, W, axes, pivots, ji: int, point: np.ndarray) -> np.ndarray:
        """(F, 6, D) Jacobian of ``point`` on joint ``ji`` from one FK pass (frame-last arrays):
        the numpy twin of the compiled kernel, used by :meth:`_jacobians_numpy`."""
        n_frames = W.shape[-1]
        s = np.einsum("ikf,k->if", W[ji, :3, :3], point) + W[ji, :3, 3]  # (3, F)
        cols = np.flatnonzero(self._anc[ji][self.dof_joint])
        Jt = np.zeros((6, self.n_dofs, n_frames))
        if cols.size:
            v = axes[cols]  # (k, 3, F)
            tr = self.dof_is_translation[cols]
            r = s[None] - pivots[cols]
            lin = np.stack([v[:, 1] * r[:, 2] - v[:, 2] * r[:, 1], v[:, 2] * r[:, 0] - v[:, 0] * r[:, 2],
                            v[:, 0] * r[:, 1] - v[:, 1] * r[:, 0]], axis=1)  # v x (s - p)
            lin[tr] = v[tr]
            ang = v.copy()
            ang[tr] = 0.0
            Jt[:3, cols] = lin.transpose(1, 0, 2)
            Jt[3:, cols] = ang.transpose(1, 0, 2)
        return Jt.transpose(2, 0, 1)

    def _jacobians_numpy(self, poses, names=None) -> np.ndarray:
        """The numpy twin of :meth:`site_jacobians` (the tests' oracle), shape (F, S, 6, D)."""
        sites = self._site_list(names)
        (W, axes, pivots), single = self._world_numpy(poses, want_axes=True)
        out = np.stack([self._jacobian_from(W, axes, pivots, self._joint_index[st.joint], np.asarray(st.offset))
                        for st in sites], axis=1)
        return out[0] if single else out

    def site_jacobians(self, poses, names: Sequence[str] | None = None) -> np.ndarray:
        """Jacobians of several sites from one FK pass, shape (F, S, 6, D) (or (S, 6, D)).

        The rows are as in :meth:`jacobian`; use this in an IK loop with several tasks.
        """
        out, single = self._jacobians(poses, self._rows(names))
        return out[0] if single else out

    def site_jacobian(self, poses, site: str) -> np.ndarray:
        """:meth:`jacobian` of a site's origin, shape (F, 6, D) or (6, D)."""
        rows = self._site_rows.get(site)
        out, single = self._jacobians(poses, self._rows(site) if rows is None else rows)
        return out[0, 0] if single else out[:, 0]
