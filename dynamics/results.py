"""Simulation results as time series, and their conversion back to our ``(F, D)`` poses."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SimulationResult", "record_rows", "decimate"]


def record_rows(n_steps: int, every: int) -> np.ndarray:
    """The physics steps a run keeps: ``0, every, 2 every, ...`` and always the last, ``n_steps``.

    Parameters
    ----------
    n_steps : int
        Steps of the run.
    every : int
        Keep one state in ``every`` (1: all of them).

    Returns
    -------
    ndarray of int, shape (N,)
    """
    rows = np.arange(0, n_steps + 1, every)
    return rows if rows[-1] == n_steps else np.append(rows, n_steps)


def decimate(res: SimulationResult, every: int) -> SimulationResult:
    """Keep one recorded row in ``every`` (and the last) of a result recorded at every step.

    For loops that record every step themselves (the whole-body controller): the stored result
    is as small as :func:`dynamics.simulate.run_steps`' decimated one, with the same rows.
    """
    if every == 1:
        return res
    rows = record_rows(len(res.times) - 1, every)
    per_row = ("times", "qpos", "qvel", "actuator_force", "applied", "contact_force", "in_contact",
               "root_wrench", "reference_poses")
    for name in per_row:
        x = getattr(res, name)
        if x is not None:
            setattr(res, name, np.ascontiguousarray(x[rows]))
    if res.controller is not None:
        for key in ("planned_force", "torque_ratio", "com_ref"):
            x = res.controller.get(key)
            if isinstance(x, np.ndarray) and len(x) == len(res.step_index):
                res.controller[key] = np.ascontiguousarray(x[rows])
    res.step_index = res.step_index[rows]
    res.record_every = int(every)
    res._com = res._energy = None
    return res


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
    step_index : ndarray of int, shape (N,)
        The physics step of each row (``0 .. n_steps``); every step unless the run was asked to
        keep fewer (``record_every``).
    record_every : int
        One state kept in this many physics steps (and the last one); 1: every step.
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
    step_index: np.ndarray | None = None
    record_every: int = 1
    _com: np.ndarray | None = field(default=None, repr=False)
    _energy: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self):
        if self.step_index is None:  # recorded at every step
            self.step_index = np.arange(len(self.times))

    @property
    def n_steps(self) -> int:
        """Physics steps the run took (rows may be fewer: ``record_every``)."""
        return int(self.step_index[-1])

    @property
    def energy(self) -> np.ndarray:
        """Potential and kinetic energy per row, ``(N, 2)``, J (computed on first use)."""
        if self._energy is None:
            from .stepping import energies  # MuJoCo's, one state at a time (~7 us)
            self._energy = energies(self.fm.model, self.qpos, self.qvel)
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
        return self.actuator_force + self.applied[:, self.fm.pose_map.act_dofadr]

    @property
    def dt(self) -> float:
        """Physics timestep, s (rows are ``record_every`` steps apart; the passive mode may step
        finer than the model, so it is read from the recorded times when there are two rows)."""
        if len(self.times) > 1:
            return float(self.times[1] - self.times[0]) / self.record_every
        return float(self.fm.model.opt.timestep)

    def site_positions(self, names=None) -> np.ndarray:
        """World positions of skeleton sites along the run, ``(N, S, 3)``, by our FK."""
        return self.fm.skeleton.site_positions(self.poses, names)

    def summary(self) -> dict:
        """A JSON-able summary: duration, steps, final energy, fall time, contacts, warnings."""
        ke = self.energy[:, 1]
        return {
            "mode": self.mode,
            "duration_s": float(self.times[-1] - self.times[0]),
            "steps": self.n_steps,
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
