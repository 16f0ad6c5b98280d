"""What every simulation loop of the package shares: pushes turned into per-step events, and the
divergence scan over a recorded block of states (NaN, runaway speeds, MuJoCo's warnings and
resets, a body sinking through the floor, mechanical energy gained from nowhere), raising
:class:`~kinematics.errors.SimulationError` naming the time, step and DOF.

Energy from nowhere. :class:`EnergyLedger` keeps the run's total mechanical energy (MuJoCo's
``mj_energyPos`` + ``mj_energyVel``: gravity, springs, kinetic; what ``mjENBL_ENERGY`` puts in
``mjData.energy``) against the work put in since the start: actuator and applied generalized
forces (``sum f . qvel h``, with the step's mean velocity ``(v_k + v_k+1) / 2``: the kinetic
energy's change over a step of the integrator is ``h f . (v_k + v_k+1) / 2``) and pushes (force times the body's centre-of-mass velocity, torque times its angular
velocity). Damping, friction and contacts only take energy out, so a run whose energy rises
above its start plus that work by more than :func:`energy_tolerance` is unstable (a timestep too
large for a stiffness, negative damping, a solver injecting energy) and is stopped, naming the
time, the step and the gain in joules. A passive run (no actuation, no pushes) has no work: its
energy must not rise at all.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from kinematics.errors import LimitError, ShapeError, SimulationError, unknown_name

__all__ = ["Push", "push_events", "warning_counts", "check_block", "scan_block", "dof_of_vadr", "floor_depth",
           "MAX_PENETRATION", "CHECK_EVERY", "MAX_SPEED", "FATAL_WARNINGS", "ENERGY_TOLERANCE", "energy_tolerance",
           "energies", "EnergyLedger"]

#: Steps between divergence checks (the check is vectorised over the recorded block).
CHECK_EVERY = 200
#: Any ``|qvel|`` above this (rad/s or m/s) counts as divergence.
MAX_SPEED = 1.0e4
FATAL_WARNINGS = ("mjWARN_BADQACC", "mjWARN_BADQVEL", "mjWARN_BADQPOS", "mjWARN_BADCTRL",
                   "mjWARN_CONTACTFULL", "mjWARN_CNSTRFULL")


@dataclass(frozen=True)
class Push:
    """A force (and optional torque) on one body, applied at its centre of mass for a while.

    Parameters
    ----------
    body : str
        Joint / body name (``"vertebra_5"``).
    force : array_like, shape (3,)
        World-frame force, N.
    time : float
        Start, s.
    duration : float
        Seconds (rounded to whole steps, at least one).
    torque : array_like, shape (3,)
        World-frame torque, N m.
    """

    body: str
    force: tuple = (0.0, 0.0, 0.0)
    time: float = 0.0
    duration: float = 0.1
    torque: tuple = (0.0, 0.0, 0.0)


def push_events(fm, pushes: Sequence[Push], n_steps: int, h: float):
    events: dict[int, list] = {}
    for i, p in enumerate(pushes):
        if p.body not in fm.body_ids:
            raise unknown_name("body", p.body, fm.body_ids, f"pushes[{i}].body")
        w = np.concatenate([np.asarray(p.force, dtype=float).reshape(-1),
                            np.asarray(p.torque, dtype=float).reshape(-1)])
        if w.shape != (6,) or not np.all(np.isfinite(w)):
            raise ShapeError(f"pushes[{i}]: force and torque must be finite 3-vectors, got {p.force!r}, {p.torque!r}")
        if not (np.isfinite(p.time) and p.time >= 0 and np.isfinite(p.duration) and p.duration > 0):
            raise LimitError(f"pushes[{i}]: time {p.time!r} s must be >= 0 and duration {p.duration!r} s > 0")
        k0 = int(round(p.time / h))
        k1 = k0 + max(1, int(round(p.duration / h)))
        bid = fm.body_ids[p.body]
        if k0 < n_steps:
            events.setdefault(k0, []).append((bid, w))
            events.setdefault(min(k1, n_steps), []).append((bid, -w))
    return events


def warning_counts(d) -> np.ndarray:
    return np.array([d.warning[int(getattr(mujoco.mjtWarning, w))].number for w in FATAL_WARNINGS])


#: A body deeper than this in the floor (m) at a block's end stops the run: no soft contact at
#: the documented friction and timestep range sinks that far (the figure is falling through).
MAX_PENETRATION = 0.1


def floor_depth(model, d) -> tuple[float, int]:
    """Deepest current floor contact (m, >= 0) and the body making it (-1 if none)."""
    n = d.ncon
    if n == 0:
        return 0.0, -1
    fl = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    geom = d.contact.geom[:n]
    on = (geom == fl).any(axis=1)
    if fl < 0 or not on.any():
        return 0.0, -1
    dist = d.contact.dist[:n][on]
    j = int(np.argmin(dist))
    other = geom[on][j]
    g = int(other[1] if other[0] == fl else other[0])
    return float(max(0.0, -dist[j])), int(model.geom_bodyid[g])


def check_block(fm, Q, V, t0, a, b, base, d, times=None, ledger=None, applied=None) -> None:
    """The divergence scan of steps ``a + 1`` to ``b`` of a run recorded in full arrays.

    ``Q[k]``, ``V[k]`` are the states after step ``k`` (row 0 the start); ``applied`` (rows per
    step, generalized forces acting during each step) feeds ``ledger``'s energy balance. See
    :func:`scan_block`.
    """
    scan_block(fm, Q[a:b + 1], V[a:b + 1], t0, a, base, d, times=times, ledger=ledger,
               forces=None if applied is None else applied[a:b])


def scan_block(fm, Qb, Vb, t0, a, base, d, times=None, ledger=None, forces=None) -> None:
    """Stop a run whose block of states shows divergence.

    Parameters
    ----------
    fm : FigureModel
    Qb, Vb : ndarray, shape (L + 1, nq), (L + 1, nv)
        States ``a .. a + L`` (row 0 was checked with the previous block).
    t0 : float
        Simulated time of step 0, s.
    a : int
        Step number of ``Qb[0]``.
    base : ndarray
        MuJoCo warning counts at the start of the run (:func:`warning_counts`).
    d : mujoco.MjData
        The live data, at state ``a + L``.
    times : ndarray, shape (L,), optional
        MuJoCo's clock after each step (a reset shows as a jump).
    ledger : EnergyLedger, optional
        The run's energy balance: checked when given.
    forces : ndarray, shape (L, nv), optional
        Generalized force acting during each step besides pushes (actuators, applied), N / N m.

    Raises
    ------
    SimulationError
        NaN / Inf, a speed above ``MAX_SPEED``, a fatal MuJoCo warning or reset, a body more than
        ``MAX_PENETRATION`` inside the floor, or energy gained beyond the work put in.
    """
    h = fm.model.opt.timestep
    L = len(Qb) - 1
    b = a + L
    depth, body = floor_depth(fm.model, d)
    if depth > MAX_PENETRATION:
        name = mujoco.mj_id2name(fm.model, mujoco.mjtObj.mjOBJ_BODY, body) or str(body)
        raise SimulationError(f"simulation diverged at t = {t0 + b * h:.4f} s (step {b}): body {name!r} is "
                              f"{depth:.3g} m inside the floor (more than {MAX_PENETRATION:g} m); the contacts "
                              f"cannot hold it: check friction, masses and the timestep ({h:g} s)")
    blockq, blockv = Qb[1:], Vb[1:]
    warn = warning_counts(d) - base
    finite = np.isfinite(blockq).all(axis=1) & np.isfinite(blockv).all(axis=1)
    fast = np.abs(blockv).max(axis=1) > MAX_SPEED
    # MuJoCo resets its state (time -> 0) on bad accelerations: the clock tells the step
    if times is not None:
        jumped = np.abs(times - (t0 + h * np.arange(a + 1, b + 1))) > 0.5 * h
    else:
        jumped = np.zeros(L, bool)
        if abs(float(d.time) - (t0 + b * h)) > 0.5 * h:
            jumped[int(np.clip(round(L - float(d.time) / h) - 1, 0, L - 1))] = True
    bad = ~finite | fast | jumped
    reset = bool(jumped.any())
    if not bad.any() and not warn.any():
        if ledger is not None:
            ledger.check(Qb, Vb, a, t0, forces)
        return
    k = int(np.flatnonzero(bad)[0]) if bad.any() else L - 1
    if ledger is not None and k > 0:  # energy gained before the blow-up is its onset: report that
        ledger.check(Qb[:k + 1], Vb[:k + 1], a, t0, None if forces is None else forces[:k])
    t = t0 + (a + k + 1) * h
    what = []
    if warn.any():
        what.append("MuJoCo warning " + ", ".join(f"{w} x{int(c)}" for w, c in zip(FATAL_WARNINGS, warn) if c))
    if not finite[k]:
        what.append("NaN/Inf in the state")
    if fast[k]:
        what.append(f"speed above {MAX_SPEED:g}")
    if reset and not what:
        what.append("MuJoCo reset the state")
    prev = Vb[k]
    j = int(np.argmax(np.abs(np.where(np.isfinite(prev), prev, np.inf))))
    name = dof_of_vadr(fm, j)
    raise SimulationError(f"simulation diverged at t = {t:.4f} s (step {a + k + 1}): {'; '.join(what)}; "
                          f"fastest DOF just before: {name!r} at {prev[j]:.4g}; lower the gains or the "
                          f"timestep ({h:g} s), or soften the input")


#: Energy a run may gain beyond the work put in, as a fraction of (the figure's weight times one
#: metre + the work's magnitude so far): 13.7 J for the 70 kg figure at rest. Normal runs stay
#: far inside it (measured: 0 J passive and PD, 0.007 J for the whole-body controller's 2 s wave).
ENERGY_TOLERANCE = 0.02


def energy_tolerance(model, work_magnitude: float = 0.0) -> float:
    """Joules a run may gain beyond the work put in (see :data:`ENERGY_TOLERANCE`).

    Parameters
    ----------
    model : mujoco.MjModel
    work_magnitude : float
        Sum of ``|power| h`` over the run so far, J.
    """
    weight = float(model.body_subtreemass[0]) * max(float(np.linalg.norm(model.opt.gravity)), 1.0)
    return ENERGY_TOLERANCE * (weight * 1.0 + abs(float(work_magnitude)))


def energies(model, qpos, qvel, data=None) -> np.ndarray:
    """Potential and kinetic energy of each state, ``(N, 2)``, J.

    MuJoCo's ``mj_energyPos`` (gravity and springs) and ``mj_energyVel`` (``v^T M v / 2``), the
    values ``mjENBL_ENERGY`` puts in ``mjData.energy``; evaluated on a scratch state.

    Parameters
    ----------
    model : mujoco.MjModel
    qpos : ndarray, shape (N, nq)
    qvel : ndarray, shape (N, nv)
    data : mujoco.MjData, optional
        Scratch data to use (its state is overwritten).
    """
    d = mujoco.MjData(model) if data is None else data
    Q = np.atleast_2d(qpos); V = np.atleast_2d(qvel)
    out = np.empty((len(Q), 2))
    for k in range(len(Q)):  # MuJoCo's energies are one state at a time (~7 us)
        d.qpos[:] = Q[k]
        d.qvel[:] = V[k]
        mujoco.mj_kinematics(model, d)
        mujoco.mj_comPos(model, d)
        mujoco.mj_makeM(model, d)
        mujoco.mj_energyPos(model, d)
        mujoco.mj_energyVel(model, d)
        out[k] = d.energy
    return out


class EnergyLedger:
    """A run's mechanical energy against the work put in (see the module notes).

    Parameters
    ----------
    fm : FigureModel
    qpos0, qvel0 : ndarray, shape (nq,), (nv,)
        The start state.
    events : dict, optional
        Push events (:func:`push_events`): their work is counted.
    t0 : float
        Simulated time of step 0, s.

    Attributes
    ----------
    start : float
        Energy of the start state, J.
    work : float
        Work put in so far, J.
    """

    def __init__(self, fm, qpos0, qvel0, events=None, t0: float = 0.0):
        self.fm = fm
        self.model = fm.model
        self.data = mujoco.MjData(fm.model)  # scratch: the run's data is left alone
        self.start = float(energies(self.model, qpos0, qvel0, self.data)[0].sum())
        self.work = 0.0
        self.work_magnitude = 0.0
        self.events = events or {}
        self.active = np.zeros((self.model.nbody, 6))
        nv = self.model.nv
        self._jp, self._jr = np.zeros((3, nv)), np.zeros((3, nv))

    def _push_power(self, Qb, Vb, a) -> np.ndarray:
        """Power of the pushes during each step of the block, ``(L,)``, W."""
        m, d = self.model, self.data
        L = len(Qb) - 1
        P = np.zeros(L)
        if not self.events:
            return P
        for i in range(L):
            for bid, w in self.events.get(a + i, ()):
                self.active[bid] += w
            on = np.flatnonzero(np.abs(self.active).sum(axis=1) > 1e-12)
            if not len(on):
                continue
            d.qpos[:] = Qb[i]
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            for bid in on:
                mujoco.mj_jacBodyCom(m, d, self._jp, self._jr, int(bid))
                w = self.active[bid]
                v = 0.5 * (Vb[i] + Vb[i + 1])
                P[i] = P[i] + w[:3] @ (self._jp @ v) + w[3:] @ (self._jr @ v)
        return P

    def check(self, Qb, Vb, a: int, t0: float = 0.0, forces=None) -> None:
        """Add the block's work and stop the run if its end state has more energy than allowed.

        Parameters
        ----------
        Qb, Vb : ndarray, shape (L + 1, nq), (L + 1, nv)
            States ``a .. a + L``.
        a : int
            Step number of ``Qb[0]``.
        t0 : float
            Simulated time of step 0, s.
        forces : ndarray, shape (L, nv), optional
            Generalized force during each step (actuators, applied), N / N m.

        Raises
        ------
        SimulationError
            Naming the first state of the block over the bound: time, step, gain and work.
        """
        h = float(self.model.opt.timestep)
        P = self._push_power(Qb, Vb, a)
        if forces is not None:
            P = P + np.einsum("ij,ij->i", forces, 0.5 * (Vb[:-1] + Vb[1:]))
        W = self.work + np.cumsum(P * h)
        Wabs = self.work_magnitude + np.cumsum(np.abs(P) * h)
        self.work, self.work_magnitude = float(W[-1]), float(Wabs[-1])
        e_end = float(energies(self.model, Qb[-1], Vb[-1], self.data)[0].sum())
        tol = energy_tolerance(self.model, Wabs[-1])
        if not e_end - self.start - W[-1] > tol:
            return
        E = energies(self.model, Qb[1:], Vb[1:], self.data).sum(axis=1)  # where it crossed
        gain = E - self.start - W
        over = gain > np.array([energy_tolerance(self.model, x) for x in Wabs])
        k = int(np.flatnonzero(over)[0]) if over.any() else len(E) - 1
        step = a + k + 1
        source = ("with no input (a passive run)" if Wabs[k] == 0
                  else f"{gain[k]:.4g} J more than the work put in ({W[k]:.4g} J)")
        raise SimulationError(f"simulation diverged at t = {t0 + step * h:.4f} s (step {step}): the mechanical "
                              f"energy rose {E[k] - self.start:.4g} J above its start ({self.start:.4g} J) "
                              f"{source}, beyond the tolerance "
                              f"{energy_tolerance(self.model, Wabs[k]):.3g} J: the simulation creates energy; "
                              f"lower the timestep ({h:g} s) or the gains, check damping (negative?) and "
                              f"low-level hooks")


def dof_of_vadr(fm, j: int) -> str:
    hit = np.flatnonzero(fm.pose_map.vadr == j)
    if len(hit):
        return fm.dofs[int(hit[0])]
    if fm.free_root:
        return f"{fm.root_name} (free joint, component {j - fm.pose_map.free_vadr})"
    return f"dof {j}"


