"""What a keyframed motion needs from outside the body: the "hand of god" report.

On every report frame (default 100 Hz) the reference's own state ``(q, qd)`` and acceleration
``qdd_ref`` are put into the controller's QP with the joint accelerations fixed to the
reference's and a six-component slack wrench ``w`` on the root rows, heavily penalised::

    min  W_s ||w||^2 + eps_tau ||tau||^2 + eps_f ||f||^2
    s.t. M_r qdd_ref + h_r = J_r^T f + w          (the root's Newton-Euler rows)
         f in the stance feet's friction pyramids (f_z >= 0)

with ``h = qfrc_bias`` (no simulation-only damping). ``w`` is the external wrench the motion
needs and no contact can give: zero for a physical motion. Besides it, per frame:

* ``pull``: the least-norm contact forces that give the root wrench *without* the cone
  constraints have a stance foot with a net downward (pulling) force, or the motion needs a
  negative total vertical force (falling faster than gravity);
* ``slip``: in that same unconstrained solution a foot's tangential force exceeds ``mu`` times
  its normal force (the foot would slide);
* ``torque_ratio``: ``|tau| / strength`` per actuated DOF, ``tau = M_a qdd_ref + h_a - J_a^T f``
  from the constrained solution (strength from ``data/strength.yaml``, isometric);
* ``no_support``: no foot in stance (a flight phase or a keyframed figure in the air).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
import qpsolvers
from threadpoolctl import threadpool_limits

from kinematics.errors import LimitError

from ..inverse import root_wrench_world, strength_limits
from .contacts import ContactSchedule, feet_of
from .controller import reference_derivatives, skew_rows, strength_table

__all__ = ["CheatReport", "cheat_report"]


@dataclass
class CheatReport:
    """Per-frame cheat measures of a keyframed motion.

    Attributes
    ----------
    times : ndarray, shape (K,)
        s.
    wrench : ndarray, shape (K, 6)
        Slack wrench: world force (N) and world torque about the pelvis (N m).
    pull, slip, no_support, over_strength : ndarray, shape (K,) bool
    torque_ratio : ndarray, shape (K, A)
        ``|tau| / strength`` over ``dofs``.
    dofs : tuple of str
    mu : float
    """

    times: np.ndarray
    wrench: np.ndarray
    pull: np.ndarray
    slip: np.ndarray
    no_support: np.ndarray
    torque_ratio: np.ndarray
    dofs: tuple
    mu: float
    over_strength: np.ndarray = field(init=False)

    def __post_init__(self):
        self.over_strength = (self.torque_ratio > 1.0).any(axis=1) if self.torque_ratio.size else \
            np.zeros(len(self.times), bool)

    @property
    def force_norm(self) -> np.ndarray:
        """``|w_force|`` per frame, N."""
        return np.linalg.norm(self.wrench[:, :3], axis=1)

    def frames(self, flag: np.ndarray) -> list[float]:
        """Times (s) where ``flag`` holds."""
        return [round(float(t), 4) for t in self.times[flag]]

    def summary(self) -> dict:
        """JSON-able: RMS / peak slack force and torque, the frames and fractions of each flag,
        the DOFs past strength."""
        f = self.force_norm
        tq = np.linalg.norm(self.wrench[:, 3:], axis=1)
        worst = np.nanmax(self.torque_ratio, axis=0) if self.torque_ratio.size else np.zeros(0)
        order = np.argsort(-worst)
        return {
            "cheat_wrench_rms_N": float(np.sqrt(np.mean(f ** 2))),
            "cheat_wrench_peak_N": float(f.max()) if len(f) else 0.0,
            "cheat_torque_rms_Nm": float(np.sqrt(np.mean(tq ** 2))),
            "cheat_wrench_peak_at_s": float(self.times[int(np.argmax(f))]) if len(f) else None,
            "frames": int(len(self.times)),
            "rate_hz": float(1.0 / np.median(np.diff(self.times))) if len(self.times) > 1 else None,
            "pull_frames_s": self.frames(self.pull),
            "slip_frames_s": self.frames(self.slip),
            "over_strength_frames_s": self.frames(self.over_strength),
            "no_support_frames_s": self.frames(self.no_support),
            "fraction": {"pull": float(self.pull.mean()), "slip": float(self.slip.mean()),
                         "over_strength": float(self.over_strength.mean()),
                         "no_support": float(self.no_support.mean())},
            "torque_over_strength": [{"dof": self.dofs[i], "max_ratio": float(worst[i])}
                                     for i in order[:5] if worst[i] > 1.0],
            "max_torque_ratio": float(worst.max()) if len(worst) else 0.0,
            "friction_mu": self.mu,
        }


def cheat_report(fm, qref: np.ndarray, schedule: ContactSchedule, *, rate: float = 100.0, mu: float = 0.7,
                 slack_weight: float = 1e3, eps_tau: float = 1e-4, eps_f: float = 1e-6,
                 solver: str = "daqp") -> CheatReport:
    """The hand-of-god wrench and the contact / strength flags of a reference.

    Parameters
    ----------
    fm : FigureModel
        With a free root and feet.
    qref : ndarray, shape (N, nq)
        The reference on the simulation grid.
    schedule : ContactSchedule
        Stance flags on that grid.
    rate : float
        Report frames per second (every ``round(1 / (rate h))``-th step).
    mu : float
        Friction coefficient of the pyramids (``|f_t| <= mu f_z / sqrt 2`` per side).
    slack_weight : float
        Weight of ``||w||^2`` (N^-2); against ``eps_tau`` it makes the slack the last resort.

    Returns
    -------
    CheatReport
    """
    if not fm.free_root or fm.figure is None:
        raise LimitError("the cheat report needs a figure with a free root")
    if not (np.isfinite(rate) and rate > 0):
        raise LimitError(f"cheat report rate {rate!r} Hz must be > 0")
    m = fm.model
    d = mujoco.MjData(m)
    h = m.opt.timestep
    nv = m.nv
    stride = max(1, int(round(1.0 / (rate * h))))
    vref, aref = reference_derivatives(fm, qref)
    idx = np.arange(0, len(qref), stride)
    feet = {f.name: f for f in feet_of(fm.figure)}
    col = [feet[n] for n in schedule.feet]
    bids = [fm.body_ids[f.joint] for f in col]
    act = fm.pose_map.act_dofadr
    root = slice(fm.pose_map.free_vadr, fm.pose_map.free_vadr + 6)
    lim = strength_limits(fm.actuated_dofs, float(fm.figure.mass), strength_table())
    lim = np.where(np.isfinite(lim), lim, np.inf)
    M = np.zeros((nv, nv)); jp = np.zeros((3, nv)); jr = np.zeros((3, nv))
    W = np.zeros((len(idx), 6)); pull = np.zeros(len(idx), bool); slip = np.zeros(len(idx), bool)
    nosup = np.zeros(len(idx), bool); ratio = np.zeros((len(idx), len(act)))
    mus = mu / np.sqrt(2.0)
    with _no_contacts(m), threadpool_limits(limits=1, user_api="blas"):  # small matrices (see controller)
        for r, k in enumerate(idx):
            d.qpos[:] = qref[k]; d.qvel[:] = vref[k]
            mujoco.mj_forward(m, d)
            mujoco.mj_fullM(m, d, M)
            need = M @ aref[k] + d.qfrc_bias  # what the forces must sum to, all rows
            stance = np.flatnonzero(schedule.stance[k])
            rows = []
            for i in stance:
                mujoco.mj_jacBody(m, d, jp, jr, bids[i])
                R = d.xmat[bids[i]].reshape(3, 3)
                rows.append((jp[None] - skew_rows(col[i].corners @ R.T) @ jr[None]).reshape(-1, nv))
            Jc = np.vstack(rows) if rows else np.zeros((0, nv))
            nf = Jc.shape[0]
            if nf == 0:
                nosup[r] = True
                w = need[root].copy()
                f = np.zeros(0)
            else:
                Jr, Ja = Jc[:, root].T, Jc[:, act].T  # (6, nf), (na, nf)
                # unconstrained (no cones): least-norm forces for the root rows
                f_free = np.linalg.lstsq(Jr, need[root], rcond=None)[0]
                per_foot = f_free.reshape(len(stance), 4, 3).sum(axis=1)
                total_z = per_foot[:, 2].sum()
                pull[r] = bool(total_z < 0 or (per_foot[:, 2] < -1.0).any())
                tang = np.linalg.norm(per_foot[:, :2], axis=1)
                slip[r] = bool((tang > mu * np.maximum(per_foot[:, 2], 0.0) + 1e-6).any())
                # constrained: cones, slack on the root rows; x = [f, w]
                n = nf + 6
                P = np.zeros((n, n)); q = np.zeros(n)
                P[:nf, :nf] = eps_tau * (Ja.T @ Ja) + eps_f * np.eye(nf)
                q[:nf] = -eps_tau * (Ja.T @ need[act])
                P[nf:, nf:] = slack_weight * np.eye(6)
                A = np.hstack([Jr, np.eye(6)]); b = need[root]
                nc = nf // 3
                G = np.zeros((4 * nc, n)); c = np.arange(nc)
                for j, (axis, sign) in enumerate(((0, 1), (0, -1), (1, 1), (1, -1))):
                    G[4 * c + j, 3 * c + axis] = sign
                    G[4 * c + j, 3 * c + 2] = -mus
                lb = np.full(n, -np.inf); lb[2:nf:3] = 0.0
                x = qpsolvers.solve_qp(P, q, G, np.zeros(4 * nc), A, b, lb, None, solver=solver)
                if x is None:  # cannot happen (w makes it feasible); keep the frame all-slack
                    x = np.concatenate([np.zeros(nf), need[root]])
                f, w = x[:nf], x[nf:]
            tau = need[act] - (Jc[:, act].T @ f if nf else 0.0)
            ratio[r] = np.abs(tau) / np.where(tau >= 0, lim[:, 1], lim[:, 0])
            W[r] = w
    qfrc = np.zeros((len(idx), nv)); qfrc[:, root] = W
    world = root_wrench_world(fm, qref[idx], qfrc)
    return CheatReport(times=idx * h, wrench=world, pull=pull, slip=slip, no_support=nosup,
                       torque_ratio=ratio, dofs=tuple(fm.actuated_dofs), mu=float(mu))


class _no_contacts:
    """Contacts off while the reference is evaluated (only kinematics and dynamics terms used)."""

    def __init__(self, m):
        self.m = m

    def __enter__(self):
        self.old = int(self.m.opt.disableflags)
        self.m.opt.disableflags = self.old | int(mujoco.mjtDisableBit.mjDSBL_CONTACT)

    def __exit__(self, *exc):
        self.m.opt.disableflags = self.old
