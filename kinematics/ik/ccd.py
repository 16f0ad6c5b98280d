"""Cyclic coordinate descent (CCD) for one position task.

Each sweep evaluates the model once, then visits the solved DOFs from the tip toward the root:
a rotation DOF turns by the angle that best swings the effector toward the target in the plane
normal to its axis (clamped to its limits), a translation DOF slides along its axis. Turning one
DOF only moves points below it, so the axes and pivots of the DOFs still to be visited in the
sweep stay valid: one forward-kinematics evaluation per sweep is exact.
"""

from __future__ import annotations

import numpy as np

from ..errors import SolverError
from .analytic import axis_rotation
from .problem import prepare
from .reach_bound import beyond_reach
from .result import IKResult
from .tasks import Position

__all__ = ["solve_ccd"]


def _rotate(v, angle, x):
    return axis_rotation(v, angle) @ x


def solve_ccd(skeleton, tasks, pose=None, dofs=None, max_iterations=None, tolerance=None):
    """:func:`kinematics.ik.solve` with ``method="ccd"``: one Position task, one target.

    Returns
    -------
    IKResult
        ``limits`` is ``"clamped per DOF"`` (CCD's steps are single-DOF, so clamping each one is
        exact for that DOF).
    """
    tasks, pose0, F, model = prepare(skeleton, tasks, pose, dofs)
    if len(tasks) != 1 or not isinstance(tasks[0], Position) or F != 1:
        raise SolverError("ccd: exactly one Position task with one target is supported")
    task = tasks[0]
    tol = task.tolerance if tolerance is None else float(tolerance)
    iters = int(max_iterations or 500)
    q = np.clip(model.q_from_pose(pose0)[0], model.lower, model.upper)
    target = np.asarray(task.target, dtype=float).reshape(3)
    moves = model._masks[task.joint][0][0, :, 0] + model._masks[task.joint][1][0, :, 0] > 0
    order = [i for i in range(model.k - 1, -1, -1) if moves[i]]
    history = []
    it = 0
    settled = False
    for it in range(1, iters + 1):
        st = model.evaluate(q[None])
        x = model.point_jacobian(st, task.joint, task.point)[0][0]
        if np.linalg.norm(target - x) <= tol:
            it -= 1
            break
        axes, pivots = st.axes[0], st.pivots[0]
        q_before = q.copy()
        for i in order:
            v = axes[i]
            if model.active_is_trans[i]:
                step = float(v @ (target - x))
                new = float(np.clip(q[i] + step, model.lower[i], model.upper[i]))
                x = x + v * (new - q[i])
                q[i] = new
                continue
            p = pivots[i]
            a = x - p
            b = target - p
            a = a - v * (v @ a)
            b = b - v * (v @ b)
            if np.linalg.norm(a) < 1e-12 or np.linalg.norm(b) < 1e-12:
                continue
            ang = float(np.arctan2(v @ np.cross(a, b), a @ b))
            new = float(np.clip(q[i] + ang, model.lower[i], model.upper[i]))
            x = p + _rotate(v, new - q[i], x - p)
            q[i] = new
        step = float(np.max(np.abs(q - q_before))) if len(q) else 0.0
        history.append(step)
        if step < 1e-10:
            settled = True
            break
    st = model.evaluate(q[None])
    res = task.evaluate(model, st)[2][""]
    r = float(res[0])
    reached = r <= tol
    beyond = not reached and beyond_reach(skeleton, tasks, pose0, model.active)[0] > 0
    why = "" if reached else ("unreachable" if settled or beyond else "iterations")
    return IKResult(pose=model.pose_from_q(q[None])[0], residuals={task.name: r}, iterations=it,
                    reached=reached, why=why, method="ccd", limits="clamped per DOF",
                    step_norms=np.asarray(history),
                    dofs=tuple(skeleton.dofs[int(d)] for d in model.active))
