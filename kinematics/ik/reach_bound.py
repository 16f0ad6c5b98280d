"""How far a target lies beyond what the chain can reach, from bone lengths alone.

Two points of a joint tree are never farther apart than the path between them along the bones:
the sum of the bone lengths (joint offsets) from each point up to their lowest common ancestor,
plus the largest travel of every translation DOF on that path (rotations do not change a bone's
length; the DOFs of the common ancestor move both points alike). So a goal point E whose target
lies farther than that from a point that cannot move, or from a point pinned in place, cannot be
reached however the solver iterates: the honest reason is ``"unreachable"``, not the joint limit
or the iteration count a solver happened to stop on.

Anchors used for each goal point:

* its *base*: where the highest joint on its path that carries a solved DOF attaches to its
  parent (that point does not move during the solve);
* every pinned point (:class:`~kinematics.ik.tasks.Pin` goals): its pinned world position.
"""

from __future__ import annotations

import numpy as np

__all__ = ["beyond_reach"]


def _path_to(skeleton, j: int, stop: int) -> list[int]:
    """Joints from ``j`` up to, but not including, ``stop`` (an ancestor, or -1 for the world)."""
    parents = skeleton.parents
    out = []
    while j != stop and j >= 0:
        out.append(j)
        j = int(parents[j])
    return out


def _travel(skeleton, joints, pose0: np.ndarray, active: np.ndarray) -> float:
    """Largest distance the translation DOFs of ``joints`` can move a point (metres, may be inf):
    the limits for solved DOFs, the start value for the others."""
    total = 0.0
    dj = np.asarray(skeleton.dof_joint)
    for d in np.flatnonzero(np.isin(dj, joints) & np.asarray(skeleton.dof_is_translation, bool)):
        if active[d]:
            total += max(abs(float(skeleton.lower[d])), abs(float(skeleton.upper[d])))
        else:
            total += float(np.max(np.abs(pose0[:, d])))
    return total


def _bones(skeleton, joints) -> float:
    return float(sum(np.linalg.norm(skeleton.joints[j].offset) for j in joints))


def _goal_points(tasks):
    """(joint, local point (3,), target (F or 1, 3), tolerance) of every goal position."""
    out = []
    for t in tasks:
        if not t.goal or t.kind == "pin":
            continue
        pos = t if t.kind == "position" else getattr(t, "pos", None) if t.kind == "frame" else None
        if pos is not None:
            out.append((pos.joint, np.asarray(pos.point, float), np.atleast_2d(pos.target),
                        float(pos.tolerance)))
    return out


def beyond_reach(skeleton, tasks, pose0: np.ndarray, dofs) -> np.ndarray:
    """By how much (metres) the goal targets lie beyond the chain's reach, per target.

    Parameters
    ----------
    skeleton : Skeleton
    tasks : list of Task
        Bound tasks (after :func:`kinematics.ik.solvers.prepare`).
    pose0 : ndarray, shape (Fb, D)
        The start pose(s).
    dofs : array of int
        The solved DOF indices.

    Returns
    -------
    ndarray, shape (F,)
        The largest excess over goal points and anchors, less the goal's tolerance: > 0 means
        that target cannot be reached by any pose (``-inf`` where no bound applies).
    """
    pose0 = np.atleast_2d(np.asarray(pose0, dtype=float))
    goals = _goal_points(tasks)
    F = max([len(g[2]) for g in goals] + [len(pose0)] +
            [len(np.atleast_2d(t.pos.target)) for t in tasks if t.kind == "pin"])
    excess = np.full(F, -np.inf)
    if not goals:
        return excess
    active = np.zeros(len(skeleton.dofs), dtype=bool)
    active[np.asarray(dofs, dtype=int)] = True
    dof_joint = np.asarray(skeleton.dof_joint)
    parents = skeleton.parents
    W = None
    pins = [t for t in tasks if t.kind == "pin" and t.goal]
    for joint, point, target, tol in goals:
        path = _path_to(skeleton, joint, -1)          # joint ... root
        moving = [j for j in path if np.any(active[dof_joint == j])]
        anchors = []
        if moving:
            top = moving[-1]                          # highest joint with a solved DOF
            below = path[:path.index(top) + 1]
            reach = np.linalg.norm(point) + _bones(skeleton, below[:-1]) + _travel(skeleton, below, pose0, active)
            if W is None:
                W = np.atleast_3d(skeleton.fk(pose0)).reshape(len(pose0), -1, 4, 4)
            p = int(parents[top])
            off = np.asarray(skeleton.joints[top].offset, float)
            base = off[None] if p < 0 else W[:, p, :3, :3] @ off + W[:, p, :3, 3]
            anchors.append((base, reach))
        for pin in pins:
            pj, ppt = pin.pos.joint, np.asarray(pin.pos.point, float)
            up = set(_path_to(skeleton, joint, -1))
            lca = pj
            while lca >= 0 and lca not in up:
                lca = int(parents[lca])
            a, b = _path_to(skeleton, joint, lca), _path_to(skeleton, pj, lca)
            reach = (np.linalg.norm(point) + np.linalg.norm(ppt) + _bones(skeleton, a + b)
                     + _travel(skeleton, a + b, pose0, active))
            anchors.append((np.atleast_2d(pin.pos.target), reach))
        for where, reach in anchors:
            if not np.isfinite(reach):
                continue
            gap = np.linalg.norm(target - where, axis=-1) - reach - tol
            excess = np.maximum(excess, np.broadcast_to(gap, (F,)))
    return excess
