"""One control step's quadratic program: assembled from the equations of motion, the contacts and
the weighted tasks, solved through ``qpsolvers``.

Variables ``x = [qdd (nv), f (3 nc), w (6, optional slack)]``. The torques are eliminated: the
actuated rows of the equations of motion give ``tau = M_a qdd + h_a - J_a^T f`` (affine in ``x``),
so the torque limits and the torque regulariser are written on ``x`` and ``tau`` is recovered
after the solve. The root's six rows are the equality ``M_r qdd + h_r = J_r^T f (+ w)``: what
makes the motion physical (with ``w``, the "cheat" slack, heavily penalised).

Cost ``sum_k || sqrt(W_k) (A_k qdd - b_k) ||^2 + eps_tau ||tau||^2 + eps_f ||f||^2 + W_s ||w||^2``.
Inequalities: a four-sided friction pyramid per contact point (``|f_x|, |f_y| <= mu f_z / sqrt 2``,
``f_z >= 0``) and ``-tau_neg <= tau <= tau_pos``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import qpsolvers

from kinematics.errors import SimulationError, unknown_name

__all__ = ["Task", "QPSetup", "Problem", "assemble", "solve", "SOLVERS", "DEFAULT_SOLVER"]

#: Backends tried by bench/control.py. The default is the fastest that converged on the
#: controller's own problems (83 variables, 138 inequalities, 6 equalities), measured here:
#: quadprog 0.68-0.86 ms per QP, daqp 1.2-1.3 ms (same solutions to 3e-10), proxqp 2.1-2.3 ms, osqp 11-13 ms
#: (neither converged to the same solution at their default tolerances); see docs/physics.md.
SOLVERS = ("quadprog", "daqp", "proxqp", "osqp")
DEFAULT_SOLVER = "quadprog"


@dataclass
class Task:
    """A weighted least-squares task on the joint accelerations.

    Attributes
    ----------
    A : ndarray, shape (r, nv), or None
        Task Jacobian; None for the identity (a task on every joint acceleration, ``r = nv``).
    b : ndarray, shape (r,)
        Desired task acceleration minus the drift term ``Jdot qd``.
    weight : ndarray, shape (r,) or float
    """

    A: np.ndarray | None
    b: np.ndarray
    weight: np.ndarray | float


@dataclass
class QPSetup:
    """Constants of the problem over a run.

    Attributes
    ----------
    root : slice
        The free joint's six velocity rows.
    act : ndarray, shape (na,) int
        Actuated velocity addresses.
    tau_pos, tau_neg : ndarray, shape (na,)
        Torque limits (positive / negative direction, both >= 0), N m.
    mu : float
        Friction coefficient used in the pyramid.
    eps_tau, eps_f, eps_qdd : float
        Regularisers.
    slack_weight : float or None
        With a number, the six root slack variables are added with this weight (per N^2).
    """

    root: slice
    act: np.ndarray
    tau_pos: np.ndarray
    tau_neg: np.ndarray
    mu: float = 0.7
    eps_tau: float = 1e-4
    eps_f: float = 1e-6
    eps_qdd: float = 1e-6
    slack_weight: float | None = None


def assemble(setup: QPSetup, M: np.ndarray, h: np.ndarray, Jc: np.ndarray, tasks: list[Task]):
    """Build ``(P, q, G, hineq, A, b, lb)`` for ``qpsolvers.solve_qp``.

    Parameters
    ----------
    setup : QPSetup
    M : ndarray, shape (nv, nv)
        Mass matrix.
    h : ndarray, shape (nv,)
        Bias plus the negative of the passive forces (``qfrc_bias - qfrc_passive``).
    Jc : ndarray, shape (3 nc, nv)
        Stacked point Jacobians of the stance contact points (world frame).
    tasks : list of Task

    Returns
    -------
    tuple
        The QP's matrices; ``x`` has ``nv + 3 nc (+ 6)`` entries.
    """
    nv = M.shape[0]
    nf = Jc.shape[0]
    ns = 6 if setup.slack_weight is not None else 0
    n = nv + nf + ns
    act, root = setup.act, setup.root
    # tau = T x + h_a
    T = np.zeros((len(act), n))
    T[:, :nv] = M[act]
    T[:, nv:nv + nf] = -Jc[:, act].T
    ha = h[act]
    # every weighted row (the tasks' and the torque regulariser's) in one stack: one Gram product
    rows, rhs, sw, diag_w = [], [], [], np.zeros(nv)
    q = np.zeros(n)
    for t in tasks:
        if t.A is None:  # identity: diagonal weights, no matrix product
            diag_w += t.weight
            q[:nv] -= t.weight * t.b
            continue
        rows.append(t.A)
        rhs.append(t.b)
        sw.append(np.broadcast_to(np.sqrt(t.weight), (len(t.b),)))
    Z = np.zeros((sum(len(b) for b in rhs) + len(act), n))
    r0 = 0
    for A_t, b_t, s_t in zip(rows, rhs, sw):
        Z[r0:r0 + len(b_t), :nv] = s_t[:, None] * A_t
        q[:nv] -= (s_t * s_t * b_t) @ A_t
        r0 += len(b_t)
    se = np.sqrt(setup.eps_tau)
    Z[r0:] = se * T
    P = Z.T @ Z
    q += setup.eps_tau * (T.T @ ha)
    dg = np.arange(nv)
    P[dg, dg] += diag_w + setup.eps_qdd
    idf = np.arange(nv, nv + nf)
    P[idf, idf] += setup.eps_f
    if ns:
        ids = np.arange(nv + nf, n)
        P[ids, ids] += setup.slack_weight
    A = np.zeros((6, n))
    A[:, :nv] = M[root]
    A[:, nv:nv + nf] = -Jc[:, root].T
    if ns:
        A[:, nv + nf:] = -np.eye(6)
    b = -h[root]
    G_f, lb = _cone_rows(nv, nf, ns, setup.mu)
    G = np.vstack([G_f, T, -T])
    hin = np.concatenate([np.zeros(len(G_f)), setup.tau_pos - ha, setup.tau_neg + ha])
    return Problem((P, q, G, hin, A, b, lb), len(G_f))


class Problem(tuple):
    """``(P, q, G, h, A, b, lb)`` of one QP (a tuple, for ``qpsolvers.solve_qp(*problem)``) and
    ``n_cone``: the rows of ``G`` before it are the friction pyramids, the rest the torque limits."""

    def __new__(cls, parts, n_cone: int | None = None):
        self = super().__new__(cls, parts)
        self.n_cone = n_cone
        return self


@lru_cache(maxsize=16)
def _cone_rows(nv: int, nf: int, ns: int, mu: float):
    """Friction-pyramid rows and the ``f_z >= 0`` bounds for ``nf / 3`` contact points (cached:
    they depend only on the problem's size)."""
    n = nv + nf + ns
    nc = nf // 3
    m = mu / np.sqrt(2.0)
    G_f = np.zeros((4 * nc, n))
    r = np.arange(nc)
    for k, (axis, sign) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
        G_f[4 * r + k, nv + 3 * r + axis] = sign
        G_f[4 * r + k, nv + 3 * r + 2] = -m
    lb = np.full(n, -np.inf)
    lb[nv + 2:nv + nf:3] = 0.0
    G_f.setflags(write=False)
    lb.setflags(write=False)
    return G_f, lb


def _bound_rows(lb: np.ndarray):
    """``-x_i <= -lb_i`` rows for the finite lower bounds and their indices (cached per bound
    pattern: a run has a handful)."""
    key = lb.tobytes()
    hit = _BOUND_ROWS.get(key)
    if hit is None:
        fin = np.flatnonzero(np.isfinite(lb))
        rows = np.zeros((len(fin), len(lb)))
        rows[np.arange(len(fin)), fin] = -1.0
        hit = _BOUND_ROWS[key] = (rows, fin)
        if len(_BOUND_ROWS) > 64:
            _BOUND_ROWS.pop(next(iter(_BOUND_ROWS)))
    return hit


_BOUND_ROWS: dict = {}


def solve(problem, solver: str = DEFAULT_SOLVER, initvals=None) -> np.ndarray:
    """Solve an assembled QP; raise :class:`SimulationError` if the backend fails.

    Parameters
    ----------
    problem : tuple
        From :func:`assemble`.
    solver : str
        A ``qpsolvers`` backend name.
    initvals : ndarray, optional
        Warm start (the previous step's solution).

    Returns
    -------
    ndarray
        ``x``.
    """
    if solver not in qpsolvers.available_solvers:
        raise unknown_name("QP solver", solver, qpsolvers.available_solvers, "controller solver")
    P, q, G, hin, A, b, lb = problem
    kw = {}
    if solver == "osqp":
        kw = dict(eps_abs=1e-6, eps_rel=1e-6, max_iter=20000, polish=True)
    if solver == "quadprog":  # no bounds in quadprog: the finite lower bounds become rows
        rows, fin = _bound_rows(lb)
        nc = getattr(problem, "n_cone", None)
        x = None
        if nc is not None:
            # the torque limits are seldom reached: solved without their rows first (the dual
            # active-set method's work grows with the rows); the same optimum when the solution
            # keeps within them, else solved again with them
            x = qpsolvers.solve_qp(P, q, np.vstack([G[:nc], rows]), np.concatenate([hin[:nc], -lb[fin]]), A, b,
                                   solver=solver)
            if x is not None and np.any(G[nc:] @ x > hin[nc:] + 1e-9 * (1.0 + np.abs(hin[nc:]))):
                x = None
        if x is None:
            x = qpsolvers.solve_qp(P, q, np.vstack([G, rows]), np.concatenate([hin, -lb[fin]]), A, b, solver=solver)
    else:
        x = qpsolvers.solve_qp(P, q, G, hin, A, b, lb, None, solver=solver, initvals=initvals, **kw)
    if x is None or not np.all(np.isfinite(x)):
        raise SimulationError(f"the whole-body controller's QP ({solver}) found no solution")
    return x
