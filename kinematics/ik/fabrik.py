"""FABRIK (Aristidou & Lasenby 2011) on a skeleton chain, mapped back onto its DOFs.

FABRIK moves joint *positions*: a backward pass pulls the chain from the target toward the base
keeping bone lengths, a forward pass re-anchors the base. Constraints act in the forward pass:

- a cone at a joint keeps the angle between its bone and the bone before it (for the first
  joint: its bone's direction with the joint's DOFs at zero) within the cone's half-angle;
- a one-DOF joint is a hinge: its bone stays in the plane normal to the hinge axis.

The positions are then turned into DOF values joint by joint from the base: each joint's
rotation DOFs are set so that its bone points where FABRIK put it — exactly (Davenport angles)
for three consecutively orthogonal rotation axes, by per-axis alignment sweeps otherwise — and
clamped to the DOF limits. The next FABRIK iteration starts from the forward kinematics of that
pose, so what is reported is always what the DOFs produce.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError, unknown_name
from .analytic import axis_rotation, davenport_angles
from .reach_bound import beyond_reach
from .result import IKResult
from .tasks import Position

__all__ = ["solve_fabrik", "fabrik_positions"]


def _unit(v):
    n = np.linalg.norm(v)
    return v / n if n > 1e-15 else v


def _limit_cone(d, ref, angle):
    """Direction d turned toward ref so that angle(d, ref) <= angle."""
    c = float(np.clip(d @ ref, -1, 1))
    if np.arccos(c) <= angle:
        return d
    perp = d - c * ref
    if np.linalg.norm(perp) < 1e-12:  # straight back: pick any side
        perp = np.cross(ref, [1.0, 0.0, 0.0])
        if np.linalg.norm(perp) < 1e-9:
            perp = np.cross(ref, [0.0, 1.0, 0.0])
    perp = _unit(perp)
    return np.cos(angle) * ref + np.sin(angle) * perp


def fabrik_positions(points, target, cones=None, hinges=None, ref0=None, iterations=1):
    """FABRIK passes on chain points.

    Parameters
    ----------
    points : ndarray, shape (n + 1, 3)
        Base, joints, effector (metres).
    target : ndarray, shape (3,)
    cones : sequence of float or None, length n
        Half-angle per bone's joint (radians), ``None`` for none.
    hinges : sequence of ndarray (3,) or None, length n
        World hinge axis per bone's joint (bone stays normal to it), ``None`` for none.
    ref0 : ndarray, shape (3,), optional
        Reference direction for the first bone's cone.
    iterations : int

    Returns
    -------
    ndarray, shape (n + 1, 3)
    """
    P = np.array(points, dtype=float)
    n = len(P) - 1
    d = np.linalg.norm(np.diff(P, axis=0), axis=1)
    base = P[0].copy()
    cones = cones if cones is not None else [None] * n
    hinges = hinges if hinges is not None else [None] * n
    for _ in range(iterations):
        P[n] = target
        for i in range(n - 1, -1, -1):
            P[i] = P[i + 1] + d[i] * _unit(P[i] - P[i + 1])
        P[0] = base
        prev = ref0
        for i in range(n):
            u = _unit(P[i + 1] - P[i])
            if hinges[i] is not None:
                h = hinges[i]
                u2 = u - h * (h @ u)
                if np.linalg.norm(u2) > 1e-12:
                    u = _unit(u2)
            if cones[i] is not None and prev is not None:
                u = _limit_cone(u, prev, cones[i])
            P[i + 1] = P[i] + d[i] * u
            prev = u
    return P


def _align_joint(skeleton, pose, j, dofs, R_before, b_local, u):
    """Set the rotation DOFs of joint j so that R_before @ R(q) @ b_local points along u."""
    axes = [np.asarray(skeleton.dof_axis[k], dtype=float) for k in dofs]
    b = _unit(b_local)
    target_local = R_before.T @ u
    lo, hi = skeleton.lower[dofs], skeleton.upper[dofs]
    cur = pose[dofs].copy()
    if len(dofs) == 3 and abs(axes[0] @ axes[1]) < 1e-9 and abs(axes[1] @ axes[2]) < 1e-9:
        # minimal rotation from the current bone direction to the target, then exact Davenport
        Rc = axis_rotation(axes[0], cur[0]) @ axis_rotation(axes[1], cur[1]) @ axis_rotation(axes[2], cur[2])
        c = Rc @ b
        w = np.cross(c, target_local)
        s, co = np.linalg.norm(w), float(np.clip(c @ target_local, -1, 1))
        if s < 1e-12:
            Rs = np.eye(3) if co > 0 else axis_rotation(_unit(np.cross(c, [1.0, 0.0, 0.0]) if abs(c[0]) < 0.9
                                                     else np.cross(c, [0.0, 1.0, 0.0])), np.pi)
        else:
            Rs = axis_rotation(w / s, np.arctan2(s, co))
        q, _ = davenport_angles(Rs @ Rc, axes, cur, lo, hi)
        return np.clip(q, lo, hi)
    q = cur
    for _ in range(12):  # per-axis alignment sweeps (hinges: one exact step)
        for s_i in range(len(dofs)):
            pre = np.eye(3)
            for t in range(s_i):
                pre = pre @ axis_rotation(axes[t], q[t])
            post = np.eye(3)
            for t in range(s_i + 1, len(dofs)):
                post = post @ axis_rotation(axes[t], q[t])
            a = axes[s_i]
            x = post @ b
            y = pre.T @ target_local
            xp, yp = x - a * (a @ x), y - a * (a @ y)
            if np.linalg.norm(xp) < 1e-12 or np.linalg.norm(yp) < 1e-12:
                continue
            q[s_i] = np.clip(np.arctan2(a @ np.cross(xp, yp), xp @ yp), lo[s_i], hi[s_i])
    return q


def solve_fabrik(skeleton, tasks, pose=None, dofs=None, max_iterations=None, cone=None, cones=None,
                 base=None, tolerance=None):
    """:func:`kinematics.ik.solve` with ``method="fabrik"``: one Position task on a chain.

    Parameters
    ----------
    cone : float, optional
        Half-angle (radians) for every joint of the chain with more than one DOF.
    cones : mapping joint name -> float, optional
        Per-joint half-angles (override ``cone``).
    base : str, optional
        First joint of the chain; default the highest ancestor owning a solved DOF (``dofs``) or
        the root's child chain.
    """
    if isinstance(tasks, Position):
        tasks = [tasks]
    tasks = list(tasks)
    if len(tasks) != 1 or not isinstance(tasks[0], Position):
        raise SolverError("fabrik: exactly one Position task is supported")
    task = tasks[0]
    pose = np.array(skeleton.defaults if pose is None else pose, dtype=float)
    start = pose.copy()
    task.bind(skeleton, pose[None])
    if task.batch != 1:
        raise SolverError("fabrik: batched targets are not supported; loop or use method='dls'")
    names = list(skeleton.joint_names)
    dof_joint = np.asarray(skeleton.dof_joint)
    # chain from base to the effector's joint
    chain = [task.joint]
    while skeleton.parents[chain[-1]] >= 0:
        chain.append(int(skeleton.parents[chain[-1]]))
    chain = chain[::-1]
    if base is not None:
        if base not in names:
            raise unknown_name("joint", base, names, where="fabrik.base")
        bi = names.index(base)
        if bi not in chain:
            raise SolverError(f"fabrik: base {base!r} is not an ancestor of the effector")
        chain = chain[chain.index(bi):]
    elif dofs is not None:
        want = {int(dof_joint[skeleton.dofs.index(d) if isinstance(d, str) else int(d)]) for d in dofs}
        chain = chain[min(chain.index(j) for j in want if j in chain):]
    else:
        owners = [j for j in chain if np.any(dof_joint == j) and not np.all(
            skeleton.dof_is_translation[dof_joint == j])]
        chain = chain[chain.index(owners[0]):]
    rot_dofs = {j: [int(d) for d in np.nonzero(dof_joint == j)[0]] for j in chain}
    for j in chain:
        if any(skeleton.dof_is_translation[d] for d in rot_dofs[j]):
            raise SolverError(f"fabrik: joint {names[j]!r} has a translation DOF; FABRIK keeps bone lengths")
    half = {}
    for i_c, j in enumerate(chain):
        if names[j] in (cones or {}):
            half[j] = cones[names[j]]
        elif cone is not None and len(rot_dofs[j]) > 1:
            half[j] = cone
        else:
            # no cone given: the tightest bending limit (a clavicle's 15 degrees) bounds the cone
            bend = _bending_dofs(skeleton, j, rot_dofs[j], _bone_local(skeleton, chain, i_c, task))
            lim = [max(abs(skeleton.lower[d]), abs(skeleton.upper[d])) for d in bend]
            lim = [v for v in lim if np.isfinite(v) and v < np.pi]
            half[j] = min(lim) if len(bend) > 1 and lim else None
    tol = task.tolerance if tolerance is None else float(tolerance)
    target = task.target.reshape(3)
    iters = int(max_iterations or 200)
    lo, hi = skeleton.lower, skeleton.upper
    pose = np.clip(pose, lo, hi)

    def chain_points(p):
        W = np.asarray(skeleton.fk(p))
        pts = [W[j, :3, 3] for j in chain]
        x = W[task.joint, :3, :3] @ task.point + W[task.joint, :3, 3]
        return W, np.array(pts + [x])

    history = []
    it = 0
    W, P = chain_points(pose)
    for it in range(1, iters + 1):
        if np.linalg.norm(P[-1] - target) <= tol:
            it -= 1
            break
        # constraints in world terms from the current frames
        hinges, cone_list = [], []
        for i_c, j in enumerate(chain):
            bend = _bending_dofs(skeleton, j, rot_dofs[j], _bone_local(skeleton, chain, i_c, task))
            if len(bend) == 1:
                d = bend[0]
                p = int(skeleton.parents[j])
                Rb = (W[p, :3, :3] if p >= 0 else np.eye(3)) @ _rest(skeleton, j)
                hinges.append(_unit(Rb @ skeleton.dof_axis[d]))
            else:
                hinges.append(None)
            cone_list.append(half[j])
        p0 = int(skeleton.parents[chain[0]])
        Rb0 = (W[p0, :3, :3] if p0 >= 0 else np.eye(3)) @ _rest(skeleton, chain[0])
        ref0 = _unit(Rb0 @ _bone_local(skeleton, chain, 0, task))
        Pn = fabrik_positions(P, target, cone_list, hinges, ref0=ref0, iterations=1)
        # map positions back onto DOFs, base first; world rotations carried down the chain
        old = pose.copy()
        Rpar = W[p0, :3, :3] if p0 >= 0 else np.eye(3)
        for i, j in enumerate(chain):
            if i > 0 and int(skeleton.parents[j]) != chain[i - 1]:
                Rpar = np.asarray(skeleton.fk(pose))[int(skeleton.parents[j]), :3, :3]
            Rb = Rpar @ _rest(skeleton, j)
            dofs_j = rot_dofs[j]
            if dofs_j:
                pose[dofs_j] = _align_joint(skeleton, pose, j, dofs_j, Rb,
                                            _bone_local(skeleton, chain, i, task), _unit(Pn[i + 1] - Pn[i]))
            Rl = np.eye(3)
            for d in dofs_j:
                Rl = Rl @ axis_rotation(skeleton.dof_axis[d], pose[d])
            Rpar = Rb @ Rl
        W, P = chain_points(pose)
        step = float(np.max(np.abs(pose - old)))
        history.append(step)
        if step < 1e-11:
            break
    r = float(np.linalg.norm(P[-1] - target))
    reached = r <= tol
    solved = [d for j in chain for d in rot_dofs[j]]
    why = "" if reached else ("unreachable" if (history and history[-1] < 1e-11)
                              or beyond_reach(skeleton, [task], start, solved)[0] > 0 else "iterations")
    used = tuple(skeleton.dofs[d] for d in solved)
    return IKResult(pose=pose, residuals={task.name: r}, iterations=it, reached=reached, why=why,
                    method="fabrik", limits="cones/hinges in the passes, clamped when mapped to DOFs",
                    step_norms=np.asarray(history), dofs=used)


def _bending_dofs(skeleton, j, dofs, bone):
    """The DOFs of joint j whose axis is not along its bone (twists do not move the next point);
    a joint with exactly one such DOF acts as a hinge. The test uses the rest directions, so it
    is exact when the bending DOFs come before the twist (flexion, then twist)."""
    b = np.asarray(bone, dtype=float)
    n = np.linalg.norm(b)
    if n < 1e-12:
        return list(dofs)
    b = b / n
    return [d for d in dofs if abs(float(np.asarray(skeleton.dof_axis[d]) @ b)) < 1 - 1e-9]


def _rest(skeleton, j):
    from .model import matrix_from_wxyz

    return matrix_from_wxyz(skeleton.joints[j].rest_rotation)


def _bone_local(skeleton, chain, i, task):
    """Vector from chain joint i to the next chain point, in joint i's frame at zero DOFs of
    joint i (the bone's rest direction)."""
    if i + 1 < len(chain):
        return np.asarray(skeleton.joints[chain[i + 1]].offset, dtype=float)
    return np.asarray(task.point, dtype=float)
