"""Our poses (``(F, D)`` over a skeleton's DOFs) <-> MuJoCo ``qpos`` / ``qvel``.

The MJCF (:mod:`dynamics.mjcf`) has one body per skeleton joint, listed depth first, and one hinge
(or slide) per DOF in the joint's DOF order, so a non-root DOF is one ``qpos`` and one ``qvel``
entry at addresses this module computes before MuJoCo compiles anything (the model checks them
against MuJoCo's afterwards). The root (``pelvis``: ``tx ty tz`` then ``yaw pitch roll``) may
become one free joint instead: position = ``offset + R_rest @ (tx, ty, tz)``, orientation =
``q_rest * q(yaw) * q(pitch) * q(roll)`` stored w-first in ``qpos[3:7]``.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import ShapeError, SkeletonError
from kinematics.rotations import (
    as_scipy,
    matrix_from_quat,
    quat_from_axis_angle,
    quat_multiply,
    quat_normalize,
)

__all__ = ["PoseMap"]

_AXES = np.eye(3)


class PoseMap:
    """The ``qpos`` / ``qvel`` layout of a skeleton's MuJoCo model and the maps both ways.

    Parameters
    ----------
    skeleton : Skeleton
        The joint tree; its first joint is the root.
    free_root : bool or None
        Make the root one free joint (None: when its DOFs allow it: 3 translations then 3
        rotations about coordinate axes).

    Attributes
    ----------
    dofs : tuple of str
        Our DOF names, ``(D,)``.
    root_name : str
        The root joint's name.
    free_root : bool
        Whether the root is a free joint.
    root_dofs : ndarray of int, shape (6,)
        Indices into :attr:`dofs` of the root's DOFs (translations then rotations).
    root_seq : str
        The root rotations' Euler sequence (``"ZYX"`` for yaw, pitch, roll); empty when the root
        cannot be free.
    root_signs : ndarray, shape (3,), or None
        Sign of each root rotation axis along its coordinate axis.
    root_translation_axes : ndarray, shape (3, 3), or None
        Columns: the root's translation axes (in the root's parent frame before its rest rotation).
    root_offset : ndarray, shape (3,)
        The root joint's offset, m.
    root_rest : ndarray, shape (4,)
        The root joint's rest rotation, w first.
    qadr, vadr : ndarray of int, shape (D,)
        ``qpos`` / ``qvel`` address of each DOF carried by a hinge or slide; -1 for the free
        root's DOFs.
    hinge : ndarray of int
        Indices into :attr:`dofs` of the DOFs carried by a hinge or slide.
    nq, nv : int
        Lengths of ``qpos`` and ``qvel``.
    free_qadr, free_vadr : int or None
        ``qpos`` / ``qvel`` address of the free joint (None without a free root).
    actuated_dofs : tuple of str
        The DOFs with a servo (every DOF but the free root's), ``(A,)``.
    act_dof : ndarray of int, shape (A,)
        Indices into :attr:`dofs` of :attr:`actuated_dofs`.
    act_qadr, act_dofadr : ndarray of int, shape (A,)
        ``qpos`` / ``qvel`` addresses of :attr:`actuated_dofs`.
    """

    def __init__(self, skeleton, free_root: bool | None = None):
        self.skeleton = skeleton
        self.dofs = tuple(skeleton.dofs)
        self._analyse_root(free_root)
        self._layout()

    def _analyse_root(self, free_root):
        sk = self.skeleton
        root = sk.joints[0]
        self.root_name = root.name
        kinds = [d.kind for d in root.dofs]
        axes = [np.asarray(d.axis, dtype=float) for d in root.dofs]
        ok = (len(kinds) == 6 and kinds == ["translation"] * 3 + ["rotation"] * 3
              and abs(np.linalg.det(np.array(axes[:3]))) > 1e-9)
        seq = ""
        if ok:
            for ax in axes[3:]:
                hit = np.flatnonzero(np.isclose(np.abs(ax), 1.0, atol=1e-12))
                if len(hit) != 1:
                    ok = False
                    break
                seq += "XYZ"[int(hit[0])]
            ok = ok and seq[0] != seq[1] and seq[1] != seq[2]
        if free_root is None:
            free_root = ok
        if free_root and not ok:
            raise SkeletonError(f"joint {root.name!r}: a free root needs DOFs 3 translations then 3 rotations "
                                f"about coordinate axes (got kinds {kinds}); pass free_root=False")
        self.free_root = bool(free_root)
        self.root_seq = seq
        self.root_signs = np.array([np.sign(ax[np.argmax(np.abs(ax))]) for ax in axes[3:]]) if ok else None
        self.root_translation_axes = np.array(axes[:3]).T if ok else None  # (3, 3) columns = translation axes
        self.root_offset = np.asarray(root.offset, dtype=float)
        self.root_rest = np.asarray(getattr(root, "rest_rotation", (1, 0, 0, 0)), dtype=float)
        self.root_dofs = np.array([self.dofs.index(f"{root.name}.{d.name}") for d in root.dofs], dtype=int)

    def _layout(self):
        """qpos / qvel addresses in the order the MJCF lists bodies (depth first) and joints."""
        children: dict = {}
        for j in self.skeleton.joints:
            children.setdefault(j.parent, []).append(j)
        D = len(self.dofs)
        self.qadr = np.full(D, -1, dtype=int)
        self.vadr = np.full(D, -1, dtype=int)
        self.free_qadr = self.free_vadr = None
        qa = va = 0
        stack = list(reversed(children.get(None, [])))
        while stack:
            j = stack.pop()
            if j.parent is None and self.free_root:
                self.free_qadr, self.free_vadr = qa, va
                qa, va = qa + 7, va + 6
            else:
                for d in j.dofs:
                    i = self.dofs.index(f"{j.name}.{d.name}")
                    self.qadr[i], self.vadr[i] = qa, va
                    qa, va = qa + 1, va + 1
            stack.extend(reversed(children.get(j.name, [])))
        self.hinge = np.flatnonzero(self.qadr >= 0)
        self.nq, self.nv = qa, va
        root = set(self.root_dofs.tolist()) if self.free_root else set()
        self.actuated_dofs = tuple(n for i, n in enumerate(self.dofs) if i not in root)
        self.act_dof = np.array([self.dofs.index(n) for n in self.actuated_dofs], dtype=int)
        self.act_dofadr = self.vadr[self.act_dof]
        self.act_qadr = self.qadr[self.act_dof]

    def to_qpos(self, poses) -> np.ndarray:
        """Our poses to MuJoCo ``qpos``.

        Parameters
        ----------
        poses : array_like, shape (F, D) or (D,)
            Poses over :attr:`dofs` (radians / metres).

        Returns
        -------
        ndarray, shape (F, nq) or (nq,)
            ``qpos``; with a free root, ``qpos[0:3]`` is the pelvis position and ``qpos[3:7]`` its
            quaternion, w first.
        """
        p = np.asarray(poses, dtype=float)
        D = len(self.dofs)
        if p.ndim not in (1, 2) or p.shape[-1] != D:
            raise ShapeError(f"poses: shape {p.shape} is not (F, {D}) or ({D},) over the figure's DOFs")
        single = p.ndim == 1
        p = np.atleast_2d(p)
        if not np.all(np.isfinite(p)):
            f, d = np.argwhere(~np.isfinite(p))[0]
            raise ShapeError(f"poses: non-finite value at frame {f}, DOF {self.dofs[d]!r}")
        q = np.zeros((p.shape[0], self.nq))
        if self.free_root:
            q[:, self.qadr[self.hinge]] = p[:, self.hinge]
            fa = self.free_qadr
            t = p[:, self.root_dofs[:3]]
            q[:, fa:fa + 3] = (self.root_offset
                               + (t @ self.root_translation_axes.T) @ matrix_from_quat(self.root_rest).T)
            quat = np.broadcast_to(self.root_rest, (p.shape[0], 4))
            for k in range(3):
                ax = _AXES["XYZ".index(self.root_seq[k])] * self.root_signs[k]
                quat = quat_multiply(quat, quat_from_axis_angle(ax, p[:, self.root_dofs[3 + k]]))
            q[:, fa + 3:fa + 7] = quat
        else:
            q[:, self.qadr] = p
        return q[0] if single else q

    def from_qpos(self, qpos, unwrap: bool = True) -> np.ndarray:
        """MuJoCo ``qpos`` back to our poses.

        Parameters
        ----------
        qpos : array_like, shape (F, nq) or (nq,)
        unwrap : bool
            Unwrap the root's Euler angles along frames (no 2 pi jumps in a time series).

        Returns
        -------
        ndarray, shape (F, D) or (D,)
            Poses; the root's angles come from the free joint's quaternion (a different but
            equivalent triple at the Euler singularity, pitch = +-90 degrees).
        """
        q = np.asarray(qpos, dtype=float)
        if q.ndim not in (1, 2) or q.shape[-1] != self.nq:
            raise ShapeError(f"qpos: shape {q.shape} is not (F, {self.nq}) or ({self.nq},)")
        single = q.ndim == 1
        q = np.atleast_2d(q)
        out = np.zeros((q.shape[0], len(self.dofs)))
        out[:, self.hinge] = q[:, self.qadr[self.hinge]]
        if self.free_root:
            fa = self.free_qadr
            local = (q[:, fa:fa + 3] - self.root_offset) @ matrix_from_quat(self.root_rest)
            out[:, self.root_dofs[:3]] = np.linalg.solve(self.root_translation_axes, local.T).T
            quat = q[:, fa + 3:fa + 7]
            quat = quat_normalize(quat)  # MuJoCo integrates the free joint's quaternion off unit norm
            rel = quat_multiply(np.broadcast_to(self.root_rest * [1, -1, -1, -1], quat.shape), quat)
            ang = as_scipy(rel).as_euler(self.root_seq).reshape(-1, 3) * self.root_signs
            if unwrap and len(ang) > 1:
                ang = np.unwrap(ang, axis=0)
            out[:, self.root_dofs[3:]] = ang
        return out[0] if single else out

    def qvel_from_qpos(self, qpos, dt: float) -> np.ndarray:
        """Backward-difference velocities ``v_k = (q_k - q_{k-1}) / dt`` on the manifold.

        Parameters
        ----------
        qpos : ndarray, shape (F, nq)
        dt : float
            Seconds between frames.

        Returns
        -------
        ndarray, shape (F, nv)
            ``v_0`` repeats ``v_1`` (a one-frame clip has zero velocity).
        """
        q = np.atleast_2d(np.asarray(qpos, dtype=float))
        v = np.zeros((len(q), self.nv))
        dq = q[1:] - q[:-1]
        if not self.free_root:  # hinges and slides only: qpos and qvel share addresses
            v[1:] = dq / dt
        else:
            v[1:, self.vadr[self.hinge]] = dq[:, self.qadr[self.hinge]] / dt
            fa, va = self.free_qadr, self.free_vadr
            v[1:, va:va + 3] = dq[:, fa:fa + 3] / dt
            # body-frame angular velocity: log(conj(q_{k-1}) q_k) / dt
            a = q[:-1, fa + 3:fa + 7] * [1, -1, -1, -1]
            rel = quat_multiply(a, q[1:, fa + 3:fa + 7])
            v[1:, va + 3:va + 6] = as_scipy(rel).as_rotvec().reshape(-1, 3) / dt
        if len(q) > 1:
            v[0] = v[1]
        return v
