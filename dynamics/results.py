"""Simulation results as time series, and their conversion back to our ``(F, D)`` poses."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SimulationResult"]


@dataclass
class SimulationResult:
    """What a run produced, one row per recorded state (the initial state is row 0).

    Attributes
    ----------
    mode : str
        ``"passive"``, ``"track"`` or ``"replay"``.
    times : ndarray, shape (N,)
        Simulated time of each row, s.
    qpos : ndarray, shape (N, nq)
        MuJoCo positions (free root quaternion w-first).
    qvel : ndarray, shape (N, nv)
    actuator_force : ndarray, shape (N, A)
        Servo torque per actuated DOF (``fm.actuated_dofs``), N m; row k acted during step k.
    applied : ndarray, shape (N, nv)
        Generalized force applied besides the servos (feed-forward, root support, replayed
        torques), N m / N; row k acted during step k.
    contact_force : ndarray, shape (N, B, 3)
        Net floor force on each body in ``contact_bodies`` (world frame, N); zero off the floor.
    in_contact : ndarray, shape (N, B) bool
    energy : ndarray, shape (N, 2)
        Potential and kinetic energy, J (a property: ``mj_energyPos`` / ``mj_energyVel`` per
        row, computed on first use so the simulation loop stays lean).
    com : ndarray, shape (N, 3)
        Whole-body centre of mass, m (a property, computed on first use).
    contact_bodies : tuple of str
    root_wrench : ndarray or None, shape (N, 6)
        Assisted root only: support force (world, N) and torque (world, N m, about the pelvis).
    fell_at : float or None
        Time the figure fell (pelvis below ``fall_fraction`` of its reference height), s.
    warnings : list of str
        Non-fatal notes (gains lowered, etc.).
    reference_poses : ndarray or None, shape (N, D)
        The keyframed motion on the same grid (track / replay).
    controller : dict or None
        Whole-body controller runs: ``name``, ``solver``, ``qp_ms`` (per QP), ``qp_failures``,
        ``planned_force`` (N, feet, 3), ``torque_ratio`` (N, A: ``|tau|`` / strength),
        ``schedule``, ``control_rate_hz``, ``gains`` (see :mod:`dynamics.wbc.controller`).
    cheat : CheatReport or None
        What the keyframed motion needs from outside the body (:mod:`dynamics.wbc.cheat`).
    """

    mode: str
    fm: object = field(repr=False)
    times: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    actuator_force: np.ndarray
    applied: np.ndarray
    contact_force: np.ndarray
    in_contact: np.ndarray
    contact_bodies: tuple
    root_wrench: np.ndarray | None = None
    fell_at: float | None = None
    warnings: list = field(default_factory=list)
    reference_poses: np.ndarray | None = None
    controller: dict | None = None
    cheat: object = None
    _com: np.ndarray | None = field(default=None, repr=False)
    _energy: np.ndarray | None = field(default=None, repr=False)

    @property
    def energy(self) -> np.ndarray:
        """Potential and kinetic energy per row, ``(N, 2)``, J (computed on first use)."""
        if self._energy is None:
            import mujoco
            m = self.fm.model
            d = mujoco.MjData(m)
            out = np.empty((len(self.qpos), 2))
            for k in range(len(self.qpos)):  # MuJoCo's energies are one state at a time (~7 us)
                d.qpos[:] = self.qpos[k]
                d.qvel[:] = self.qvel[k]
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                mujoco.mj_makeM(m, d)
                mujoco.mj_energyPos(m, d)
                mujoco.mj_energyVel(m, d)
                out[k] = d.energy
            self._energy = out
        return self._energy

    @property
    def com(self) -> np.ndarray:
        """Whole-body centre of mass per row, ``(N, 3)``, m (computed on first use)."""
        if self._com is None:
            fig = getattr(self.fm, "figure", None)
            if fig is not None and fig.segments:
                from .ground import com_positions  # our batched FK: all rows at once
                self._com = com_positions(fig, self.poses)
            else:  # a bare skeleton: MuJoCo's placeholder masses, one row at a time
                import mujoco
                m = self.fm.model
                d = mujoco.MjData(m)
                out = np.empty((len(self.qpos), 3))
                for k, q in enumerate(self.qpos):
                    d.qpos[:] = q
                    mujoco.mj_kinematics(m, d)
                    mujoco.mj_comPos(m, d)
                    out[k] = d.subtree_com[0]
                self._com = out
        return self._com

    @property
    def poses(self) -> np.ndarray:
        """The simulated motion as our poses, ``(N, D)`` over ``fm.dofs`` (root angles unwrapped)."""
        return self.fm.from_qpos(self.qpos)

    @property
    def joint_torques(self) -> np.ndarray:
        """Total torque at each actuated DOF (servo + applied), ``(N, A)``, N m."""
        return self.actuator_force + self.applied[:, self.fm._act_dofadr]

    @property
    def dt(self) -> float:
        """Timestep, s (the recorded one: the passive mode may step finer than the model)."""
        return float(self.times[1] - self.times[0]) if len(self.times) > 1 else float(self.fm.model.opt.timestep)

    def site_positions(self, names=None) -> np.ndarray:
        """World positions of skeleton sites along the run, ``(N, S, 3)``, by our FK."""
        return self.fm.skeleton.site_positions(self.poses, names)

    def summary(self) -> dict:
        """A JSON-able summary: duration, steps, final energy, fall time, contacts, warnings."""
        ke = self.energy[:, 1]
        return {
            "mode": self.mode,
            "duration_s": float(self.times[-1] - self.times[0]),
            "steps": int(len(self.times) - 1),
            "timestep_s": self.dt,
            "final_kinetic_energy_J": float(ke[-1]),
            "max_kinetic_energy_J": float(ke.max()),
            "fell_at_s": None if self.fell_at is None else float(self.fell_at),
            "final_com_m": [float(x) for x in self.com[-1]],
            "bodies_in_contact_at_end": [b for b, c in zip(self.contact_bodies, self.in_contact[-1]) if c],
            "peak_actuator_torque_Nm": float(np.abs(self.actuator_force).max()) if self.actuator_force.size else 0.0,
            "peak_root_support_force_N": None if self.root_wrench is None
            else float(np.linalg.norm(self.root_wrench[:, :3], axis=1).max()),
            "warnings": list(self.warnings),
        }
