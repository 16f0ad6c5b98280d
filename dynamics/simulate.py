"""Running the figure in MuJoCo: a passive ragdoll, physics-tracked playback of a keyframed clip, and
open-loop replay of inverse-dynamics torques; pushes; stability checks and divergence detection.

Tracking (:func:`track`). Each actuated DOF has a ``<position>`` servo whose target is the
reference angle at the current step. With ``feedforward=True`` the inverse-dynamics force the
reference needs besides the servos (``mj_inverse`` with the servos in the model, see
:mod:`dynamics.inverse`) is added through ``qfrc_applied``: on the reference, the servos and the
feed-forward together give exactly the reference's next state, and the servos only correct
deviations. The root is either

* ``"free"``: nothing holds the pelvis; the figure may fall (:attr:`SimulationResult.fell_at` is
  the first time the pelvis is below ``fall_fraction`` of its reference height), or
* ``"assisted"`` (default): a documented *root support* - a 6-DOF spring-damper in the free
  joint's coordinates pulling the pelvis toward the reference pelvis pose (stiffness
  ``M_ii omega^2``, damping ``2 M_ii omega`` with ``M_ii`` the root rows of the mass matrix at the
  default pose, ``omega = 2 pi servo_frequency``), plus (with feed-forward) the root residual
  wrench from inverse dynamics. The damper is set as MuJoCo joint damping on the free joint for
  the run (integrated implicitly, so stable whatever the pelvis' own inertia) with ``kv v_ref``
  fed forward; the spring is applied explicitly each step. The support's wrench is recorded every step
  (:attr:`SimulationResult.root_wrench`, world force and torque): it is the external help the
  motion needed.

Stability: before any run every servo is checked against the explicit-stiffness bound
(:meth:`dynamics.model.FigureModel.check_gains`); a violation raises
:class:`~kinematics.errors.SimulationError` naming the joint, or with ``fix_gains=True`` lowers
that joint's ``kp``. During the run, every ``CHECK_EVERY`` steps the recorded states are checked
for NaN / Inf, velocities above ``MAX_SPEED`` and MuJoCo warnings (bad qacc makes MuJoCo reset
its state), a body deeper than ``MAX_PENETRATION`` in the floor, and mechanical energy gained
beyond the work the servos, applied forces and pushes put in (:class:`dynamics.stepping.EnergyLedger`);
any of them stops the run with a ``SimulationError`` naming the simulated time and step.

Memory. ``record_every=N`` keeps one state in N steps (and the last); the loop steps and checks a
block at a time in one block's buffers, so a long run's memory is its kept rows.

The loop. Runs whose inputs are known in advance (passive, tracking with a free root, replay)
are stepped by MuJoCo's C ``rollout`` a block of ``CHECK_EVERY`` steps at a time, recording the
state and sensors with no Python per step; the assisted root needs state feedback every step
and runs a lean Python loop around ``mj_step``. Both give the same physics as a hand-written
``mj_step`` loop, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import contextmanager

import mujoco
import numpy as np
from mujoco import rollout

from kinematics import validate
from kinematics.errors import LimitError, ShapeError, unknown_name

from .bounds import check_track, start_lift
from .inverse import actuation, inverse_from_qpos, root_wrench_world
from .names import CONTROLLERS, ROOT_MODES
from .passive_joints import passive_body
from .reference import sample_reference
from .results import SimulationResult, decimate, record_rows
from .stepping import CHECK_EVERY, MAX_SPEED, EnergyLedger, Push
from .stepping import push_events as _push_events
from .stepping import scan_block as _scan_block
from .stepping import warning_counts as _warning_counts

__all__ = ["Push", "passive", "track", "replay", "run_steps", "lowest_point", "CHECK_EVERY", "MAX_SPEED"]

def lowest_point(model, data) -> float:
    """Lowest world z of any geom but the floor at the current kinematics (``mj_kinematics`` done), m."""
    t = model.geom_type
    keep = t != mujoco.mjtGeom.mjGEOM_PLANE
    if not np.any(keep):
        return float(np.min(data.xpos[1:, 2])) if model.nbody > 1 else 0.0
    z = data.geom_xpos[keep, 2]
    R = data.geom_xmat[keep].reshape(-1, 3, 3)
    size = model.geom_size[keep]
    tt = t[keep]
    low = z - size[:, 0]
    cap = tt == mujoco.mjtGeom.mjGEOM_CAPSULE
    low[cap] = z[cap] - np.abs(R[cap, 2, 2]) * size[cap, 1] - size[cap, 0]
    ell = tt == mujoco.mjtGeom.mjGEOM_ELLIPSOID
    low[ell] = z[ell] - np.sqrt(np.sum((R[ell, 2, :] * size[ell]) ** 2, axis=1))
    box = tt == mujoco.mjtGeom.mjGEOM_BOX
    low[box] = z[box] - np.sum(np.abs(R[box, 2, :]) * size[box], axis=1)
    return float(low.min())


#: The passive figure steps at most this long, s: impacts sink about ``v * 2 h / e`` into MuJoCo's
#: soft floor (a 2 ms step let a 1 m drop sink 7.8 mm and the demo's fall 9.6 mm, too close to
#: the 1 cm budget; 1 ms: 3.9 and 2.3 mm, docs/physics.md).
PASSIVE_MAX_TIMESTEP = 0.001
#: The passive figure's contact and joint-limit time constant, in timesteps (MuJoCo needs >= 2).
IMPACT_TIMECONST_STEPS = 2.0
#: ... and their impedance (solimp d0, d_width, width): stiff from the first millimetre.
IMPACT_SOLIMP = (0.95, 0.99, 0.001, 0.5, 2.0)


@contextmanager
def passive_timestep(model):
    """The model's timestep, at most :data:`PASSIVE_MAX_TIMESTEP`, for one run (restored after);
    yields it, s."""
    old = float(model.opt.timestep)
    model.opt.timestep = min(old, PASSIVE_MAX_TIMESTEP)
    try:
        yield float(model.opt.timestep)
    finally:
        model.opt.timestep = old


@contextmanager
def impact_contacts(model):
    """Stiff floor contacts and joint limits for a falling body (restored after).

    MuJoCo's default contact ``solref`` (0.02 s, damping ratio 1) lets a body dropped from 1 m
    sink about 3 cm into the floor on impact, and a ragdoll's joints pass their limits by 5 deg
    and more. With a time constant of ``IMPACT_TIMECONST_STEPS`` timesteps (4 ms at 2 ms: the
    shortest MuJoCo allows, 2 steps; 2.5 steps let a 1 m drop sink 10.1 mm with the relaxed
    body's light damping; the passive mode also halves the step, :data:`PASSIVE_MAX_TIMESTEP`) and ``IMPACT_SOLIMP`` the impacts stay within 1 cm (measured:
    docs/physics.md). Tracking keeps MuJoCo's defaults: its inverse-dynamics feed-forward and
    the controllers were tuned on them, and a standing figure does not impact.
    """
    sr = np.array([max(IMPACT_TIMECONST_STEPS * model.opt.timestep, 0.001), 1.0])
    old = (model.geom_solref.copy(), model.geom_solimp.copy(), model.jnt_solref.copy(), model.jnt_solimp.copy())
    model.geom_solref[:] = sr
    model.geom_solimp[:] = IMPACT_SOLIMP
    model.jnt_solref[:] = sr
    model.jnt_solimp[:] = IMPACT_SOLIMP
    try:
        yield
    finally:
        model.geom_solref[:], model.geom_solimp[:], model.jnt_solref[:], model.jnt_solimp[:] = old


def run_steps(fm, n_steps: int, *, ctrl=None, qfrc=None, pushes: Sequence[Push] = (), support=None,
              mode: str = "run", record_every: int = 1, callback=None) -> SimulationResult:
    """Step ``fm.data`` from its current state ``n_steps`` times, recording every ``record_every``-th state.

    The run is stepped and checked a block of ``CHECK_EVERY`` steps at a time; only the recorded
    rows are kept, so the result's memory is ``n_steps / record_every`` rows however long the run
    (about 3 KB a row for the human figure), and the divergence and energy checks still see every
    step.

    Parameters
    ----------
    fm : FigureModel
        Its ``data`` holds the initial state.
    n_steps : int
    ctrl : ndarray, shape (n_steps, A), optional
        Servo targets per step.
    qfrc : ndarray, shape (n_steps, nv), optional
        ``qfrc_applied`` per step.
    pushes : sequence of Push
    support : tuple, optional
        ``(qpos_ref (n_steps, nq), kp (6,), kv (6,))``: the root support spring-damper (see the
        module notes). Its spring ``kp * (q_ref - q)`` is added to ``qfrc`` every step; its damper
        must already be in ``model.dof_damping`` (implicit), with ``kv * v_ref`` in ``qfrc``. The
        total support wrench ``qfrc_root + spring - kv * v`` is recorded.
    mode : str
        Label stored in the result.
    record_every : int
        Keep the start state, every ``record_every``-th state and the last one
        (:func:`dynamics.results.record_rows`; ``result.step_index`` says which). 1 keeps all.
    callback : callable, optional
        ``callback(step, time, qpos, qvel)`` for the start state (step 0) and after every step,
        in order, with copies of the state (``(nq,)``, ``(nv,)``); for what the rows do not
        keep (a running maximum, a stream to disk). Called a block at a time, after the block
        passed the divergence checks.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        On NaN / Inf, velocities above ``MAX_SPEED``, a MuJoCo warning, a body through the floor
        or energy gained beyond the work put in (:mod:`dynamics.stepping`), naming the time.
    LimitError, ShapeError
        ``n_steps`` or ``record_every`` below 1, ``callback`` not callable.
    """
    m, d = fm.model, fm.data
    n = validate.count(n_steps, "n_steps", lo=1)
    every = validate.count(record_every, "record_every", lo=1)
    if callback is not None and not callable(callback):
        raise ShapeError(f"callback: {callback!r:.60} is not callable (callback(step, time, qpos, qvel))")
    nq, nv, nu, ns = m.nq, m.nv, m.nu, m.nsensordata
    h = m.opt.timestep
    actuated = nu > 0 and not (m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_ACTUATION)
    rows = record_rows(n, every)
    R = len(rows)
    # the stored rows (Q, V: states; S, APP, CTRL: what acted at / during that step)
    Q = np.empty((R, nq)); V = np.empty((R, nv)); S = np.zeros((R, ns))
    APP = np.zeros((R, nv)); CTRL = np.empty((R, nu))
    ctrl0 = d.ctrl.copy()
    CTRL[:] = ctrl0 if ctrl is None else ctrl[np.minimum(rows, n - 1)]
    Q[0] = d.qpos; V[0] = d.qvel
    t0 = float(d.time)
    events = _push_events(fm, pushes, n, h)
    stops = sorted(set(range(0, n, CHECK_EVERY)) | {n})
    base = _warning_counts(d)
    ledger = EnergyLedger(fm, d.qpos, d.qvel, events, t0)
    if callback is not None:
        callback(0, t0, d.qpos.copy(), d.qvel.copy())
    d.qfrc_applied[:] = 0.0
    d.xfrc_applied[:] = 0.0
    act = (m.actuator_gainprm[:, 0], m.actuator_biasprm[:, 1], m.actuator_biasprm[:, 2], fm.pose_map.act_qadr,
           fm.pose_map.act_dofadr) if actuated else None

    def record(a, Qb, Vb, Sb, APPb, CTRLb, times=None):
        """Check a block of states a .. a + L, hand it to the callback, keep the recorded rows."""
        L = len(Qb) - 1
        forces = APPb
        if act is not None:  # the servos' force during each step: kp ctrl - kp q - kv qdot
            gain, b1, b2, qa, va = act
            forces = APPb.copy()
            forces[:, va] += gain * CTRLb + b1 * Qb[:-1, qa] + b2 * Vb[:-1, va]
        _scan_block(fm, Qb, Vb, t0, a, base, d, times=times, ledger=ledger, forces=forces)
        if callback is not None:
            for i in range(1, L + 1):
                callback(a + i, t0 + (a + i) * h, Qb[i].copy(), Vb[i].copy())
        j0, j1 = np.searchsorted(rows, [a, a + L])  # rows in [a, a + L)
        jj, kk = np.arange(j0, j1), rows[j0:j1] - a
        S[jj] = Sb[kk]; APP[jj] = APPb[kk]
        j0, j1 = np.searchsorted(rows, [a + 1, a + L + 1])  # states in (a, a + L]
        jj, kk = np.arange(j0, j1), rows[j0:j1] - a
        Q[jj] = Qb[kk]; V[jj] = Vb[kk]

    if support is None:
        _loop_rollout(fm, n, ctrl, qfrc, ctrl0, events, stops, record)
    else:
        _loop_python(fm, n, ctrl, qfrc, ctrl0, events, stops, support, record)
    d.qfrc_applied[:] = 0.0
    d.xfrc_applied[:] = 0.0
    d.ctrl[:] = CTRL[-1]
    mujoco.mj_forward(m, d)
    S[-1] = d.sensordata
    AF = np.zeros((R, nu))
    if actuated:  # position servos: force = kp ctrl - kp q - kv qdot, evaluated before each step
        qa, va = fm.pose_map.act_qadr, fm.pose_map.act_dofadr
        AF[:] = (m.actuator_gainprm[:, 0] * CTRL + m.actuator_biasprm[:, 1] * Q[:, qa]
                 + m.actuator_biasprm[:, 2] * V[:, va])
    nb = len(fm.contact_bodies)
    sens = S[:, :4 * nb].reshape(R, nb, 4)
    W = None
    if support is not None:
        # applied part + the implicit damper's force; the last row has no step; world coordinates
        rs = slice(fm.pose_map.free_vadr, fm.pose_map.free_vadr + 6)
        gen = APP[:-1, rs] - support[2] * V[:-1, rs]
        W = np.concatenate([root_wrench_world(fm, Q[:-1], _as_qfrc(fm, gen)), np.zeros((1, 6))])
    return SimulationResult(mode=mode, fm=fm, times=t0 + h * rows, qpos=Q, qvel=V,
                            actuator_force=AF, applied=APP, contact_force=-sens[..., 1:],
                            in_contact=sens[..., 0] > 0, contact_bodies=fm.contact_bodies,
                            root_wrench=W, step_index=rows, record_every=every)


_STATE = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)
_CONTROL = int(mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_QFRC_APPLIED
               | mujoco.mjtState.mjSTATE_XFRC_APPLIED)


def _block_inputs(n, a, b, ctrl, qfrc, ctrl0, nv):
    """Servo targets and applied forces of steps a .. b - 1 (fresh arrays)."""
    CTRLb = np.broadcast_to(ctrl0, (b - a, len(ctrl0))).copy() if ctrl is None else np.array(ctrl[a:b], float)
    APPb = np.zeros((b - a, nv)) if qfrc is None else np.array(qfrc[a:b], float)
    return CTRLb, APPb


def _loop_rollout(fm, n, ctrl, qfrc, ctrl0, events, stops, record) -> None:
    """Open-loop inputs: MuJoCo's C rollout steps and records a block at a time (no Python per
    step); the same physics, bit for bit, as calling ``mj_step`` in a loop. Only the inputs in
    use are passed (servo targets, applied forces, pushes), a block at a time."""
    m, d = fm.model, fm.data
    nu, nv, nq, nb = m.nu, m.nv, m.nq, m.nbody
    spec = 0
    if ctrl is not None and nu:
        spec |= int(mujoco.mjtState.mjSTATE_CTRL)
    if qfrc is not None:
        spec |= int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    if events:
        spec |= int(mujoco.mjtState.mjSTATE_XFRC_APPLIED)
    if ctrl is None and nu:
        d.ctrl[:] = ctrl0  # rollout keeps data's ctrl when it is not part of the control
    active = np.zeros((nb, 6))  # pushes switched on so far
    state0 = np.empty(mujoco.mj_stateSize(m, _STATE))
    q_prev, v_prev = d.qpos.copy(), d.qvel.copy()
    for a, b in zip(stops[:-1], stops[1:]):
        CTRLb, APPb = _block_inputs(n, a, b, ctrl, qfrc, ctrl0, nv)
        parts = []
        if ctrl is not None and nu:
            parts.append(CTRLb)
        if qfrc is not None:
            parts.append(APPb)
        if events:
            xfrc = np.empty((b - a, nb, 6))
            xfrc[:] = active
            for k in sorted(k for k in events if a <= k < b):  # held until the next event
                for bid, w in events[k]:
                    active[bid] += w
                xfrc[k - a:] = active
            parts.append(xfrc.reshape(b - a, 6 * nb))
        control = np.concatenate(parts, axis=1) if parts else None
        mujoco.mj_getState(m, d, state0, _STATE)
        st, sens = rollout.rollout(m, d, state0, control, control_spec=spec if control is not None else _CONTROL,
                                   nstep=b - a, initial_warmstart=d.qacc_warmstart.copy())
        st, sens = st[0], sens[0]
        Qb = np.vstack([q_prev, st[:, 1:1 + nq]])
        Vb = np.vstack([v_prev, st[:, 1 + nq:1 + nq + nv]])
        record(a, Qb, Vb, sens, APPb, CTRLb, times=st[:, 0])
        q_prev, v_prev = Qb[-1], Vb[-1]


def _loop_python(fm, n, ctrl, qfrc, ctrl0, events, stops, support, record) -> None:
    """State feedback (the root support): set this step's inputs, step, copy the state out."""
    m, d = fm.model, fm.data
    qref, skp, _ = support
    rs = slice(fm.pose_map.free_vadr, fm.pose_map.free_vadr + 6)
    err = np.zeros(m.nv)
    step, diff = mujoco.mj_step, mujoco.mj_differentiatePos
    qpos, qvel, d_ctrl, d_qfrc, d_sens = d.qpos, d.qvel, d.ctrl, d.qfrc_applied, d.sensordata
    bounds = sorted(set(stops) | {k for k in events if k < n})
    for a, b in zip(bounds[:-1], bounds[1:]):
        for bid, w in events.get(a, ()):
            d.xfrc_applied[bid] += w
        CTRLb, APPb = _block_inputs(n, a, b, ctrl, qfrc, ctrl0, m.nv)
        L = b - a
        Qb = np.empty((L + 1, m.nq)); Vb = np.empty((L + 1, m.nv)); Sb = np.empty((L, m.nsensordata))
        Qb[0] = qpos; Vb[0] = qvel
        for i in range(L):
            d_ctrl[:] = CTRLb[i]
            diff(m, err, 1.0, qpos, qref[a + i])
            APPb[i, rs] += skp * err[rs]
            d_qfrc[:] = APPb[i]
            step(m, d)
            Qb[i + 1] = qpos; Vb[i + 1] = qvel; Sb[i] = d_sens
        record(a, Qb, Vb, Sb, APPb, CTRLb)


def _as_qfrc(fm, w6: np.ndarray) -> np.ndarray:
    out = np.zeros((len(w6), fm.model.nv))
    out[:, fm.pose_map.free_vadr:fm.pose_map.free_vadr + 6] = w6
    return out


def _prepare(fm, fix_gains: bool) -> list:
    rep = fm.check_gains(fix=fix_gains)
    return [f"kp lowered to the stability bound at {', '.join(rep.fixed)}"] if rep.fixed else []


def passive(fm, pose=None, *, duration: float = 5.0, drop_height: float | None = None, velocity=None,
            pushes: Sequence[Push] = (), start_pose: str = "lift", record_every: int = 1,
            callback=None) -> SimulationResult:
    """A ragdoll under gravity: servos off, the relaxed body's passive joints, onto the floor.

    The run has (restored after): no servos; the literature's passive joint moments, one light
    damping for every joint and the joint-group limits as soft constraints
    (:func:`dynamics.passive_joints.passive_body`, ``data/passive_joints.yaml``); the per-DOF
    limits, the floor and the group limits stiff (:func:`impact_contacts`).

    Parameters
    ----------
    fm : FigureModel
    pose : array_like, shape (D,), optional
        Start pose (default the skeleton defaults).
    duration : float
        Seconds to simulate.
    drop_height : float, optional
        If given, the figure is first raised (or lowered) so its lowest geom is this many metres
        above the floor.
    velocity : array_like, shape (nv,), optional
        Initial ``qvel``.
    pushes : sequence of Push
    start_pose : {"lift", "refuse"}
        A start pose inside the floor (by more than :data:`dynamics.bounds.START_PENETRATION`) is
        raised out of it with a warning in the result, or refused
        (:func:`dynamics.bounds.start_lift`). Not used with ``drop_height``.
    record_every : int
        Keep one state in this many steps (and the last): a long run's memory (see
        :func:`run_steps`).
    callback : callable, optional
        ``callback(step, time, qpos, qvel)`` after every step (see :func:`run_steps`).

    Returns
    -------
    SimulationResult
    """
    lifted = ""
    if pose is not None and drop_height is None:
        dz, lifted = start_lift(fm, pose, start_pose)
        if dz:
            pose = np.array(pose, dtype=float)
            pose[list(fm.dofs).index("pelvis.tz")] += dz
    if not np.isfinite(duration) or duration <= 0:
        raise LimitError(f"duration: {duration!r} s must be a positive number of seconds")
    fm.reset(pose)
    if drop_height is not None:
        if not fm.free_root:
            raise LimitError("drop_height needs a free root (the figure is fixed to the world)")
        mujoco.mj_kinematics(fm.model, fm.data)
        fm.data.qpos[fm.pose_map.free_qadr + 2] += float(drop_height) - lowest_point(fm.model, fm.data)
        mujoco.mj_forward(fm.model, fm.data)
    if velocity is not None:
        v = np.asarray(velocity, dtype=float)
        if v.shape != (fm.model.nv,) or not np.all(np.isfinite(v)):
            raise ShapeError(f"velocity: shape {v.shape} is not a finite ({fm.model.nv},) qvel")
        fm.data.qvel[:] = v
    with passive_timestep(fm.model) as h, actuation(fm.model, False), impact_contacts(fm.model), \
            passive_body(fm, np.array([max(IMPACT_TIMECONST_STEPS * h, 0.001), 1.0]), IMPACT_SOLIMP):
        res = run_steps(fm, int(round(duration / h)), pushes=pushes, mode="passive", record_every=record_every,
                        callback=callback)
    res.actuator_force[:] = 0.0
    if lifted:
        res.warnings.insert(0, lifted)
    return res


def track(fm, reference, *, fps=None, times=None, duration=None, feedforward: bool = True,
          root: str = "free", controller: str | None = None, pushes: Sequence[Push] = (), contacts=None,
          gains=None, solver: str | None = None, fix_gains: bool = False, start_pose: str = "lift",
          fall_fraction: float = 0.6, record_every: int = 1, callback=None) -> SimulationResult:
    """Physics-driven playback of a keyframed motion.

    Two controllers:

    * ``controller="wbc"`` (default, ``root="free"`` only): the whole-body controller
      (:mod:`dynamics.wbc`): joint torques from one QP per control step, nothing holds the
      pelvis; the stance feet come from the contact schedule (derived from the clip, edited by
      ``contacts``). The result's ``controller`` dict has the QP times, planned contact forces
      and torque / strength ratios.
    * ``controller="pd"``: position servos per joint (with inverse-dynamics feed-forward), the
      root free (it falls within about a second) or ``"assisted"`` (a support spring on the
      pelvis, see the module notes). Build its model with ``soles=False``: the servos and their
      feed-forward were tuned on the ellipsoid feet, and with four sole corners per foot in
      MuJoCo's soft floor the assisted spring fights the floor (compare.yaml: 13 kN RMS support
      and 4.8 deg instead of 2.9 kN and 0 deg; kinetoscope's simulate does this).

    Parameters
    ----------
    fm : FigureModel
    reference : Clip, array_like (F, D) or mapping
        See :func:`dynamics.reference.sample_reference`.
    fps, times, duration : optional
        Frame timing of an array / mapping reference; seconds to keep.
    feedforward : bool
        Add the inverse-dynamics force (see the module notes).
    root : {"free", "assisted"}
    controller : {"wbc", "pd"}, optional
        Default: ``"wbc"`` for the free root, ``"pd"`` for the assisted one.
    pushes : sequence of Push
    contacts : sequence of ContactOverride (or dicts ``foot, start, end, stance``), ContactSchedule, or None
        ``wbc``: overrides of the derived contact schedule (:mod:`dynamics.wbc.contacts`).
    gains : WBCGains or mapping, optional
        ``wbc``: controller gains and weights (:class:`dynamics.wbc.WBCGains`).
    solver : str, optional
        ``wbc``: the ``qpsolvers`` backend (default :data:`dynamics.wbc.qp.DEFAULT_SOLVER`).
    fix_gains : bool
        Lower unstable servo gains instead of raising.
    start_pose : {"lift", "refuse"}
        Free root: a first pose inside the floor (by more than
        :data:`dynamics.bounds.START_PENETRATION`) raises the whole reference out of it, with a
        warning in the result, or is refused (:func:`dynamics.bounds.start_lift`).
    fall_fraction : float
        The figure has fallen when its pelvis is below this fraction of the reference's height.
    record_every : int
        Keep one state in this many steps (and the last): a long run's memory (see
        :func:`run_steps`). ``wbc``: the controller records every step and the result is
        decimated at the end (the stored result is as small; the run's peak is not).
    callback : callable, optional
        ``pd``: ``callback(step, time, qpos, qvel)`` after every step (see :func:`run_steps`);
        ``wbc``: called over the recorded steps once the run is done.

    Returns
    -------
    SimulationResult
        ``mode="track"``; ``root_wrench`` for the assisted root; ``fell_at`` for a free root.
    """
    check_track(reference, fps, times, duration)  # issue 22
    every = validate.count(record_every, "record_every", lo=1)
    if callback is not None and not callable(callback):
        raise ShapeError(f"callback: {callback!r:.60} is not callable (callback(step, time, qpos, qvel))")
    if root not in ROOT_MODES:
        raise unknown_name("root mode", root, ROOT_MODES, "track(root=...)")
    if controller is None:  # the free root's controller is the WBC; the assisted root is the servos'
        controller = "wbc" if root == "free" else "pd"
    if controller not in CONTROLLERS:
        raise unknown_name("controller", controller, CONTROLLERS, "track(controller=...)")
    if controller == "wbc":
        if root != "free":
            raise LimitError("track: controller='wbc' drives a free root; the assisted root is the PD "
                             "servos' (controller='pd', root='assisted')")
        from .wbc.qp import DEFAULT_SOLVER
        from .wbc.run import track_wbc
        res = track_wbc(fm, reference, fps=fps, times=times, duration=duration, pushes=pushes,
                        contacts=contacts, gains=gains, solver=solver or DEFAULT_SOLVER, start_pose=start_pose)
        if callback is not None:
            for k in range(len(res.times)):
                callback(int(res.step_index[k]), float(res.times[k]), res.qpos[k].copy(), res.qvel[k].copy())
        return decimate(res, every)
    warnings = _prepare(fm, fix_gains)
    t, poses = sample_reference(fm, reference, fps=fps, times=times, duration=duration)
    if len(t) < 2:
        raise LimitError("reference: the motion is shorter than one timestep")
    if root == "free":  # a fixed or assisted root is placed by its reference, wherever it is
        dz, lifted = start_lift(fm, poses[0], start_pose)
        if dz:
            poses = poses.copy()
            poses[:, list(fm.dofs).index("pelvis.tz")] += dz
            warnings.insert(0, lifted)
    qref = fm.to_qpos(poses)
    n = len(t) - 1
    ctrl = qref[:n, fm.pose_map.act_qadr]
    m = fm.model
    support = None
    old_damping = m.dof_damping.copy()
    if root == "assisted":
        if not fm.free_root:
            raise LimitError("root='assisted' needs a free root; this model's root is fixed")
        rs = slice(fm.pose_map.free_vadr, fm.pose_map.free_vadr + 6)
        Mdiag = _root_mass_diag(fm)
        omega = 2.0 * np.pi * fm.servo_frequency
        kp_s, kv_s = Mdiag * omega ** 2, 2.0 * Mdiag * omega
        support = (qref, kp_s, kv_s)
        # the damper is MuJoCo's (implicit under implicitfast, stable for any kv); the spring is
        # explicit but its sqrt(kp/I) / bound ratio is omega * h / 4 whatever I is
        m.dof_damping[rs] = kv_s
    try:
        with actuation(m, True):
            if feedforward:
                vref, _, ff, _ = inverse_from_qpos(fm, qref, actuators=True, ctrl=ctrl)
            else:
                vref = fm.qvel_from_qpos(qref, m.opt.timestep)
        qfrc = np.zeros((n, m.nv))
        if feedforward:
            qfrc[:, fm.pose_map.act_dofadr] = ff[:, fm.pose_map.act_dofadr]
        if support is not None:
            # with feed-forward the root residual includes the damper's kv * v_ref already
            qfrc[:, rs] = ff[:, rs] if feedforward else kv_s * vref[:n, rs]
        fm.reset()
        fm.data.qpos[:] = qref[0]
        fm.data.qvel[:] = vref[0]
        mujoco.mj_forward(m, fm.data)
        res = run_steps(fm, n, ctrl=ctrl, qfrc=qfrc, pushes=pushes, support=support, mode="track",
                        record_every=every, callback=callback)
    finally:
        m.dof_damping[:] = old_damping
    res.warnings.extend(warnings)
    if fm.free_root and root == "free":
        z, zr = res.qpos[:, fm.pose_map.free_qadr + 2], qref[res.step_index, fm.pose_map.free_qadr + 2]
        down = np.flatnonzero(z < fall_fraction * zr)
        if len(down):
            res.fell_at = float(res.times[down[0]])
            res.warnings.append(f"the figure fell at t = {res.fell_at:.3f} s (pelvis below "
                                f"{fall_fraction:g} of its reference height)")
    res.reference_poses = poses[res.step_index]
    return res


def _root_mass_diag(fm) -> np.ndarray:
    d = mujoco.MjData(fm.model)
    d.qpos[:] = fm.to_qpos(fm.skeleton.defaults)
    mujoco.mj_forward(fm.model, d)
    M = np.zeros((fm.model.nv, fm.model.nv))
    mujoco.mj_fullM(fm.model, d, M)
    va = fm.pose_map.free_vadr
    return np.diag(M)[va:va + 6].copy()


def replay(fm, inverse, *, pushes: Sequence[Push] = (), record_every: int = 1, callback=None) -> SimulationResult:
    """Apply an :class:`~dynamics.inverse.InverseResult`'s forces open loop (no feedback).

    The root rows are applied too (the "hand of god"), so with ``invdiscrete`` the run reproduces
    the reference to round-off (until chaos amplifies it).

    Parameters
    ----------
    fm : FigureModel
    inverse : InverseResult
    pushes : sequence of Push
        Disturbances (the replay then departs from the reference).
    record_every : int
        Keep one state in this many steps (and the last), see :func:`run_steps`.
    callback : callable, optional
        ``callback(step, time, qpos, qvel)`` after every step (see :func:`run_steps`).

    Returns
    -------
    SimulationResult
    """
    fm.reset()
    fm.data.qpos[:] = inverse.qpos[0]
    fm.data.qvel[:] = inverse.qvel[0]
    mujoco.mj_forward(fm.model, fm.data)
    n = len(inverse.qfrc)
    ctrl = inverse.qpos[:n, fm.pose_map.act_qadr] if inverse.actuators else None
    with actuation(fm.model, inverse.actuators, getattr(inverse, "limits", True)):
        res = run_steps(fm, n, ctrl=ctrl, qfrc=inverse.qfrc, pushes=pushes, mode="replay",
                        record_every=record_every, callback=callback)
    res.reference_poses = inverse.poses[res.step_index]
    return res
