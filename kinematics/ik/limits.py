"""Joint limits inside the solve: an active-set bounded step and in-limit restart poses.

Clipping a step after it is taken lets the other DOFs believe the clipped one moved, so
Jacobian solvers lock up on about 1.5% of 7-DOF targets. Here every step is bounded while it is
computed: solve, find the free DOFs whose step would cross a limit, lock them exactly on it
(their step moves to the right-hand side), and re-solve the rest, until no free DOF crosses. A
DOF at a limit whose step points back inside stays free, so nothing sticks to a limit it wants to
leave. This is the active-set method for the box constraints ``lower <= q + Δq <= upper``.
"""

from __future__ import annotations

import numpy as np

from .priority import prioritized_step

__all__ = ["bounded_step", "random_in_limits", "STRATEGY"]

#: What ``IKResult.limits`` reports for the Jacobian solvers.
STRATEGY = "active-set+restarts"


def bounded_step(levels, operator, lam2s, q, lower, upper, max_passes=8, tol=1e-12, posture_last=False):
    """Step ``Δq`` over priority levels with ``lower <= q + Δq <= upper``.

    Parameters
    ----------
    levels : list
        As :func:`kinematics.ik.priority.prioritized_step`.
    operator : callable
    lam2s : list of ndarray (F,)
    q : ndarray, shape (F, k)
        Current values, inside the limits.
    lower, upper : ndarray, shape (k,)
    max_passes : int
        Active-set passes (each locks at least one DOF per target that still crosses).
    posture_last : bool
        The last level is one posture task (see :func:`kinematics.ik.priority.prioritized_step`).

    Returns
    -------
    dq : ndarray, shape (F, k)
    locked : ndarray, shape (F, k) of bool
        DOFs held at a limit in this step.
    """
    F, k = q.shape
    lo = lower - q
    hi = upper - q
    free = np.ones((F, k))
    fixed = np.zeros((F, k))
    dq = prioritized_step(levels, free, fixed, operator, lam2s, posture_last)
    for _ in range(max_passes):
        cross = ((dq < lo - tol) | (dq > hi + tol)) & (free > 0)
        if not cross.any():
            break
        fixed = np.where(cross, np.clip(dq, lo, hi), fixed)
        free = np.where(cross, 0.0, free)
        todo = np.nonzero(cross.any(1))[0]
        if len(todo) == F:
            dq = prioritized_step(levels, free, fixed, operator, lam2s, posture_last)
        else:  # re-solve only the targets whose active set changed
            sub = [(J[todo], e[todo], b) for J, e, b in levels]
            dq[todo] = prioritized_step(sub, free[todo], fixed[todo], operator, [l2[todo] for l2 in lam2s],
                                        posture_last)
    dq = np.clip(dq, lo, hi)
    return dq, free == 0


def random_in_limits(rng: np.random.Generator, lower: np.ndarray, upper: np.ndarray, n: int,
                     is_translation: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Random starting values inside the limits, for restarts.

    Rotations with open limits are drawn in [-pi, pi]; translations with open limits stay at
    ``centre`` (a restart should not teleport the root).

    Returns
    -------
    ndarray, shape (n, k)
    """
    lo = np.where(np.isfinite(lower), lower, np.where(is_translation, centre, -np.pi))
    hi = np.where(np.isfinite(upper), upper, np.where(is_translation, centre, np.pi))
    lo = np.broadcast_to(lo, (n, len(lower)))
    hi = np.broadcast_to(hi, (n, len(lower)))
    return lo + (hi - lo) * rng.random((n, len(lower)))
