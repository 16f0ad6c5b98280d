"""A procedural walk cycle that a body can walk: footsteps with double support, planted feet, and a
pelvis moved so that the centre of mass is a linear-inverted-pendulum trajectory over them.

A keyed walk made from key poses (contact, down, passing, up) and then cleaned of foot skate
keeps its feet still but not its balance: its pelvis surges and brakes within each step, and the
feet change over with no double support. :func:`walk_cycle` builds the legs and the pelvis from
the other end:

1. **Footsteps and feet.** Right heel strike at ``t = 0``, left at ``T / 2``; each foot is in stance
   for ``T / 2 + d`` (``d = double_support * T / 2``: both feet are down for ``d`` after each heel
   strike; ``double_support`` is the fraction of the cycle in double support, ~0.2 in human
   walking). In stance the foot lands toes up (``heel_strike``), rolls flat about the heel, stays
   flat, then its heel rises about the ball (the toe joint) while the toes stay flat, up to
   ``toe_off`` at lift-off. In swing the foot rises from its toes' place, travels forward on a
   minimum-jerk curve to the next heel strike, ``2 * step`` further on, and comes down onto its
   heel from above, lifted by a bump so that its lowest point clears ``clearance``.
2. **Centre of pressure and centre of mass.** The centre of pressure moves along the stance foot
   from ``cop_heel`` to ``cop_toe`` (ahead of the ankle) in single support and over to the other
   foot in double support. The horizontal centre of mass is the periodic solution (advancing
   ``2 * step`` a cycle) of ``c_ddot = (g + z_ddot) / z * (c - p)``: the pendulum's own motion, so
   the keyed walk asks for no more than its feet can give (Kajita et al. 2001, "The 3D linear
   inverted pendulum mode"; Englsberger, Ott & Albu-Schaeffer 2015). It is solved on a fine grid
   as one linear system (second differences, periodic with drift).
3. **Pelvis and legs.** The pelvis height bobs by ``bob`` (highest at mid-stance) under the
   height the stance legs reach with the knee bent ``knee_min`` or more; its horizontal position
   is corrected until the whole body's centre of mass is on the plan (the swinging legs and arms
   move it), and each leg's thigh, knee, ankle and toe DOFs are solved by IK
   (:func:`kinematics.ik.solve`) to put the ankle, heel, ball and toe tip where step 1 says.

:func:`walk_keys` samples the result as keys; ``python -m kinetoscope.walk_keys SCENE`` writes them
into a walk scene's leg and pelvis key blocks. (``data/scenes/walk.yaml`` is not made this way:
under the whole-body controller this walk falls sooner than the keyed one; see docs/physics.md.)
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from kinematics import ik
from kinematics.errors import LimitError

__all__ = ["GaitParams", "walk_cycle", "walk_keys", "foot_targets", "cop_path", "lip_com", "body_com",
           "GAIT_DOFS"]

GRAVITY = 9.81

#: The DOFs :func:`walk_cycle` writes (per side, then the pelvis's).
GAIT_DOFS = tuple(f"{s}_{d}" for s in ("left", "right")
                  for d in ("thigh.pivot", "thigh.flexion", "thigh.twist", "knee.flexion", "ankle.flexion",
                            "toe.flexion")) + ("pelvis.tx", "pelvis.ty", "pelvis.tz")


@dataclass(frozen=True)
class GaitParams:
    """A walk's parameters (metres, seconds; angles in radians).

    Attributes
    ----------
    cycle : float
        Stride time (two steps), s.
    step : float
        Step length (heel strike to the other foot's heel strike), m.
    double_support : float
        Fraction of the cycle with both feet down (two phases), 0 <= x < 1.
    heel_strike : float
        Foot pitch at heel strike (toes up), rad.
    load : float
        Fraction of the cycle over which the foot rolls flat after heel strike.
    heel_off : float
        Fraction of the stance after which the heel starts to rise.
    toe_off : float
        Foot pitch at lift-off (heel up, toes flat), rad.
    cop_heel, cop_toe : float
        The centre of pressure's path along the stance foot, ahead of the ankle, m.
    cop_inset : float
        The centre of pressure this far inside the foot's centre line, m.
    bob : float
        Half the pelvis's vertical excursion (lowest at the heel strikes), m.
    knee_min : float
        The stance knee is bent at least this much, rad.
    swing_knee_min : float
        ... and the swing knee as it reaches for the heel strike, rad.
    clearance : float
        Lowest point of the swing foot above the floor at mid-swing, at least, m.
    samples : int
        Samples (keys) per cycle.
    """

    cycle: float = 1.1
    step: float = 0.52
    double_support: float = 0.2
    heel_strike: float = np.radians(-8.0)
    load: float = 0.08
    heel_off: float = 0.50
    toe_off: float = np.radians(40.0)
    cop_heel: float = 0.0
    cop_toe: float = 0.10
    cop_inset: float = 0.015
    bob: float = 0.025
    knee_min: float = np.radians(6.0)
    swing_knee_min: float = np.radians(2.0)
    clearance: float = 0.02
    samples: int = 64

    def __post_init__(self):
        for f in fields(self):
            v = float(getattr(self, f.name))
            if not np.isfinite(v):
                raise LimitError(f"gait: {f.name} = {v!r} must be finite")
        for name in ("cycle", "step", "samples"):
            if getattr(self, name) <= 0:
                raise LimitError(f"gait: {name} = {getattr(self, name)!r} must be > 0")
        for name in ("double_support", "load", "heel_off"):
            if not 0 <= getattr(self, name) < 1:
                raise LimitError(f"gait: {name} = {getattr(self, name)!r} must be in [0, 1)")


def _ry(b: np.ndarray) -> np.ndarray:
    """Rotations about +y by ``b`` (N,), ``(N, 3, 3)`` (positive tips the toes down)."""
    c, s = np.cos(b), np.sin(b)
    R = np.zeros(np.shape(b) + (3, 3))
    R[..., 0, 0], R[..., 0, 2], R[..., 1, 1], R[..., 2, 0], R[..., 2, 2] = c, s, 1.0, -s, c
    return R


def _smooth(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _foot_geometry(figure, side: str) -> dict:
    """The foot's points in the rest pose (flat on the floor): ankle, heel, ball (toe joint),
    toe tip, world coordinates with the pelvis at the origin's x."""
    sk = figure.skeleton
    q = np.asarray(sk.defaults, float)[None]
    W = sk.fk(q)[0]
    heel, tip = sk.site_positions(q, [f"{side}_heel", f"{side}_toe_tip"])[0]
    return {"ankle": W[sk.joint_index(f"{side}_ankle"), :3, 3].copy(),
            "ball": W[sk.joint_index(f"{side}_toe"), :3, 3].copy(), "heel": heel, "tip": tip}


def foot_targets(figure, side: str, t: np.ndarray, p: GaitParams, x0: float = 0.0) -> dict:
    """World positions of one foot's ankle, heel, ball and toe tip at times ``t``.

    Parameters
    ----------
    figure : figures.human.Figure
    side : {"left", "right"}
    t : ndarray, shape (N,)
        s; the right heel strikes at 0, the left at ``cycle / 2`` (then every cycle).
    p : GaitParams
    x0 : float
        The right foot's ankle x at its heel strike at ``t = 0``, m.

    Returns
    -------
    dict
        ``ankle``, ``heel``, ``ball``, ``tip``: ``(N, 3)``; ``stance``: ``(N,)`` bool; ``pitch``: the
        foot's pitch ``(N,)`` rad.
    """
    g = _foot_geometry(figure, side)
    T = p.cycle
    d = p.double_support * T / 2
    t_st = T / 2 + d  # stance time
    t_sw = T - t_st
    t_hs = 0.0 if side == "right" else T / 2
    x_hs0 = x0 + (0.0 if side == "right" else p.step) - g["ankle"][0]  # foot shift at its first strike
    t = np.asarray(t, float)
    k = np.floor((t - t_hs) / T)
    u = t - t_hs - k * T  # time since the last heel strike
    shift = x_hs0 + k * 2 * p.step  # this stance's foot x shift from the rest pose
    rest = {n: g[n] for n in ("ankle", "heel", "ball", "tip")}
    t_load = p.load * T
    t_ho = p.heel_off * t_st

    def placed(beta, pivot, toe_pitch, dx):
        """The foot rotated by beta about the rest point ``pivot`` then moved dx forward; the toe
        segment at world pitch toe_pitch about the ball."""
        R = _ry(beta)
        piv = rest[pivot]
        out = {}
        for n in ("ankle", "heel", "ball"):
            out[n] = (R @ (rest[n] - piv)[:, None])[..., 0] + piv
        Rt = _ry(toe_pitch)
        out["tip"] = out["ball"] + (Rt @ (rest["tip"] - rest["ball"])[:, None])[..., 0]
        shift = np.stack([dx, np.zeros_like(dx), np.zeros_like(dx)], -1)
        for n, pts in out.items():
            out[n] = pts + shift
        return out

    n = len(t)
    res = {m: np.zeros((n, 3)) for m in ("ankle", "heel", "ball", "tip")}
    pitch = np.zeros(n)
    # loading: toes up to flat about the heel
    a = u < t_load
    b = np.where(a, p.heel_strike * (1 - _smooth(u / max(t_load, 1e-9))), 0.0)
    # heel rise about the ball, the toes flat
    h = (u >= t_ho) & (u < t_st)
    v = np.clip((u - t_ho) / max(t_st - t_ho, 1e-9), 0, 1)
    b = np.where(h, p.toe_off * _smooth(v), b)
    st = u < t_st
    for m, arr in placed(b, "heel", b, shift).items():
        res[m][a] = arr[a]
    flat = st & ~a & ~h
    for m, arr in placed(np.zeros(n), "heel", np.zeros(n), shift).items():
        res[m][flat] = arr[flat]
    for m, arr in placed(b, "ball", np.zeros(n), shift).items():
        res[m][h] = arr[h]
    pitch[st] = b[st]
    # swing, from the lift-off pose to the next heel strike: the foot first rises (it leaves
    # its toes' place straight up), travels forward between 10 % and 90 % of the swing
    # (minimum jerk), and comes down onto its heel from above
    sw = ~st
    if sw.any():
        s = (u[sw] - t_st) / t_sw
        one = np.ones(sw.sum())
        p0 = placed(p.toe_off * one, "ball", 0.0 * one, shift[sw])
        p1 = placed(p.heel_strike * one, "heel", p.heel_strike * one, shift[sw] + 2 * p.step)
        beta, toe_pitch, z_lin, bump = _swing_profile(p, s, p0["ankle"][0, 2], p1["ankle"][0, 2])
        go = _min_jerk((s - 0.1) / 0.8)[:, None]
        ank = p0["ankle"] + (p1["ankle"] - p0["ankle"]) * go
        # the clearance bump's height from a fixed grid (not from the samples asked for)
        sg = np.linspace(0.0, 1.0, 201)
        bg, tg, zg, shape = _swing_profile(p, sg, p0["ankle"][0, 2], p1["ankle"][0, 2])
        ank[:, 2] = z_lin + _swing_bump(p, sg, bg, tg, zg, g, shape) * bump
        R = _ry(beta)
        res["ankle"][sw] = ank
        for m in ("heel", "ball"):
            res[m][sw] = ank + (R @ (g[m] - g["ankle"])[:, None])[..., 0]
        Rt = _ry(toe_pitch)
        res["tip"][sw] = res["ball"][sw] + (Rt @ (g["tip"] - g["ball"])[:, None])[..., 0]
        pitch[sw] = beta
    res["stance"] = st
    res["pitch"] = pitch
    res["swing_phase"] = np.where(st, 0.0, (u - t_st) / t_sw)
    return res


def _min_jerk(u):
    u = np.clip(u, 0.0, 1.0)
    return u ** 3 * (10.0 - 15.0 * u + 6.0 * u * u)


def _swing_profile(p, s, z0, z1):
    """Over the swing phase ``s`` in [0, 1]: the foot's pitch, the toes' world pitch (flat on the
    floor at lift-off, on the foot's line by the heel strike), the ankle's height without the
    clearance bump, and the bump's shape (0 at both ends, 1 at mid-swing)."""
    beta = p.toe_off + (p.heel_strike - p.toe_off) * _min_jerk(s)
    toe_pitch = beta * _smooth((s - 0.1) / 0.8)
    z = z0 + (z1 - z0) * _min_jerk(s)
    return beta, toe_pitch, z, 16.0 * s * s * (1 - s) * (1 - s)


def _swing_bump(p, s, beta, toe_pitch, z_ankle, g, shape):
    """The height (m) of the clearance bump (times ``shape``): the swing foot's lowest point
    (heel, the ball's underside, toe tip) at least ``clearance`` above the floor over the middle
    of the swing."""
    R = _ry(beta)
    under = g["ball"] - np.array([0.0, 0.0, g["ball"][2] - g["tip"][2]])
    low = np.full(len(s), np.inf)
    ank = np.zeros((len(s), 3))
    ank[:, 2] = z_ankle
    for r in (g["heel"] - g["ankle"], under - g["ankle"]):
        low = np.minimum(low, ank[:, 2] + (R @ r[:, None])[..., 0][:, 2])
    ball = ank + (R @ (g["ball"] - g["ankle"])[:, None])[..., 0]
    tip = ball + (_ry(toe_pitch) @ (g["tip"] - g["ball"])[:, None])[..., 0]
    low = np.minimum(low, tip[:, 2])
    mid = (s > 0.25) & (s < 0.75)
    need = (p.clearance - low[mid]) / np.maximum(shape[mid], 1e-6)
    return max(0.0, float(need.max())) if mid.any() else 0.0


def cop_path(t: np.ndarray, p: GaitParams, y_foot: float, x0: float = 0.0) -> np.ndarray:
    """The planned centre of pressure ``(N, 2)`` at times ``t``: along the stance foot in single
    support, from one foot to the other in double support (the ankles' x at heel strike are
    ``x0 + k * step``, right foot at even ``k``; feet at ``y = -+ y_foot``)."""
    T = p.cycle
    d = p.double_support * T / 2
    half = T / 2
    k = np.floor(np.asarray(t, float) / half)
    u = np.asarray(t, float) - k * half  # time since the last heel strike (foot k's)
    xk = x0 + k * p.step
    yk = np.where(k % 2 == 0, -1.0, 1.0) * (y_foot - p.cop_inset)
    ss = u >= d
    out = np.zeros((len(u), 2))
    # single support on foot k: heel to toe
    v = np.clip((u - d) / max(half - d, 1e-9), 0, 1)
    out[:, 0] = np.where(ss, xk + p.cop_heel + (p.cop_toe - p.cop_heel) * v, 0.0)
    out[:, 1] = np.where(ss, yk, 0.0)
    # double support: from foot k-1's toe to foot k's heel
    w = np.clip(u / max(d, 1e-9), 0, 1)
    x_from, y_from = xk - p.step + p.cop_toe, -yk
    out[~ss, 0] = (x_from + (xk + p.cop_heel - x_from) * w)[~ss]
    out[~ss, 1] = (y_from + (yk - y_from) * w)[~ss]
    return out


def lip_com(p_cop: np.ndarray, z: np.ndarray, h: float, drift: np.ndarray) -> np.ndarray:
    """The periodic horizontal CoM of a pendulum over a periodic centre of pressure.

    Solves ``(c[k+1] - 2 c[k] + c[k-1]) / h^2 = w[k] (c[k] - p[k])``, ``w = (g + z_ddot) / z``,
    with ``c[k + N] = c[k] + drift`` (one cycle of ``N`` samples advances by ``drift``).

    Parameters
    ----------
    p_cop : ndarray, shape (N, 2)
        Centre of pressure over one cycle (the same drift), m.
    z : ndarray, shape (N,)
        CoM height over the cycle (periodic), m.
    h : float
        Sample spacing, s.
    drift : ndarray, shape (2,)
        m per cycle.

    Returns
    -------
    ndarray, shape (N, 2)
    """
    n = len(p_cop)
    zdd = (np.roll(z, -1) - 2 * z + np.roll(z, 1)) / h ** 2
    w = (GRAVITY + zdd) / z
    A = np.zeros((n, n))
    idx = np.arange(n)
    A[idx, idx] = -2.0 / h ** 2 - w
    A[idx, (idx + 1) % n] += 1.0 / h ** 2
    A[idx, (idx - 1) % n] += 1.0 / h ** 2
    rhs = -w[:, None] * p_cop
    # the wrap-around neighbours are a cycle ahead / behind: +- drift
    rhs[-1] -= drift / h ** 2
    rhs[0] += drift / h ** 2
    return np.linalg.solve(A, rhs)


def body_com(figure, poses: np.ndarray) -> np.ndarray:
    """Whole-body centre of mass ``(F, 3)`` from the segments' masses (the same rule as
    :func:`dynamics.ground.com_positions`, which ``figures`` cannot import)."""
    sk = figure.skeleton
    T = sk.fk(np.atleast_2d(np.asarray(poses, float)))
    segs = list(figure.segments.values())
    ji = np.array([sk.joint_index(s.joint) for s in segs])
    m = np.array([float(s.mass) for s in segs])
    c = np.array([np.asarray(s.com, float) for s in segs])
    Ts = T[:, ji]
    w = np.einsum("fsij,sj->fsi", Ts[..., :3, :3], c) + Ts[..., :3, 3]
    return np.einsum("s,fsi->fi", m, w) / m.sum()


def _leg_ik(sk, Q, targets, side):
    dofs = [f"{side}_{d}" for d in ("thigh.pivot", "thigh.flexion", "thigh.twist", "knee.flexion",
                                     "ankle.flexion", "toe.flexion")]
    dofs = [d for d in dofs if d in sk.dofs]
    tasks = [ik.Position(targets["ankle"], joint=f"{side}_ankle", tolerance=1e-6),
             ik.Position(targets["ball"], joint=f"{side}_toe", tolerance=1e-6),
             ik.Position(targets["heel"], site=f"{side}_heel", tolerance=1e-6),
             ik.Position(targets["tip"], site=f"{side}_toe_tip", tolerance=1e-6)]
    start = Q.copy()
    knee = sk.dof_index(f"{side}_knee.flexion")
    start[:, knee] = np.maximum(start[:, knee], np.radians(10.0))  # a straight knee is singular
    res = ik.solve(sk, tasks, pose=start, dofs=dofs, start="pose", restarts=0, max_iterations=100)
    return np.asarray(res.pose, float).reshape(Q.shape)


def walk_cycle(figure, base: np.ndarray, times: np.ndarray, p: GaitParams = GaitParams(), *, x0: float = 0.0,
               iterations: int = 4, fine: int = 8) -> tuple[np.ndarray, dict]:
    """Legs and pelvis of one walk cycle on top of ``base`` poses (arms, spine).

    Parameters
    ----------
    figure : figures.human.Figure
    base : ndarray, shape (N, D)
        Poses at ``times`` whose other DOFs (arms, trunk) are kept.
    times : ndarray, shape (N,)
        Sample times within ``[0, cycle]`` (uniform), s.
    p : GaitParams
    x0 : float
        The right ankle's x at its heel strike at ``t = 0``, m.
    iterations : int
        CoM-plan / pelvis / IK rounds.
    fine : int
        The CoM plan's grid is ``fine`` times finer than ``times``.

    Returns
    -------
    poses : ndarray, shape (N, D)
    info : dict
        ``com`` (N, 3) the body's CoM, ``com_plan`` (N, 2), ``cop`` (N, 2), ``feet``: per side the
        :func:`foot_targets`, ``ik_error_m`` the largest foot-point error, ``knee_min`` (rad).
    """
    sk = figure.skeleton
    times = np.asarray(times, float)
    Q = np.array(base, float, copy=True)
    y_foot = abs(float(_foot_geometry(figure, "left")["ankle"][1]))
    feet = {s: foot_targets(figure, s, times, p, x0) for s in ("left", "right")}
    # the plan's fine periodic grid over one cycle
    nf = max(16, int(round(fine * p.samples)))
    hf = p.cycle / nf
    tf = hf * np.arange(nf)
    cop_f = cop_path(tf, p, y_foot, x0)
    drift = np.array([2 * p.step, 0.0])
    ix, iy, iz = (sk.dof_index(f"pelvis.{a}") for a in ("tx", "ty", "tz"))
    for d in GAIT_DOFS[:-3]:
        if d in sk.dofs:
            Q[:, sk.dof_index(d)] = 0.0
    Q[:, [sk.dof_index(f"{s}_knee.flexion") for s in ("left", "right")]] = np.radians(15.0)
    W0 = sk.fk(np.asarray(sk.defaults, float)[None])[0]
    d0 = np.asarray(sk.defaults, float)[[ix, iy, iz]]
    # the pelvis's world position is its joint offset plus (tx, ty, tz)
    pel0 = W0[sk.joint_index("pelvis"), :3, 3] - d0
    # start: the pelvis over the planned CoM
    zc = np.full(nf, body_com(figure, np.asarray(sk.defaults, float)[None])[0, 2] - 0.03)
    c_plan_f = lip_com(cop_f, zc, hf, drift)
    Q[:, ix] = _periodic_interp(times, tf, c_plan_f[:, 0], p.cycle, drift[0]) - pel0[0]
    Q[:, iy] = _periodic_interp(times, tf, c_plan_f[:, 1], p.cycle, 0.0) - pel0[1]
    lmax = _leg_reach(sk, p.knee_min)
    lswing = _leg_reach(sk, p.swing_knee_min)
    hip = {s: W0[sk.joint_index(f"{s}_thigh"), :3, 3] - W0[sk.joint_index("pelvis"), :3, 3]
           for s in ("left", "right")}
    info = {}
    for _ in range(max(1, iterations)):
        # pelvis height: a bob (highest at mid-stance) under what the stance legs reach
        zmax = np.full(len(times), np.inf)
        for s in ("left", "right"):
            f = feet[s]
            dx = f["ankle"][:, 0] - (pel0[0] + Q[:, ix] + hip[s][0])
            dy = f["ankle"][:, 1] - (pel0[1] + Q[:, iy] + hip[s][1])
            # the pelvis's world height that puts this hip at the leg's reach
            # stance legs, and the swing leg reaching for its heel strike (its last fifth)
            L = np.where(f["stance"], lmax, lswing)
            reach = f["ankle"][:, 2] + np.sqrt(np.maximum(L ** 2 - dx ** 2 - dy ** 2, 0.0)) - hip[s][2]
            late = f["stance"] | (f["swing_phase"] > 0.8)
            zmax = np.where(late, np.minimum(zmax, reach), zmax)
        # lowest at the heel strikes (the legs spread), highest between them
        t_peak = p.cycle / 4
        wave = p.bob * np.cos(4 * np.pi * (times - t_peak) / p.cycle)
        Q[:, iz] = float(np.min(zmax - wave)) + wave - pel0[2]
        for s in ("left", "right"):
            Q = _leg_ik(sk, Q, feet[s], s)
        com = body_com(figure, Q)
        # the plan with the body's CoM height; the pelvis moved by the CoM's miss
        zc = _periodic_interp(tf, times, com[:, 2], p.cycle, 0.0)
        c_plan_f = lip_com(cop_f, zc, hf, drift)
        c_plan = np.stack([_periodic_interp(times, tf, c_plan_f[:, j], p.cycle, drift[j]) for j in range(2)], 1)
        Q[:, ix] += c_plan[:, 0] - com[:, 0]
        Q[:, iy] += c_plan[:, 1] - com[:, 1]
    for s in ("left", "right"):
        Q = _leg_ik(sk, Q, feet[s], s)
    com = body_com(figure, Q)
    err = 0.0
    W = sk.fk(Q)
    for s in ("left", "right"):
        got = {"ankle": W[:, sk.joint_index(f"{s}_ankle"), :3, 3], "ball": W[:, sk.joint_index(f"{s}_toe"), :3, 3]}
        got["heel"], got["tip"] = np.moveaxis(sk.site_positions(Q, [f"{s}_heel", f"{s}_toe_tip"]), 1, 0)
        for m, pos in got.items():
            err = max(err, float(np.linalg.norm(pos - feet[s][m], axis=1).max()))
    knees = Q[:, [sk.dof_index(f"{s}_knee.flexion") for s in ("left", "right")]]
    info.update(com=com, com_plan=c_plan, cop=np.stack([_periodic_interp(times, tf, cop_f[:, j], p.cycle, drift[j])
                                                        for j in range(2)], 1),
                feet=feet, ik_error_m=err, knee_min=float(knees.min()))
    return Q, info


def _periodic_interp(t, tp, xp, period, drift):
    """``xp`` sampled at ``tp`` over one period (advancing ``drift`` a period) at ``t``."""
    tp = np.asarray(tp, float)
    xe = np.concatenate([xp[-1:] - drift, xp, xp[:1] + drift])
    te = np.concatenate([tp[-1:] - period, tp, tp[:1] + period])
    k = np.floor((np.asarray(t, float) - tp[0]) / period)
    return np.interp(np.asarray(t, float) - k * period, te, xe) + k * drift


def _leg_reach(sk, knee_min):
    l1 = float(np.linalg.norm(sk.joint("left_knee").offset))
    l2 = float(np.linalg.norm(sk.joint("left_ankle").offset))
    return float(np.sqrt(l1 ** 2 + l2 ** 2 + 2 * l1 * l2 * np.cos(knee_min)))


def walk_keys(figure, base_fn, p: GaitParams = GaitParams(), x0: float = 0.0):
    """Keys of one cycle for :data:`GAIT_DOFS`: ``{dof: (times (S+1,), values (S+1,))}`` (radians,
    metres), the last sample one cycle on (``pelvis.tx`` advanced by ``2 * step``).

    Parameters
    ----------
    figure : figures.human.Figure
    base_fn : callable
        ``base_fn(times) -> poses (N, D)`` for the DOFs that are not the gait's (arms, trunk).
    p : GaitParams
    x0 : float
    """
    t = p.cycle * np.arange(p.samples + 1) / p.samples
    Q, info = walk_cycle(figure, base_fn(t), t, p, x0=x0)
    sk = figure.skeleton
    out = {d: (t, Q[:, sk.dof_index(d)]) for d in GAIT_DOFS if d in sk.dofs}
    return out, info
