"""Inverse dynamics: the joint torques a keyframed motion needs, the root's residual wrench, and
peak torques against human strength.

The reference is put on the simulation's time grid (``dynamics.reference``); velocities are
MuJoCo's own finite differences (``mj_differentiatePos``: ``v_k = (q_k - q_{k-1}) / h``) and
accelerations ``a_k = (v_{k+1} - v_k) / h``, exactly what a semi-implicit Euler step would
produce. ``mj_inverse`` runs with ``<flag invdiscrete="enable"/>`` (set in every model we build),
so the returned forces, applied open-loop by :func:`dynamics.simulate.replay`, reproduce the
reference to round-off.

For a free root, the root rows of ``qfrc_inverse`` are the "hand of god" wrench no muscle can
supply: zero for a physically consistent motion (feet pushing on the floor carry the body), large
for a floating, sinking or sliding keyframed figure. Rows 0-2 are a world-frame force (N), rows
3-5 a torque in the pelvis frame, reported here rotated to the world frame (N m, about the pelvis
origin).
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache

import mujoco
import numpy as np

from kinematics.data import data_path, load_yaml
from kinematics.errors import DataFileError
from kinematics.rotations import as_scipy

from .reference import sample_reference

__all__ = ["InverseResult", "inverse_dynamics", "inverse_from_qpos", "strength_limits", "load_strength",
           "interpenetrations"]


@contextmanager
def actuation(model, enabled: bool, limits: bool = True):
    """Temporarily enable / disable MuJoCo's actuators (``mjDSBL_ACTUATION``) and joint limits
    (``mjDSBL_LIMIT``) on ``model``."""
    old = int(model.opt.disableflags)
    flags = old
    for bit, on in ((mujoco.mjtDisableBit.mjDSBL_ACTUATION, enabled), (mujoco.mjtDisableBit.mjDSBL_LIMIT, limits)):
        flags = (flags & ~int(bit)) if on else (flags | int(bit))
    model.opt.disableflags = flags
    try:
        yield
    finally:
        model.opt.disableflags = old


def qvel_series(model, qpos: np.ndarray, h: float) -> np.ndarray:
    n = len(qpos)
    v = np.zeros((n, model.nv))
    for k in range(1, n):  # MuJoCo's own manifold difference, one pair at a time
        mujoco.mj_differentiatePos(model, v[k], h, qpos[k - 1], qpos[k])
    if n > 1:
        v[0] = v[1]
    return v


def inverse_from_qpos(fm, qpos, *, timestep: float | None = None, actuators: bool = False, ctrl=None,
                      qvel0=None, limits: bool = True):
    """``mj_inverse`` along a ``qpos`` trajectory on the simulation grid.

    Parameters
    ----------
    fm : FigureModel
    qpos : ndarray, shape (N, nq)
        Positions at ``k * h``.
    timestep : float, optional
        ``h``, default the model's.
    actuators : bool
        Run with the servos enabled (then the result is the force needed *besides* the servos'
        ``qfrc_actuator``, which is returned too); False gives the plain joint torques.
    ctrl : ndarray, shape (N, A), optional
        Servo targets when ``actuators`` is True (default: the reference positions).
    qvel0 : ndarray, shape (nv,), optional
        Initial velocity (default: the first difference repeated).
    limits : bool
        Keep joint-limit constraints. A keyframe exactly on a limit (a straight knee) makes the
        inverse ask the limit to *pull*, which the forward solver cannot; without limits that
        force is left to the joint torque and an open-loop replay (with limits off too) is exact.

    Returns
    -------
    qvel : ndarray, shape (N, nv)
    qacc : ndarray, shape (N - 1, nv)
    qfrc : ndarray, shape (N - 1, nv)
        ``qfrc_inverse - qfrc_actuator``: the generalized force to apply (``qfrc_applied``) during
        step k so that step k lands on ``qpos[k + 1]``.
    qfrc_actuator : ndarray, shape (N - 1, nv)
    """
    m = fm.model
    h = float(m.opt.timestep if timestep is None else timestep)
    q = np.atleast_2d(np.asarray(qpos, dtype=float))
    n = len(q)
    v = qvel_series(m, q, h)
    if qvel0 is not None:
        v[0] = qvel0
    a = (v[1:] - v[:-1]) / h
    qfrc = np.zeros((max(n - 1, 0), m.nv))
    qact = np.zeros_like(qfrc)
    d = mujoco.MjData(m)
    if ctrl is None and actuators:
        ctrl = q[:, fm.pose_map.act_qadr]
    old_h = m.opt.timestep
    m.opt.timestep = h
    try:
        with actuation(m, actuators, limits):
            for k in range(n - 1):  # MuJoCo's inverse dynamics is one state at a time
                d.qpos[:] = q[k]
                d.qvel[:] = v[k]
                d.qacc[:] = a[k]
                if actuators:
                    d.ctrl[:] = ctrl[k]
                mujoco.mj_inverse(m, d)
                qfrc[k] = d.qfrc_inverse
                if actuators:
                    mujoco.mj_fwdActuation(m, d)
                    qact[k] = d.qfrc_actuator
    finally:
        m.opt.timestep = old_h
    return v, a, qfrc - qact, qact


@lru_cache(maxsize=4)
def load_strength(path: str | None = None) -> dict:
    """Read ``data/strength.yaml`` (peak joint torques, N m per kg body mass) and check its shape."""
    p = data_path("strength.yaml") if path is None else path
    raw = load_yaml(p)
    if not isinstance(raw, dict) or not isinstance(raw.get("joints"), dict) or "source" not in raw:
        raise DataFileError(f"{p}: expected keys 'source' and 'joints' (a mapping)")
    for joint, dofs in raw["joints"].items():
        for dof, pair in (dofs or {}).items():
            if not (isinstance(pair, list) and len(pair) == 2 and all(isinstance(x, (int, float)) and x > 0
                                                                      for x in pair)):
                raise DataFileError(f"{p}: joints.{joint}.{dof}: {pair!r} is not [negative, positive] > 0")
    return raw


def _joint_kind(joint: str) -> str:
    for side in ("left_", "right_"):
        joint = joint.removeprefix(side)
    return "vertebra" if joint.startswith("vertebra") else joint


def strength_limits(dofs, body_mass: float, table: dict | None = None) -> np.ndarray:
    """Peak voluntary torque per DOF, ``(K, 2)`` = (negative direction, positive direction), N m.

    Parameters
    ----------
    dofs : sequence of str
        ``joint.dof`` names.
    body_mass : float
        kg; the table is per kg.
    table : dict, optional
        A loaded strength table (default ``data/strength.yaml``).

    Returns
    -------
    ndarray, shape (K, 2)
        NaN where the table has no entry (e.g. the root's translations).
    """
    t = load_strength() if table is None else table
    out = np.full((len(dofs), 2), np.nan)
    for i, name in enumerate(dofs):
        joint, _, dof = name.rpartition(".")
        pair = (t["joints"].get(_joint_kind(joint)) or {}).get(dof)
        if pair is not None:
            out[i] = np.asarray(pair, dtype=float) * float(body_mass)
    return out


@dataclass
class InverseResult:
    """Joint torques and root residual along a keyframed motion.

    Attributes
    ----------
    times : ndarray, shape (N,)
        Grid times, s (forces act during step k, from ``times[k]`` to ``times[k+1]``).
    poses : ndarray, shape (N, D)
        The reference on the grid.
    qpos : ndarray, shape (N, nq)
    qvel : ndarray, shape (N, nv)
    qfrc : ndarray, shape (N - 1, nv)
        Generalized forces to apply (``qfrc_applied``) to reproduce the motion.
    joint_torques : ndarray, shape (N - 1, A)
        Over ``fm.actuated_dofs``, N m.
    root_wrench : ndarray, shape (N - 1, 6) or None
        World force (N) and world torque about the pelvis (N m) no joint can supply (free root).
    actuators : bool
        Whether the servos were part of the model (then ``qfrc`` excludes their force).
    limits : bool
        Whether joint limits were active (by default they are not: see :func:`inverse_from_qpos`).
    rigid_torques : ndarray, shape (N - 1, A)
        The rigid-body part of ``joint_torques``: what the body's muscles must produce (the
        simulation-only joint damping and armature removed). This is what :meth:`strength`
        compares with human strength.
    sim_torques : ndarray, shape (N - 1, A)
        The simulation-only part, ``joint_torques - rigid_torques``: what the model's joint
        damping and armature add (the rigid part is ``mj_inverse`` on the same states with both
        set to zero).
    self_contacts : bool
        Whether body-body contacts took part (off by default: a hand keyed into the thorax
        would otherwise read as a huge shoulder torque).
    interpenetration : list of dict
        Keyframed body-body penetrations deeper than 1 mm: ``bodies``, ``frames_s``,
        ``max_depth_m``.
    """

    fm: object = field(repr=False)
    times: np.ndarray
    poses: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    qfrc: np.ndarray
    joint_torques: np.ndarray
    root_wrench: np.ndarray | None
    actuators: bool = False
    limits: bool = False
    rigid_torques: np.ndarray | None = None
    sim_torques: np.ndarray | None = None
    self_contacts: bool = False
    interpenetration: list = field(default_factory=list)

    def strength(self, body_mass: float | None = None) -> list[dict]:
        """Peak torque per actuated DOF against the strength table (``data/strength.yaml``).

        Parameters
        ----------
        body_mass : float, optional
            kg; default the figure's mass (or the model's total mass for a bare skeleton).

        Returns
        -------
        list of dict
            One per DOF: ``dof``, ``peak_Nm`` (signed, largest magnitude), ``time_s``,
            ``limit_Nm`` (in that direction; None if the table has no entry), ``ratio``
            (``|peak| / limit``) and ``exceeds`` (ratio > 1); sorted by ratio, worst first.
        """
        mass = body_mass
        if mass is None:
            fig = getattr(self.fm, "figure", None)
            mass = float(fig.mass) if fig is not None else float(self.fm.model.body_subtreemass[0])
        lim = strength_limits(self.fm.actuated_dofs, mass)
        tau = self.joint_torques if self.rigid_torques is None else self.rigid_torques
        if len(tau) == 0:
            return []
        k = np.argmax(np.abs(tau), axis=0)
        peak = tau[k, np.arange(tau.shape[1])]
        limit = np.where(peak >= 0, lim[:, 1], lim[:, 0])
        rows = []
        for i, name in enumerate(self.fm.actuated_dofs):
            ok = np.isfinite(limit[i])
            ratio = float(abs(peak[i]) / limit[i]) if ok else None
            rows.append({"dof": name, "peak_Nm": float(peak[i]), "time_s": float(self.times[k[i]]),
                         "limit_Nm": float(limit[i]) if ok else None, "ratio": ratio,
                         "exceeds": bool(ratio is not None and ratio > 1.0)})
        rows.sort(key=lambda r: -1.0 if r["ratio"] is None else r["ratio"], reverse=True)
        return rows

    def report(self) -> dict:
        """JSON-able summary: peak torques vs strength, root residual force / torque statistics."""
        out = {"steps": int(len(self.qfrc)), "timestep_s": float(self.fm.model.opt.timestep),
               "strength_source": load_strength()["source"], "strength": self.strength(),
               "self_contacts": self.self_contacts, "interpenetration": self.interpenetration}
        if self.sim_torques is not None and len(self.sim_torques):
            k = np.argmax(np.abs(self.sim_torques).max(axis=0))
            out["simulation_only_torque"] = {
                "peak_Nm": float(np.abs(self.sim_torques).max()), "dof": self.fm.actuated_dofs[int(k)],
                "rms_Nm": float(np.sqrt(np.mean(self.sim_torques ** 2))),
                "note": "joint damping and armature of the model, not the body's; excluded from strength"}
        if self.root_wrench is not None and len(self.root_wrench):
            f = np.linalg.norm(self.root_wrench[:, :3], axis=1)
            t = np.linalg.norm(self.root_wrench[:, 3:], axis=1)
            weight = float(self.fm.model.body_subtreemass[0] * np.linalg.norm(self.fm.model.opt.gravity))
            out["root_residual"] = {"force_rms_N": float(np.sqrt(np.mean(f ** 2))), "force_max_N": float(f.max()),
                                    "torque_rms_Nm": float(np.sqrt(np.mean(t ** 2))),
                                    "torque_max_Nm": float(t.max()),
                                    "force_rms_over_weight": float(np.sqrt(np.mean(f ** 2)) / weight)}
        return out


def root_wrench_world(fm, qpos: np.ndarray, qfrc: np.ndarray) -> np.ndarray | None:
    """The free joint's rows of ``qfrc`` as a world force and a world torque, ``(K, 6)``."""
    if not fm.free_root:
        return None
    va, qa = fm.pose_map.free_vadr, fm.pose_map.free_qadr
    quat = qpos[: len(qfrc), qa + 3:qa + 7]
    R = as_scipy(quat)
    return np.concatenate([qfrc[:, va:va + 3], R.apply(qfrc[:, va + 3:va + 6])], axis=1)


def inverse_dynamics(fm, reference, *, fps=None, times=None, duration=None, actuators: bool = False,
                     limits: bool = False, self_contacts: bool = False) -> InverseResult:
    """Joint torques and root residual a keyframed motion needs.

    Parameters
    ----------
    fm : FigureModel
    reference : Clip, array_like (F, D) or mapping
        See :func:`dynamics.reference.sample_reference`.
    fps, times, duration : optional
        Frame timing of an array / mapping reference; seconds to keep.
    actuators : bool
        Include the servos (holding the reference) in the model; default False (plain torques).
    limits : bool
        Keep joint-limit constraints (default False: joint torques include what a limit would
        carry; see :func:`inverse_from_qpos`).
    self_contacts : bool
        Let body-body contacts take part (default False; penetrations are reported in
        ``interpenetration`` either way).

    Returns
    -------
    InverseResult
        ``joint_torques`` (what a replay applies) = ``rigid_torques`` (compared with strength)
        + ``sim_torques`` (the model's damping and armature).
    """
    t, poses = sample_reference(fm, reference, fps=fps, times=times, duration=duration)
    qpos = fm.to_qpos(poses)
    with _self_contacts(fm, self_contacts):
        qvel, qacc, qfrc, _ = inverse_from_qpos(fm, qpos, actuators=actuators, limits=limits)
    tau = qfrc[:, fm.pose_map.act_dofadr]
    rigid = _rigid_torques(fm, qpos, qvel, qacc, actuators, limits, self_contacts)
    sim_a = tau - rigid
    return InverseResult(fm=fm, times=t, poses=poses, qpos=qpos, qvel=qvel, qfrc=qfrc, joint_torques=tau,
                         root_wrench=root_wrench_world(fm, qpos, qfrc), actuators=actuators, limits=limits,
                         rigid_torques=rigid, sim_torques=sim_a, self_contacts=bool(self_contacts),
                         interpenetration=interpenetrations(fm, qpos, t))


def _rigid_torques(fm, qpos, qvel, qacc, actuators, limits, self_contacts) -> np.ndarray:
    """Actuated rows of ``mj_inverse`` on the same states with the model's joint damping and
    armature set to zero (restored after): the body's own rigid-body torques, ``(N - 1, A)``."""
    m = fm.model
    damping, armature = m.dof_damping.copy(), m.dof_armature.copy()
    d = mujoco.MjData(m)
    out = np.zeros((len(qacc), len(fm.pose_map.act_dofadr)))
    try:
        m.dof_damping[:] = 0.0
        m.dof_armature[:] = 0.0
        with _self_contacts(fm, self_contacts), actuation(m, actuators, limits):
            for k in range(len(qacc)):  # one state at a time, as inverse_from_qpos
                d.qpos[:] = qpos[k]
                d.qvel[:] = qvel[k]
                d.qacc[:] = qacc[k]
                mujoco.mj_inverse(m, d)
                out[k] = d.qfrc_inverse[fm.pose_map.act_dofadr]
    finally:
        m.dof_damping[:] = damping
        m.dof_armature[:] = armature
    return out


@contextmanager
def _self_contacts(fm, enabled: bool):
    """Body-body contacts on or off (the floor's stay): figure geoms get contype 2, which only
    the floor's conaffinity matches."""
    m = fm.model
    old = m.geom_contype.copy()
    if not enabled:
        figure_geoms = m.geom_bodyid > 0
        m.geom_contype[figure_geoms] = 2
    try:
        yield
    finally:
        m.geom_contype[:] = old


def interpenetrations(fm, qpos: np.ndarray, times: np.ndarray, *, depth: float = 1e-3,
                      rate: float = 50.0) -> list[dict]:
    """Body-body penetrations of a keyframed motion (those MuJoCo would collide; adjacent and
    rest-pose touching pairs are excluded by the model).

    Parameters
    ----------
    fm : FigureModel
    qpos : ndarray, shape (N, nq)
    times : ndarray, shape (N,)
    depth : float
        Report penetrations deeper than this, m.
    rate : float
        Frames checked per second.

    Returns
    -------
    list of dict
        ``{"bodies": [a, b], "frames_s": [...], "max_depth_m": d}``, deepest first.
    """
    m = fm.model
    if len(times) == 0:
        return []
    d = mujoco.MjData(m)
    stride = max(1, int(round(1.0 / (rate * m.opt.timestep))))
    found: dict = {}
    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    with _self_contacts(fm, True):
        for k in range(0, len(qpos), stride):  # MuJoCo's collision is one pose at a time
            d.qpos[:] = qpos[k]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_collision(m, d)
            for c in d.contact[:d.ncon]:
                if floor in (c.geom1, c.geom2) or c.dist > -depth:
                    continue
                pair = tuple(sorted((m.body(int(m.geom_bodyid[c.geom1])).name,
                                     m.body(int(m.geom_bodyid[c.geom2])).name)))
                e = found.setdefault(pair, {"bodies": list(pair), "frames_s": [], "max_depth_m": 0.0})
                tk = round(float(times[k]), 4)
                if not e["frames_s"] or e["frames_s"][-1] != tk:
                    e["frames_s"].append(tk)
                e["max_depth_m"] = max(e["max_depth_m"], float(-c.dist))
    return sorted(found.values(), key=lambda e: -e["max_depth_m"])
