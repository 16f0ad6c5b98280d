"""Degrees of freedom whose accelerations the controller prescribes instead of optimising: the
fingers.

The hands' 40 finger DOFs weigh a few grams each and carry no contact the controller plans; in
the QP they were 40 of its 99 acceleration variables (and 40 of its torque rows) for a task that
only follows their trajectory. Their accelerations are set to the posture task's (the reference
acceleration plus PD feedback) and the QP is solved over the rest. This is exact, not an
approximation of the dynamics: with ``qdd_P`` known, the equations of motion of the other rows
are ``M_BB qdd_B + (h_B + M_BP qdd_P) = S_B tau + J_B^T f``, the fingers' reaction on the body
entering as the known ``M_BP qdd_P``; after the solve the fingers' torques come from their own
rows, ``tau_P = M_PB qdd_B + M_PP qdd_P + h_P - J_P^T f``, which produce exactly ``qdd_P``.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import LimitError

from .qp import QPSetup, Task

__all__ = ["finger_dofs", "Prescribed"]

#: A DOF of a body below one of these (name suffix) is a finger DOF.
HAND_BODIES = ("_wrist",)


def finger_dofs(model) -> np.ndarray:
    """Velocity addresses of the DOFs below the wrists (the fingers), ``(K,)`` int, sorted."""
    below = np.zeros(model.nbody, bool)
    hand = np.array([model.body(b).name.endswith(HAND_BODIES) for b in range(model.nbody)])
    for b in range(1, model.nbody):  # MuJoCo orders parents before their children
        p = model.body_parentid[b]
        below[b] = below[p] or hand[p]
    return np.flatnonzero(below[model.dof_bodyid]).astype(int)


class Prescribed:
    """The QP over the DOFs ``keep`` with the accelerations of ``fixed`` prescribed.

    Parameters
    ----------
    setup : QPSetup
        The whole problem's constants (``act`` over every velocity row).
    nv : int
        Velocity rows.
    fixed : array_like of int
        The prescribed DOFs (none of the root's six).

    Attributes
    ----------
    keep, fixed : ndarray of int
        Velocity addresses optimised / prescribed.
    setup : QPSetup
        The reduced problem's constants (its ``act`` indexes ``keep``).
    """

    def __init__(self, setup: QPSetup, nv: int, fixed):
        self.fixed = np.asarray(fixed, int)
        mask = np.ones(nv, bool)
        mask[self.fixed] = False
        self.keep = np.flatnonzero(mask)
        r = setup.root
        if not mask[r].all():
            raise LimitError("prescribed accelerations: the root's six rows cannot be prescribed")
        self._kk = np.ix_(self.keep, self.keep)
        self._kp = np.ix_(self.keep, self.fixed)
        pos = np.full(nv, -1)
        pos[self.keep] = np.arange(len(self.keep))
        in_keep = mask[setup.act]
        self.setup = QPSetup(root=slice(int(pos[r.start]), int(pos[r.start]) + (r.stop - r.start)),
                             act=pos[setup.act[in_keep]], tau_pos=setup.tau_pos[in_keep],
                             tau_neg=setup.tau_neg[in_keep], mu=setup.mu, eps_tau=setup.eps_tau,
                             eps_f=setup.eps_f, eps_qdd=setup.eps_qdd, slack_weight=setup.slack_weight)

    def reduce(self, M: np.ndarray, h: np.ndarray, Jc: np.ndarray, tasks: list, a_fixed: np.ndarray):
        """The reduced problem's ``(M, h, Jc, tasks)`` (for :func:`dynamics.wbc.qp.assemble` with
        :attr:`setup`) given the prescribed accelerations ``a_fixed`` ``(K,)``, rad/s^2."""
        k, P = self.keep, self.fixed
        # the prescribed accelerations enter each row block as A_P a_fixed (one gather per matrix)
        M_r = M[self._kk]
        h_r = h[k] + M[self._kp] @ a_fixed
        Jc_r = Jc[:, k]
        out = []
        for t in tasks:
            if t.A is None:
                w = t.weight[k] if np.ndim(t.weight) else t.weight
                out.append(Task(None, t.b[k], w))
            elif t.A is Jc:  # (the stance feet's task is Jc itself: gathered once)
                out.append(Task(Jc_r, t.b - Jc[:, P] @ a_fixed, t.weight))
            else:
                out.append(Task(t.A[:, k], t.b - t.A[:, P] @ a_fixed, t.weight))
        return M_r, h_r, Jc_r, out

    def lift(self, qdd_keep: np.ndarray, a_fixed: np.ndarray) -> np.ndarray:
        """The whole acceleration vector ``(nv,)`` from the reduced solution and the prescribed part."""
        q = np.empty(len(self.keep) + len(self.fixed))
        q[self.keep] = qdd_keep
        q[self.fixed] = a_fixed
        return q
