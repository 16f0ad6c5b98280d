"""Batched forward kinematics in a frame-last ("structure of arrays") layout: the numpy engine.

``Skeleton.fk`` and the Jacobians run the compiled kernels of :mod:`kinematics.kernels`, which
read the same plan packed into one array (:func:`pack_plan`); this numpy engine is their twin
and the tests' oracle (``Skeleton._world_numpy``). It is on no call path that evaluates poses:
the kernel is faster at every batch size (figures: ``bench/fk.py``, in ``bench/RESULTS.md``).
The one other user is :meth:`Skeleton.rest_world_rotations`, which evaluates the all-zero pose
with :class:`SmallPlan` while a skeleton is built, before any kernel is loaded.

The tree is compiled once into a plan. Evaluation walks it once, parents first, with every
quantity held with the frames LAST, so one numpy call works on many contiguous numbers and there
is no Python loop over frames. The buffer is stored column-major per joint:

* ``W[j, c, :3, :]`` (3, F) is column ``c`` of joint ``j``'s world rotation (``c`` < 3) or its
  world position (``c`` = 3); ``W[j, c, 3, :]`` is the constant bottom row ``(0, 0, 0, 1)``.

:meth:`FKPlan.world` returns the row-major view ``W.transpose(0, 2, 1, 3)`` (J, 4, 4, F). Column
major makes the columns that an update touches contiguous blocks of ``3 F`` numbers.

How the work is kept small (each choice was measured with ``bench/fk.py``; the measurements and
what was tried and dropped are in ``bench/RESULTS.md``, section "Issue 21: figures moved out of
the code"):

* A rotation about a signed coordinate axis (every DOF of the human) is applied as a mix of the
  two columns it changes (rotating about ``e_i`` leaves column ``i`` alone): three array
  operations on that (2, 3, F) column pair instead of a 3x3 product. General axes fall back to
  Rodrigues' formula.
* The first rotation of a joint reads its parent's columns and writes its own, so a child's
  rotation is never first copied from its parent.
* cos and sin come from one vectorised ``tan`` of the half angle, with the axis sign folded into
  the angle. They are computed a few joints at a time (:attr:`FKPlan.TRIG_GROUP` angles), right
  before those joints, into a small scratch reused by every group, so they are still in cache
  when the column updates read them.
* Frames are evaluated in equal blocks of at most :attr:`FKPlan.BLOCK`, which keeps one joint's
  working set near the per-core L2 cache.
* Each update is an ``out=`` / in-place numpy call on views of the output; the only temporaries
  are the trig scratch and two small arrays reused by every joint.
* The output is allocated with ``np.empty`` and only the constant bottom row is written besides
  the computed 3x4 part (a zero-filled buffer can cost an extra pass over the whole output when
  the allocator hands back reused memory).

:class:`SmallPlan`, a 4x4 ``matmul`` layout with arithmetic of its own (Rodrigues' formula per
DOF, one product per tree level), evaluates a handful of poses for the oracle (few numpy calls)
and checks :class:`FKPlan`'s shortcuts in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .rotations import skew

__all__ = ["FKPlan", "SmallPlan", "compile_plan", "axis_code", "pack_plan"]

_AXIS_TOL = 1e-15
# columns mixed by a rotation about e_0, e_1, e_2, as basic slices (views, no copies)
_PAIR = (slice(1, 3), slice(0, 3, 2), slice(0, 2))
# the bottom row of a homogeneous transform, broadcast over (J, 4 columns, F)
_BOTTOM = np.array([0.0, 0.0, 0.0, 1.0])[:, None]


def axis_code(axis: np.ndarray) -> tuple[int, float] | None:
    """Return ``(i, sign)`` if ``axis`` is ``sign * e_i`` exactly (to 1e-15), else ``None``."""
    axis = np.asarray(axis, dtype=np.float64)
    i = int(np.argmax(np.abs(axis)))
    others = np.delete(axis, i)
    if np.all(np.abs(others) <= _AXIS_TOL) and abs(abs(axis[i]) - 1.0) <= _AXIS_TOL:
        return i, float(np.sign(axis[i]))
    return None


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

    #: most frames per evaluation block (see :meth:`world`); a batch is split into equal blocks
    #: of at most this many frames (10,000 poses: two blocks of 5,000). Smaller blocks keep one
    #: joint's working set (its and its parent's columns, the scratch) nearer the 2 MB per-core
    #: L2 cache but pay the fixed cost of a few hundred numpy calls per block more often (the
    #: block sizes measured: ``bench/RESULTS.md``).
    BLOCK = 6144
    #: most rotation angles per trig group (see ``__init__``): fewer numpy calls than one joint at
    #: a time, while the group's trig stays in cache (the group sizes measured: ``bench/RESULTS.md``)
    TRIG_GROUP = 6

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
        self.rot_half_sign = (0.5 * axis_sign * self.pair_sign)[:, None]
        # The trig of the rotation angles is computed in groups of consecutive joints (at most
        # TRIG_GROUP angles), right before the group's first joint, into a small scratch reused
        # by every group, so it is still in cache when the column updates read it (a whole-table
        # pass over all DOFs streams its table through memory twice; one joint at a time makes 8
        # numpy calls per joint instead of per group; measured: bench/RESULTS.md). Per joint: the
        # group it starts (pose rows, half signs, size) or None.
        self._trig_row = []  # per joint: row of its first angle in the group scratch
        group_rows: list[int] = []
        starts: list[int] = []
        for n, j in enumerate(joint_ops):
            rows = [op.trig for op in j.dofs if not op.translation]
            if rows and (not group_rows or len(group_rows) + len(rows) > self.TRIG_GROUP):
                starts.append(n)
                group_rows = []
            self._trig_row.append(len(group_rows))
            group_rows += rows
        bounds = starts + [len(joint_ops)]
        self._joint_trig: list[tuple | None] = [None] * len(joint_ops)
        for a, b in zip(bounds[:-1], bounds[1:]):
            rows = [op.trig for j in joint_ops[a:b] for op in j.dofs if not op.translation]
            row_idx = self.rot_dofs[rows]
            src: np.ndarray | slice = row_idx
            if np.array_equal(row_idx, np.arange(row_idx[0], row_idx[0] + row_idx.size)):
                src = slice(int(row_idx[0]), int(row_idx[0]) + row_idx.size)  # a view of the pose rows
            self._joint_trig[a] = (src, self.rot_half_sign[rows], len(rows))
        self._max_rot = max((t[2] for t in self._joint_trig if t is not None), default=0)
        # Per joint, everything _fill reads as plain tuples (no attribute lookups per block):
        # (index, parent, offset, non-zero offset components, rest, ops) with ops of
        # (translation, code or None, scratch row or -1, dof index, axis).
        self._ops: list[tuple] = []
        for n, j in enumerate(joint_ops):
            ops, r = [], self._trig_row[n]
            for op in j.dofs:
                if op.translation:
                    ops.append((True, op.code, -1, op.dof, op.axis))
                else:
                    ops.append((False, op.code, r, op.dof, op.axis))
                    r += 1
            self._ops.append((j.index, j.parent, j.offset, j.offset_nz, j.rest, ops))

    @staticmethod
    def _trig(angles: np.ndarray, half_sign: np.ndarray, cos: np.ndarray, sin2: np.ndarray) -> None:
        """Fill ``cos`` (k, F) and ``sin2`` (k, 2, 1, F) for rotation angles ``angles`` (k, F).

        ``sin2[:, 0] = pair_sign * sign * sin q`` and ``sin2[:, 1] = -sin2[:, 0]``: the sign of a
        ``-e_i`` axis and the order of the column pair (see :meth:`_fill`) are folded into the
        angle (cos is even, sin odd), so the per-DOF update needs no extra sign operation. For a
        general axis ``sin2[:, 0]`` is sin q. The trailing unit axis broadcasts over the 3 rows
        of a column pair.

        Uses the half-angle tangent, ``t = tan(q/2)``, ``cos q = 2/(1+t^2) - 1``,
        ``sin q = t 2/(1+t^2)``: numpy's float64 ``tan`` is vectorised (SIMD) while its ``sin`` and
        ``cos`` are not, so this is faster than calling both (``bench/RESULTS.md``), at a few ulp
        of accuracy.
        Eight in-place passes over the ``k`` rows, no temporaries.
        """
        t = cos  # the tangent lives in the cos rows, which are overwritten last
        np.multiply(angles, half_sign, out=t)  # half_sign (k, 1) = 0.5 * pair_sign * sign
        np.tan(t, out=t)
        s, inv = sin2[:, 0, 0], sin2[:, 1, 0]  # inv = 2/(1+t^2) waits in the -sin rows
        np.multiply(t, t, out=inv)
        inv += 1.0
        np.divide(2.0, inv, out=inv)
        np.multiply(t, inv, out=s)
        np.subtract(inv, 1.0, out=cos)
        np.negative(s, out=inv)

    def world(self, q_t: np.ndarray, want_axes: bool = False, block: int | None = None):
        """World transforms of every joint for every frame, frame-last.

        Parameters
        ----------
        q_t : ndarray, shape (D, F)
            Poses, one column per frame (radians / metres).
        want_axes : bool
            Also return each DOF's world axis and the world point it acts at.
        block : int, optional
            Most frames per pass (default :attr:`BLOCK`); the batch is split into equal blocks
            of at most this size. Each block is evaluated with whole-array operations, there is
            no loop over single frames; the result does not depend on the block size.

        Returns
        -------
        W : ndarray, shape (J, 4, 4, F)
            World transforms; ``W[j, :, :, f]`` is joint ``j`` in frame ``f``. A view (axes 1 and
            2 swapped) of the column-major buffer described in the module docstring.
        axes, pivots : ndarray, shape (D, 3, F)
            Only with ``want_axes``: the world axis of each DOF and the world position of its
            joint origin at the moment the DOF acts (rotations turn about it).
        """
        n_frames = q_t.shape[1]
        block = self.BLOCK if block is None else max(1, int(block))
        block = max(1, -(-n_frames // max(1, -(-n_frames // block))))  # equal blocks, none larger than asked
        # np.empty, not zeros: _fill writes every entry of the 3x4 part, so only the constant
        # bottom row is written here (zeros would add a full pass over the buffer when the
        # allocator hands back reused memory)
        W = np.empty((self.n_joints, 4, 4, n_frames))
        W[:, :, 3, :] = _BOTTOM
        axes = pivots = None
        if want_axes:
            axes = np.zeros((self.n_dofs, 3, n_frames))
            pivots = np.zeros((self.n_dofs, 3, n_frames))
        b = max(1, min(block, n_frames))
        m = self._max_rot
        # scratch shared by all joints and blocks: one joint's cos and (sin, -sin), one position
        # and one column-pair temporary
        work = (np.empty((m, b)), np.empty((m, 2, 1, b)), np.empty((3, b)), np.empty((2, 3, b)))
        for f0 in range(0, n_frames, block):
            sl = slice(f0, min(f0 + block, n_frames))
            n = sl.stop - sl.start
            wk = work if n == b else tuple(w[..., :n] for w in work)
            self._fill(W[..., sl], q_t[:, sl], None if axes is None else axes[..., sl],
                       None if pivots is None else pivots[..., sl], wk)
        W = W.transpose(0, 2, 1, 3)
        if want_axes:
            return W, axes, pivots
        return W

    def _fill(self, W, q_t, axes, pivots, work) -> None:
        """Evaluate one block of frames into the column-major views ``W`` (J, 4, 4, B) and
        ``axes`` / ``pivots`` (D, 3, B); ``work`` is the scratch made by :meth:`world`."""
        want_axes = axes is not None
        cos, sin2, t1, t2 = work
        trig = self._trig
        for (ji, parent, offset, nz, rest, ops), jt in zip(self._ops, self._joint_trig):
            if jt is not None:  # this joint starts a trig group: its angles and the next joints'
                src, half, k = jt
                trig(q_t[src] if isinstance(src, slice) else q_t.take(src, axis=0), half, cos[:k], sin2[:k])
            C = W[ji]
            R, p = C[:3, :3], C[3, :3]  # R[c] is column c (3, B), p the position (3, B)
            if parent < 0:
                R[...] = (np.eye(3) if rest is None else rest).T[:, :, None]
                p[...] = offset[:, None]
            else:
                P = W[parent]
                Rp, pp = P[:3, :3], P[3, :3]
                # p = pp + Rp @ offset, over the offset's non-zero components only
                if nz:
                    np.multiply(Rp[nz[0]], offset[nz[0]], out=p)
                    p += pp
                    for k in nz[1:]:
                        np.multiply(Rp[k], offset[k], out=t1)
                        p += t1
                else:
                    p[...] = pp
                first = ops[0] if ops else None
                if rest is not None:
                    # (Rp @ rest)[:, j] = sum_k Rp[:, k] rest[k, j]
                    R[...] = np.einsum("kif,kj->jif", Rp, rest)
                elif first is not None and not first[0] and first[1] is not None:
                    # the first rotation reads the parent's columns and writes this joint's, so
                    # the parent's rotation is never copied first: a' = a c + b s, b' = b c - a s
                    _, (i, sgn), r, dof, _ = first
                    pair = _PAIR[i]
                    R[i] = Rp[i]
                    Xp = Rp[pair]
                    np.multiply(Xp, cos[r], out=R[pair])
                    np.multiply(Xp[::-1], sin2[r], out=t2)
                    R[pair] += t2
                    if want_axes:
                        pivots[dof] = p
                        np.multiply(R[i], sgn, out=axes[dof])
                    ops = ops[1:]
                else:
                    R[...] = Rp
            for is_t, code, r, dof, axis in ops:
                if is_t:
                    if code is not None:
                        i, sgn = code
                        world_axis = R[i] * sgn if sgn < 0 else R[i]
                    else:
                        world_axis = np.einsum("kif,k->if", R, axis)
                    if want_axes:
                        axes[dof] = world_axis
                        pivots[dof] = p
                    np.multiply(world_axis, q_t[dof], out=t1)
                    p += t1
                    continue
                if want_axes:
                    pivots[dof] = p
                if code is not None:
                    # R @ Rot(e_i) on the column pair X: a' = a c + b s, b' = b c - a s
                    i, sgn = code
                    X = R[_PAIR[i]]
                    np.multiply(X[::-1], sin2[r], out=t2)
                    X *= cos[r]
                    X += t2
                    if want_axes:
                        np.multiply(R[i], sgn, out=axes[dof])
                else:
                    # Rodrigues, column by column: R' = c R + s R [a]x + (1 - c) (R a) a^T
                    c, s = cos[r], sin2[r, 0]
                    Ra = np.einsum("kif,k->if", R, axis)
                    RK = np.einsum("kif,kj->jif", R, skew(axis))
                    R[...] = R * c + RK * s + Ra[None] * axis[:, None, None] * (1.0 - c)
                    if want_axes:
                        axes[dof] = Ra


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
        for ji in range(J):
            for k in range(S):
                if self.slot_used[ji, k]:
                    self.dof_slot[self.slot_dof[ji, k]] = (ji, k)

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
        rest_j = np.asarray(rest_matrices[j], dtype=np.float64)
        rest = None if np.array_equal(rest_j, np.eye(3)) else rest_j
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


def pack_plan(plan: FKPlan) -> np.ndarray:
    """The plan as one float64 array, the data of the compiled kernels (:mod:`kinematics.kernels`).

    One array (not several) because every array argument costs the kernel's Python call
    about as much as a small ``np.empty``; indices are stored as floats (exact below 2**53).

    Layout: a header ``[J, D, R, 0, 0, 0, 0, 0]`` (joints, DOFs, rotation DOFs), then ``parent``
    (J), ``op_start`` (J + 1: joint ``j``'s DOF ops are ops ``op_start[j] .. op_start[j+1]-1``),
    ``has_rest`` (J), ``offset`` (J, 3), ``rest`` (J, 3, 3) row-major (identity when absent), and
    per DOF op, in application order, ``[pose index, kind, sign, ux, uy, uz]`` with kind 0-2 a
    rotation about ``sign * e_kind``, 3 a rotation about the unit axis ``u``, 4 a translation
    along ``u``. Axis signs are applied to the angle (cos is even, sin odd).

    Returns
    -------
    ndarray, shape (8 + 15 J + 1 + 6 D,)
    """
    J, D = plan.n_joints, plan.n_dofs
    ops = [op for j in plan.joint_ops for op in j.dofs]
    starts = np.cumsum([0] + [len(j.dofs) for j in plan.joint_ops])
    rest = np.array([np.eye(3) if j.rest is None else j.rest for j in plan.joint_ops]).reshape(J, 9)
    table = np.zeros((len(ops), 6))
    for k, op in enumerate(ops):
        if op.translation:
            table[k] = (op.dof, 4, 1.0, *op.axis)
        elif op.code is not None:
            table[k] = (op.dof, op.code[0], op.code[1], *op.axis)
        else:
            table[k] = (op.dof, 3, 1.0, *op.axis)
    header = [J, D, sum(not op.translation for op in ops), 0, 0, 0, 0, 0]
    return np.concatenate([np.asarray(header, dtype=np.float64),
                           [j.parent for j in plan.joint_ops], starts,
                           [0.0 if j.rest is None else 1.0 for j in plan.joint_ops],
                           np.array([j.offset for j in plan.joint_ops]).reshape(-1), rest.reshape(-1),
                           table.reshape(-1)]).astype(np.float64)
