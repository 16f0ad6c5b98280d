"""Batched forward kinematics in a frame-last ("structure of arrays") layout.

The tree is compiled once into a plan: for every joint (parents first) its parent, the non-zero
components of its rest offset, its rest rotation (``None`` when it is the identity) and its DOFs.
Evaluation walks the plan once. Every quantity is held with the frames LAST, so one numpy call
works on ``F`` contiguous numbers at a time and there is no Python loop over frames:

* world rotation of joint ``j``: ``W[j, :3, :3, :]`` (3, 3, F)
* world position of joint ``j``: ``W[j, :3, 3, :]`` (3, F)

A rotation about a signed coordinate axis (every DOF of the human) is applied as a mix of two
columns of the running world rotation with ``cos`` / ``sin`` (rotating about ``e_i`` leaves column
``i`` alone): three array operations on that (3, 2, F) column pair instead of a 3x3 matrix
product. General axes fall back to Rodrigues' formula. (The issue reports a frame-last layout
measured 4-5x faster here than stacking ``(F, 4, 4)`` matrices and calling ``matmul`` per joint;
:class:`SmallPlan`, the matmul layout, is only used for a handful of poses, where the number of
numpy calls dominates.)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FKPlan", "SmallPlan", "compile_plan", "axis_code"]

_AXIS_TOL = 1e-15
# columns mixed by a rotation about e_0, e_1, e_2, as basic slices (views, no copies)
_PAIR = (slice(1, 3), slice(0, 3, 2), slice(0, 2))


def axis_code(axis: np.ndarray) -> tuple[int, float] | None:
    """Return ``(i, sign)`` if ``axis`` is ``sign * e_i`` exactly (to 1e-15), else ``None``."""
    axis = np.asarray(axis, dtype=np.float64)
    i = int(np.argmax(np.abs(axis)))
    others = np.delete(axis, i)
    if np.all(np.abs(others) <= _AXIS_TOL) and abs(abs(axis[i]) - 1.0) <= _AXIS_TOL:
        return i, float(np.sign(axis[i]))
    return None


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


@dataclass
class _DofOp:
    dof: int  # index into the pose vector
    translation: bool
    axis: np.ndarray  # (3,) unit, joint rest frame
    code: tuple[int, float] | None  # signed coordinate axis, or None for a general axis
    trig: int  # row in the cos/sin table (rotations only), -1 for translations


@dataclass
class _JointOp:
    index: int
    parent: int
    offset: np.ndarray  # (3,)
    offset_nz: tuple[int, ...]  # components of offset that are non-zero
    rest: np.ndarray | None  # (3, 3) or None for identity
    dofs: list[_DofOp]


class FKPlan:
    """A compiled joint tree that evaluates world transforms for many poses at once.

    Parameters
    ----------
    joint_ops : list of _JointOp
        Joints in topological order (parents first), as built by :func:`compile_plan`.
    n_dofs : int
        Length of a pose vector.
    """

    #: frames per evaluation pass (see :meth:`world`); bounds the temporaries for huge batches
    #: (block sizes of 1k-64k frames measured within noise of each other here)
    BLOCK = 65536

    def __init__(self, joint_ops: list[_JointOp], n_dofs: int):
        self.joint_ops = joint_ops
        self.n_joints = len(joint_ops)
        self.n_dofs = n_dofs
        rot = [op for j in joint_ops for op in j.dofs if not op.translation]
        self.rot_dofs = np.array([op.dof for op in rot], dtype=np.intp)
        # Rotating about e_i mixes the other two columns; they are the strided slice _PAIR[i] of
        # the rotation, in the order (a, b) for i = 0, 2 and (b, a) for i = 1 (a = i+1, b = i+2 mod 3).
        # The (b, a) order needs the opposite sine sign, as does a -e_i axis; both fold into the angle.
        self.pair_sign = np.array([-1.0 if (op.code is not None and op.code[0] == 1) else 1.0 for op in rot])
        axis_sign = np.array([op.code[1] if op.code is not None else 1.0 for op in rot])
        self.rot_half_sign = 0.5 * axis_sign * self.pair_sign

    def _trig(self, q_t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """cos and signed sin of every rotation DOF angle.

        Returns ``cos`` (Dr, F) and ``sin2`` (Dr, 2, F) with ``sin2[:, 0] = pair_sign * sign * sin q``
        and ``sin2[:, 1] = -sin2[:, 0]``: the sign of a ``-e_i`` axis and the order of the column
        pair (see :meth:`_fill`) are folded into the angle (cos is even, sin odd), so the
        per-DOF update needs no extra sign operation. For a general axis ``sin2[:, 0]`` is sin q.

        Uses the half-angle tangent, ``t = tan(q/2)``, ``cos q = 2/(1+t^2) - 1``,
        ``sin q = t 2/(1+t^2)``: numpy's float64 ``tan`` is vectorised (SIMD) while its ``sin`` and
        ``cos`` are not, so this is about 3x faster than calling both, at a few ulp of accuracy.
        """
        t = q_t[self.rot_dofs]
        t *= self.rot_half_sign[:, None]
        np.tan(t, out=t)
        inv = np.multiply(t, t)
        inv += 1.0
        np.divide(2.0, inv, out=inv)
        sin2 = np.empty((t.shape[0], 2, t.shape[1]))
        np.multiply(t, inv, out=sin2[:, 0])
        np.negative(sin2[:, 0], out=sin2[:, 1])
        cos = np.subtract(inv, 1.0, out=inv)
        return cos, sin2

    def world(self, q_t: np.ndarray, want_axes: bool = False, block: int | None = None):
        """World transforms of every joint for every frame, frame-last.

        Parameters
        ----------
        q_t : ndarray, shape (D, F)
            Poses, one column per frame (radians / metres).
        want_axes : bool
            Also return each DOF's world axis and the world point it acts at.
        block : int, optional
            Frames evaluated per pass (default :attr:`BLOCK`, so 10,000 poses are one pass). Only
            bounds the size of the temporaries for very large batches; each pass is evaluated with
            whole-array operations, there is no loop over single frames.

        Returns
        -------
        W : ndarray, shape (J, 4, 4, F)
            World transforms; ``W[j, :, :, f]`` is joint ``j`` in frame ``f``.
        axes, pivots : ndarray, shape (D, 3, F)
            Only with ``want_axes``: the world axis of each DOF and the world position of its
            joint origin at the moment the DOF acts (rotations turn about it).
        """
        n_frames = q_t.shape[1]
        block = self.BLOCK if block is None else max(1, int(block))
        # zeros, not empty: a large calloc comes as fresh zero pages, which the kernel zeroes when
        # they are first written anyway, so the bottom row's zeros cost nothing extra
        W = np.zeros((self.n_joints, 4, 4, n_frames))
        W[:, 3, 3, :] = 1.0
        axes = pivots = None
        if want_axes:
            axes = np.zeros((self.n_dofs, 3, n_frames))
            pivots = np.zeros((self.n_dofs, 3, n_frames))
        for f0 in range(0, n_frames, block):
            sl = slice(f0, min(f0 + block, n_frames))
            self._fill(W[..., sl], q_t[:, sl], None if axes is None else axes[..., sl],
                       None if pivots is None else pivots[..., sl])
        if want_axes:
            return W, axes, pivots
        return W

    def _fill(self, W, q_t, axes, pivots) -> None:
        """Evaluate one block of frames into the views ``W`` (J, 4, 4, B), ``axes``/``pivots`` (D, 3, B)."""
        n_frames = q_t.shape[1]
        want_axes = axes is not None
        if self.rot_dofs.size:
            cos, sin2 = self._trig(q_t)
        t1 = np.empty((3, n_frames))
        t2 = np.empty((3, 2, n_frames))
        for jop in self.joint_ops:
            R = W[jop.index, :3, :3]
            p = W[jop.index, :3, 3]
            dofs = jop.dofs
            if jop.parent < 0:
                rest = np.eye(3) if jop.rest is None else jop.rest
                R[...] = rest[:, :, None]
                p[...] = jop.offset[:, None]
            else:
                Rp = W[jop.parent, :3, :3]
                pp = W[jop.parent, :3, 3]
                if jop.offset_nz:
                    k0, *rest_k = jop.offset_nz
                    np.multiply(Rp[:, k0], jop.offset[k0], out=p)
                    p += pp
                    for k in rest_k:
                        np.multiply(Rp[:, k], jop.offset[k], out=t1)
                        p += t1
                else:
                    p[...] = pp
                if jop.rest is not None:
                    R[...] = np.einsum("ikf,kj->ijf", Rp, jop.rest)
                elif dofs and not dofs[0].translation and dofs[0].code is not None and not want_axes:
                    # first rotation straight from the parent's columns (saves a copy)
                    op = dofs[0]
                    i = op.code[0]
                    pair = _PAIR[i]
                    R[:, i] = Rp[:, i]
                    Xp = Rp[:, pair]
                    np.multiply(Xp, cos[op.trig], out=R[:, pair])
                    np.multiply(Xp[:, ::-1], sin2[op.trig], out=t2)
                    R[:, pair] += t2
                    dofs = dofs[1:]
                else:
                    R[...] = Rp
            for op in dofs:
                if op.translation:
                    if op.code is not None:
                        i, sgn = op.code
                        world_axis = R[:, i] * sgn if sgn < 0 else R[:, i]
                    else:
                        world_axis = np.einsum("ikf,k->if", R, op.axis)
                    if want_axes:
                        axes[op.dof] = world_axis
                        pivots[op.dof] = p
                    p += world_axis * q_t[op.dof]
                    continue
                c, s = cos[op.trig], sin2[op.trig, 0]
                if want_axes:
                    pivots[op.dof] = p
                if op.code is not None:
                    # R @ Rot(e_i): a' = a c + b s, b' = b c - a s on the column pair X
                    i, sgn = op.code
                    X = R[:, _PAIR[i]]
                    np.multiply(X[:, ::-1], sin2[op.trig], out=t2)
                    X *= c
                    X += t2
                    if want_axes:
                        axes[op.dof] = R[:, i] * sgn
                else:
                    # Rodrigues: R' = c R + s R[a]x + (1 - c) (R a) a^T
                    Ra_vec = np.einsum("ikf,k->if", R, op.axis)
                    RK = np.einsum("ikf,kj->ijf", R, _skew(op.axis))
                    R[...] = (R * c + RK * s + Ra_vec[:, None, :] * op.axis[None, :, None] * (1.0 - c))
                    if want_axes:
                        axes[op.dof] = Ra_vec


class SmallPlan:
    """The same tree evaluated for a few poses with batched 4x4 products, level by level.

    For one pose (an IK iteration, an interactive edit) the frame-last evaluator is dominated by
    its ~450 numpy calls on tiny arrays. This one builds every DOF's 4x4 transform at once
    (Rodrigues over all joints and DOF slots), chains them per joint with one ``matmul`` per DOF
    slot, and composes the world transforms with one ``matmul`` per tree level: ~30 calls.

    Parameters
    ----------
    plan : FKPlan
        The compiled tree.
    depth : (J,) int
        Depth of each joint (root 0).
    """

    def __init__(self, plan: FKPlan, depth: np.ndarray):
        J, D = plan.n_joints, plan.n_dofs
        S = max(1, max(len(j.dofs) for j in plan.joint_ops))
        self.n_joints, self.n_dofs, self.n_slots = J, D, S
        self.parents = np.array([j.parent for j in plan.joint_ops], dtype=np.intp)
        base = np.tile(np.eye(4), (J, 1, 1))
        self.slot_dof = np.zeros((J, S), dtype=np.intp)
        self.slot_used = np.zeros((J, S), dtype=bool)
        self.slot_rot = np.zeros((J, S), dtype=bool)
        self.slot_axis = np.zeros((J, S, 3))
        self.slot_axis[..., 2] = 1.0
        for j in plan.joint_ops:
            base[j.index, :3, 3] = j.offset
            if j.rest is not None:
                base[j.index, :3, :3] = j.rest
            for k, op in enumerate(j.dofs):
                self.slot_dof[j.index, k] = op.dof
                self.slot_used[j.index, k] = True
                self.slot_rot[j.index, k] = not op.translation
                self.slot_axis[j.index, k] = op.axis
        self.base = base
        a = self.slot_axis
        self._aa = a[..., :, None] * a[..., None, :]  # (J, S, 3, 3)
        self._K = np.zeros((J, S, 3, 3))
        self._K[..., 0, 1], self._K[..., 0, 2], self._K[..., 1, 2] = -a[..., 2], a[..., 1], -a[..., 0]
        self._K[..., 1, 0], self._K[..., 2, 0], self._K[..., 2, 1] = a[..., 2], -a[..., 1], a[..., 0]
        self.levels = [np.flatnonzero(depth == d) for d in range(1, int(depth.max()) + 1)] if J > 1 else []
        self.root = int(np.flatnonzero(depth == 0)[0])
        # per DOF: its (joint, slot)
        self.dof_slot = np.zeros((D, 2), dtype=np.intp)
        for j in range(J):
            for k in range(S):
                if self.slot_used[j, k]:
                    self.dof_slot[self.slot_dof[j, k]] = (j, k)

    def world(self, poses: np.ndarray, want_axes: bool = False):
        """Like :meth:`FKPlan.world` but for poses (F, D) with frames FIRST; returns frame-last views."""
        n = poses.shape[0]
        src = poses if poses.shape[1] else np.zeros((n, 1))  # a tree without DOFs still has slots
        q = np.where(self.slot_used, src[:, self.slot_dof], 0.0)  # (F, J, S)
        rot = self.slot_rot
        c, s = np.cos(q), np.sin(q)
        M = np.zeros((n,) + self.slot_used.shape + (4, 4))
        M[..., 3, 3] = 1.0
        Rm = (np.eye(3) * c[..., None, None] + self._K * s[..., None, None]
              + self._aa * (1.0 - c)[..., None, None])
        M[..., :3, :3] = np.where(rot[..., None, None], Rm, np.eye(3))
        M[..., :3, 3] = np.where(rot[..., None], 0.0, self.slot_axis * q[..., None])
        # chain each joint's DOFs: prefix[k] = base @ M_0 @ ... @ M_{k-1}
        prefix = np.empty((n, self.n_joints, self.n_slots + 1, 4, 4))
        prefix[:, :, 0] = self.base
        for k in range(self.n_slots):
            prefix[:, :, k + 1] = prefix[:, :, k] @ M[:, :, k]
        local = prefix[:, :, -1]
        W = np.empty((n, self.n_joints, 4, 4))
        W[:, self.root] = local[:, self.root]
        for idx in self.levels:
            W[:, idx] = W[:, self.parents[idx]] @ local[:, idx]
        Wt = W.transpose(1, 2, 3, 0)
        if not want_axes:
            return Wt
        parent_W = np.where((self.parents >= 0)[None, :, None, None], W[:, np.maximum(self.parents, 0)], np.eye(4))
        js, ks = self.dof_slot[:, 0], self.dof_slot[:, 1]
        before = parent_W[:, js] @ prefix[:, js, ks]  # (F, D, 4, 4): world frame just before each DOF
        axes = np.einsum("fdij,dj->fdi", before[..., :3, :3], self.slot_axis[js, ks])
        pivots = before[..., :3, 3]
        return Wt, axes.transpose(1, 2, 0), pivots.transpose(1, 2, 0)


def compile_plan(parents, offsets, rest_matrices, dof_specs, n_dofs) -> FKPlan:
    """Build an :class:`FKPlan`.

    Parameters
    ----------
    parents : (J,) int
        Parent index per joint (-1 for the root), joints in topological order.
    offsets : (J, 3) float
        Rest offsets in the parent's frame (metres).
    rest_matrices : (J, 3, 3) float
        Rest rotations relative to the parent.
    dof_specs : list of list of (dof_index, is_translation, axis)
        Per joint, its DOFs in application order.
    n_dofs : int
        Length of a pose vector.
    """
    ops = []
    trig = 0
    for j, parent in enumerate(parents):
        rest = np.asarray(rest_matrices[j], dtype=np.float64)
        rest = None if np.array_equal(rest, np.eye(3)) else rest
        dofs = []
        for dof_index, is_translation, axis in dof_specs[j]:
            axis = np.asarray(axis, dtype=np.float64)
            dofs.append(_DofOp(int(dof_index), bool(is_translation), axis, axis_code(axis),
                               -1 if is_translation else trig))
            if not is_translation:
                trig += 1
        off = np.asarray(offsets[j], dtype=np.float64)
        ops.append(_JointOp(j, int(parent), off, tuple(int(k) for k in np.flatnonzero(off)), rest, dofs))
    return FKPlan(ops, n_dofs)
