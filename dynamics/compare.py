"""Keyframed against physics-driven motion: metrics, a JSON-able report, and the data for plots.

:func:`compare` takes a :class:`~dynamics.results.SimulationResult` (from ``track`` or ``replay``,
which carry the reference on the same time grid) and optionally the
:class:`~dynamics.inverse.InverseResult` of the same reference. Everything is computed with our
own batched FK over all frames at once (no MuJoCo calls, no loop over frames):

* per-DOF angle error over time: RMS and max (degrees), the worst DOFs;
* drift of the effectors (hands, feet, head): distance between simulated and keyframed site, m;
* foot sliding while in contact: horizontal travel of the foot site over frames where the foot
  touches the floor (simulated: MuJoCo's contact sensor; keyframed: lowest foot volume within
  ``contact_height`` of the floor), m;
* floor penetration of the keyframed feet (and of the whole keyframed figure), m;
* centre of mass against the support polygon: signed horizontal distance from the COM to the
  convex hull of the foot volumes' floor contact points (positive inside; see
  :func:`support_margin`) ``u`` with ``h_P`` the support function;
* torque and energy: peak / RMS joint torque, mechanical work ``sum |tau . qdot| dt``, kinetic
  and potential energy;
* jerk of each motion: RMS third derivative of the joint angles (rad/s^3) and of the effector
  positions (m/s^3).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

import numpy as np

from kinematics.errors import ShapeError

from .ground import com_positions, lowest_points

__all__ = ["Comparison", "compare", "com_positions", "support_margin"]

_DIRS = np.stack([np.cos(np.linspace(0, 2 * np.pi, 72, endpoint=False)),
                  np.sin(np.linspace(0, 2 * np.pi, 72, endpoint=False))], axis=1)
# unit directions sampling each volume's surface for floor-contact points
_SPH = np.array([[x, y, z] for x in (-1, 0, 1) for y in (-1, 0, 1) for z in (-1, 0, 1) if (x, y, z) != (0, 0, 0)],
                dtype=float)
_SPH /= np.linalg.norm(_SPH, axis=1, keepdims=True)


def _foot_joints(figure) -> dict[str, list[str]]:
    sk = figure.skeleton
    out = {}
    for eff in ("left_foot", "right_foot"):
        site = figure.effectors.get(eff)
        if site is None or site not in sk.sites:
            continue
        j = sk.sites[site].joint
        out[eff] = [sk.joint_names[i] for i in sk.subtree(j)]
    return out


def _contact_points(figure, poses, joints: list[str], height: float):
    """Surface sample points of the volumes on ``joints`` and whether each is within ``height``
    of the floor: ``(F, P, 3)``, ``(F, P)``."""
    sk = figure.skeleton
    segs = [s for s in figure.segments.values() if s.joint in joints]
    T = sk.fk(np.atleast_2d(poses))
    pts = []
    for s in segs:  # a handful of foot volumes; each vectorised over frames
        Tj = T[:, sk.joint_index(s.joint)]
        a, b = np.asarray(s.start, float), np.asarray(s.end, float)
        if s.shape == "ellipsoid":
            local = 0.5 * (a + b) + _SPH * np.asarray(s.radii, float)
        elif s.shape == "sphere":
            local = 0.5 * (a + b) + _SPH * float(s.radius)
        else:
            local = np.concatenate([a + _SPH * float(s.radius), b + _SPH * float(s.radius)])
        pts.append(local @ np.swapaxes(Tj[:, :3, :3], 1, 2) + Tj[:, None, :3, 3])
    if not pts:
        F = len(np.atleast_2d(poses))
        return np.zeros((F, 0, 3)), np.zeros((F, 0), bool)
    P = np.concatenate(pts, axis=1)
    return P, P[..., 2] < height


def support_margin(points, mask, com) -> np.ndarray:
    """Signed horizontal distance from the COM to the convex hull of the masked points.

    The hull's vertices are found, for all frames at once, as the support points
    ``argmax_p u_k . p`` in 72 directions ``u_k`` (counter-clockwise); consecutive distinct
    support points are hull edges (a vertex whose normal cone is narrower than 5 degrees may be
    skipped, an error of second order). Inside, the margin is the distance to the nearest edge
    line; outside, minus the distance to the nearest edge segment.

    Parameters
    ----------
    points : ndarray, shape (F, P, 3)
    mask : ndarray, shape (F, P) bool
        Points in contact.
    com : ndarray, shape (F, 3)

    Returns
    -------
    ndarray, shape (F,)
        Metres, positive inside the support polygon; NaN where nothing touches the floor.
    """
    mask = np.asarray(mask, bool)
    F = len(com)
    keep = mask.any(axis=0)  # points that never touch cannot shape the polygon
    if not keep.any():
        return np.full(F, np.nan)
    pts, mask = np.asarray(points)[:, keep, :2], mask[:, keep]
    proj = np.where(mask[..., None], pts @ _DIRS.T, -np.inf)  # (F, P, K)
    sup = proj.argmax(axis=1)  # (F, K) support point per direction
    a = np.take_along_axis(pts, sup[..., None], axis=1)  # (F, K, 2), counter-clockwise
    b = np.roll(a, -1, axis=1)
    e = b - a
    L2 = np.sum(e * e, axis=-1)
    valid = L2 > 1e-24
    c = np.asarray(com)[:, None, :2]
    rel = c - a
    with np.errstate(invalid="ignore", divide="ignore"):
        side = np.where(valid, (e[..., 0] * rel[..., 1] - e[..., 1] * rel[..., 0]) / np.sqrt(L2), np.inf)
        u = np.where(valid, np.clip(np.sum(rel * e, axis=-1) / L2, 0.0, 1.0), 0.0)
    seg = np.linalg.norm(a + u[..., None] * e - c, axis=-1)
    has_edge = valid.any(axis=1)
    inside = has_edge & np.all(side >= -1e-12, axis=1)
    margin = np.where(inside, np.min(side, axis=1), -np.min(seg, axis=1))
    return np.where(mask.any(axis=1), margin, np.nan)


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _jerk(x: np.ndarray, h: float) -> np.ndarray:
    return np.diff(x, n=3, axis=0) / h ** 3 if len(x) > 3 else np.zeros((0,) + x.shape[1:])


def _rms(x, axis=None):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x ** 2))) if axis is None else np.sqrt(np.mean(x ** 2, axis=axis))


def _sliding(pos: np.ndarray, contact: np.ndarray) -> float:
    step = np.linalg.norm(np.diff(pos[:, :2], axis=0), axis=1)
    both = contact[1:] & contact[:-1]
    return float(step[both].sum())


@dataclass
class Comparison:
    """The comparison of one keyframed and one simulated motion.

    Attributes
    ----------
    report : dict
        JSON-able metrics (floats, lists, dicts of str).
    plots : dict
        Plot data: ``times`` (N,) and named series (numpy arrays over the same times, or
        ``(N, k)`` with ``labels``); the application draws them.
    """

    report: dict
    plots: dict = field(repr=False)

    def to_json(self, indent: int | None = 2) -> str:
        """The report as JSON text."""
        return json.dumps(self.report, indent=indent)

    def plots_json(self) -> dict:
        """The plot data with arrays turned into (nested) lists, NaN / Inf as None."""
        return _jsonable(self.plots)


def compare(result, inverse=None, *, contact_height: float = 0.02, top: int = 5) -> Comparison:
    """Compare a simulated run with the keyframed reference it followed.

    Parameters
    ----------
    result : SimulationResult
        From :func:`dynamics.simulate.track` or :func:`~dynamics.simulate.replay` (it carries
        ``reference_poses`` on its own time grid).
    inverse : InverseResult, optional
        Inverse dynamics of the same reference (torques the keyframes need, root residual).
    contact_height : float
        A keyframed foot volume lower than this (m) is in contact.
    top : int
        How many worst DOFs to list and plot.

    Returns
    -------
    Comparison
    """
    fm = result.fm
    fig = fm.figure
    ref = result.reference_poses
    if ref is None:
        raise ShapeError("compare: the result carries no reference_poses (use a track or replay result)")
    sim = result.poses
    if ref.shape != sim.shape:
        raise ShapeError(f"compare: reference {ref.shape} and simulation {sim.shape} differ in shape")
    t = result.times
    h = result.dt
    sk = fm.skeleton
    rot = ~np.asarray(sk.dof_is_translation, bool)
    act = np.asarray(fm.pose_map.act_dof)
    act_rot = act[rot[act]]
    err = np.degrees(_wrap(sim[:, act_rot] - ref[:, act_rot]))
    per_rms = _rms(err, axis=0)
    per_max = np.abs(err).max(axis=0)
    order = np.argsort(-per_rms)[:top]
    names = [fm.dofs[i] for i in act_rot]
    rep: dict = {"mode": result.mode, "duration_s": float(t[-1] - t[0]), "frames": int(len(t)),
                 "angle_error_deg": {
                     "rms": _rms(err), "max": float(np.abs(err).max()) if err.size else 0.0,
                     "worst": [{"dof": names[i], "rms": float(per_rms[i]), "max": float(per_max[i])} for i in order],
                     "per_dof_rms": {n: float(v) for n, v in zip(names, per_rms)},
                     "per_dof_max": {n: float(v) for n, v in zip(names, per_max)}},
                 "fell_at_s": result.fell_at}
    plots: dict = {"times": t, "angle_error_rms_deg": _rms(err, axis=1),
                   "angle_error_worst_deg": {"labels": [names[i] for i in order], "values": err[:, order]}}
    # effectors
    eff = {} if fig is None else {k: v for k, v in fig.effectors.items()
                                  if k in ("left_hand", "right_hand", "left_foot", "right_foot", "head")
                                  and v in sk.sites}
    if eff:
        sites = list(eff.values())
        ps, pr = sk.site_positions(sim, sites), sk.site_positions(ref, sites)
        dist = np.linalg.norm(ps - pr, axis=-1)
        rep["effector_drift_m"] = {k: {"max": float(dist[:, i].max()), "final": float(dist[-1, i]),
                                       "rms": _rms(dist[:, i])} for i, k in enumerate(eff)}
        plots["effector_drift_m"] = {"labels": list(eff), "values": dist}
        rep["jerk"] = {"joint_rms_rad_s3": {"keyframed": _rms(_jerk(ref[:, act_rot], h)),
                                            "simulated": _rms(_jerk(sim[:, act_rot], h))},
                       "effector_rms_m_s3": {k: {"keyframed": _rms(_jerk(pr[:, i], h)),
                                                 "simulated": _rms(_jerk(ps[:, i], h))} for i, k in enumerate(eff)}}
    else:
        rep["jerk"] = {"joint_rms_rad_s3": {"keyframed": _rms(_jerk(ref[:, act_rot], h)),
                                            "simulated": _rms(_jerk(sim[:, act_rot], h))}}
    if fig is not None and fig.segments:
        _feet_and_balance(fm, fig, result, ref, sim, eff, contact_height, rep, plots)
    _torque_energy(fm, result, inverse, rep, plots)
    return Comparison(report=_jsonable(rep), plots=plots)


def _feet_and_balance(fm, fig, result, ref, sim, eff, contact_height, rep, plots):
    sk = fig.skeleton
    feet = _foot_joints(fig)
    low_ref = lowest_points(fig, ref)  # (N, S)
    seg_names = list(fig.segments)
    rep["floor_penetration_keyframed_m"] = {"figure_min_z": float(low_ref.min()),
                                            "frames_below_1mm": int((low_ref.min(axis=1) < -1e-3).sum())}
    plots["lowest_point_keyframed_m"] = low_ref.min(axis=1)
    sliding, feet_rep = {}, {}
    all_pts_r, all_mask_r, all_pts_s, all_mask_s = [], [], [], []
    for foot, joints in feet.items():
        idx = [i for i, n in enumerate(seg_names) if fig.segments[n].joint in joints]
        low_f = low_ref[:, idx].min(axis=1) if idx else np.full(len(ref), np.inf)
        contact_ref = low_f < contact_height
        bodies = [k for k, b in enumerate(result.contact_bodies) if b in joints]
        contact_sim = result.in_contact[:, bodies].any(axis=1) if bodies else np.zeros(len(sim), bool)
        site = eff.get(foot)
        if site is not None:
            pr = sk.site_positions(ref, [site])[:, 0]
            ps = sk.site_positions(sim, [site])[:, 0]
            sliding[foot] = {"keyframed_m": _sliding(pr, contact_ref), "simulated_m": _sliding(ps, contact_sim)}
        feet_rep[foot] = {"min_z_keyframed_m": float(low_f.min()),
                          "max_penetration_keyframed_m": float(max(0.0, -low_f.min())),
                          "contact_fraction_keyframed": float(contact_ref.mean()),
                          "contact_fraction_simulated": float(contact_sim.mean())}
        plots[f"{foot}_contact"] = {"labels": ["keyframed", "simulated"],
                                    "values": np.stack([contact_ref, contact_sim], axis=1)}
        p, m = _contact_points(fig, ref, joints, contact_height)
        all_pts_r.append(p); all_mask_r.append(m)
        p, m = _contact_points(fig, sim, joints, contact_height)
        all_pts_s.append(p); all_mask_s.append(m)
    rep["feet"] = feet_rep
    rep["foot_sliding_m"] = sliding
    com_r, com_s = com_positions(fig, ref), com_positions(fig, sim)
    if all_pts_r:
        mr = support_margin(np.concatenate(all_pts_r, 1), np.concatenate(all_mask_r, 1), com_r)
        ms = support_margin(np.concatenate(all_pts_s, 1), np.concatenate(all_mask_s, 1), com_s)
        rep["com_support"] = {
            k: {"min_margin_m": float(np.nanmin(v)) if np.isfinite(v).any() else None,
                "frames_outside": int((v < 0).sum()), "frames_without_support": int(np.isnan(v).sum())}
            for k, v in (("keyframed", mr), ("simulated", ms))}
        plots["com_support_margin_m"] = {"labels": ["keyframed", "simulated"], "values": np.stack([mr, ms], axis=1)}
    plots["com_m"] = {"labels": ["keyframed x", "keyframed y", "keyframed z", "simulated x", "simulated y",
                                 "simulated z"], "values": np.concatenate([com_r, com_s], axis=1)}
    rep["com_drift_m"] = {"max": float(np.linalg.norm(com_s - com_r, axis=1).max()),
                          "final": float(np.linalg.norm(com_s[-1] - com_r[-1]))}


def _torque_energy(fm, result, inverse, rep, plots):
    h = result.dt
    tau = result.joint_torques[:-1]
    qd = result.qvel[:-1, fm.pose_map.act_dofadr]
    te = {"simulated": {"peak_Nm": float(np.abs(tau).max()) if tau.size else 0.0,
                        "rms_Nm": _rms(tau) if tau.size else 0.0,
                        "work_abs_J": float(np.abs(tau * qd).sum() * h)}}
    plots["torque_norm_Nm"] = {"labels": ["simulated"], "values": np.linalg.norm(result.joint_torques, axis=1)[:, None]}
    if inverse is not None:
        ti = inverse.joint_torques
        qi = inverse.qvel[:-1, fm.pose_map.act_dofadr]
        te["inverse_dynamics"] = {"peak_Nm": float(np.abs(ti).max()) if ti.size else 0.0,
                                  "rms_Nm": _rms(ti) if ti.size else 0.0,
                                  "work_abs_J": float(np.abs(ti * qi).sum() * h)}
        rep["strength"] = inverse.strength()[:10]
        rep["strength_exceeded"] = [r["dof"] for r in inverse.strength() if r["exceeds"]]
        if inverse.root_wrench is not None:
            rep["root_residual"] = inverse.report().get("root_residual")
        n = min(len(ti), len(result.times))
        norm = np.full(len(result.times), np.nan)
        norm[:n] = np.linalg.norm(ti[:n], axis=1)
        plots["torque_norm_Nm"] = {"labels": ["simulated", "inverse dynamics"],
                                   "values": np.stack([np.linalg.norm(result.joint_torques, axis=1), norm], axis=1)}
    rep["torque"] = te
    rep["energy_J"] = {"kinetic_max": float(result.energy[:, 1].max()), "kinetic_final": float(result.energy[-1, 1]),
                       "potential_range": float(np.ptp(result.energy[:, 0]))}
    plots["energy_J"] = {"labels": ["potential", "kinetic"], "values": result.energy}
    if result.root_wrench is not None:
        f = np.linalg.norm(result.root_wrench[:-1, :3], axis=1)
        rep["root_support"] = {"force_rms_N": _rms(f), "force_max_N": float(f.max()) if f.size else 0.0}
        plots["root_support_force_N"] = np.linalg.norm(result.root_wrench[:, :3], axis=1)


def _jsonable(x):
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (np.floating, float)):
        return None if not np.isfinite(x) else float(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    return x
