"""Scenes through MuJoCo (the ``dynamics`` package): passive, track, and the keyframed comparison.

:func:`simulate_poses` runs the figure from a scene's keyed poses (F, D) and resamples the
simulated motion back onto the frame times, so the renderer can draw it like any other motion;
:func:`metrics` gives the ``simulate --json`` figures.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import dynamics.model as dyn_model
import dynamics.simulate as dyn_simulate
from dynamics.names import CONTROLLERS, ROOT_MODES

__all__ = ["SimRun", "simulate_poses", "metrics", "parse_push", "ROOT_MODES", "CONTROLLERS"]


@dataclass
class SimRun:
    """A simulation resampled on the frame times.

    Attributes
    ----------
    mode : str
        ``passive`` or ``track``.
    poses : ndarray, shape (F, D)
        Simulated poses at the frame times.
    reference : ndarray, shape (F, D)
        The keyed poses it started from / followed.
    times : ndarray, shape (F,)
    result : dynamics.results.SimulationResult
        The run at the simulation's own time step.
    wall_s : float
        Wall-clock seconds the run took (for the real-time factor).
    """

    mode: str
    poses: np.ndarray
    reference: np.ndarray
    times: np.ndarray
    result: object
    wall_s: float
    figure: object


def parse_push(text: str):
    """``BODY:FX,FY,FZ@T+DUR`` (newtons, seconds) -> ``dynamics.simulate.Push``.

    Raises
    ------
    LimitError
        A malformed or non-finite push, naming it and the form expected.
    """
    from dynamics.simulate import Push
    from kinematics.errors import LimitError
    form = "BODY:FX,FY,FZ@T+DUR (e.g. pelvis:150,0,0@1.0+0.1)"
    try:
        body, rest = text.split(":", 1)
        force, when = rest.split("@", 1)
        t, dur = when.split("+", 1)
        f = [float(x) for x in force.split(",")]
        t, dur = float(t), float(dur)
    except ValueError:
        raise LimitError(f"--push {text!r}: not of the form {form}") from None
    if len(f) != 3 or not all(np.isfinite(f + [t, dur])) or t < 0 or dur <= 0:
        raise LimitError(f"--push {text!r}: needs 3 finite force components, a time >= 0 and a duration > 0 "
                         f"({form})")
    return Push(body.strip(), force=tuple(f), time=t, duration=dur)


def simulate_poses(scene, times: np.ndarray, poses: np.ndarray, mode: str = "track",
                   root: str | None = None, controller: str | None = None, pushes=None,
                   record_every: int = 1) -> SimRun:
    """Simulate a scene's motion.

    Parameters
    ----------
    scene : kinetoscope.scene.Scene
    times : ndarray, shape (F,)
        Frame times, seconds (uniform).
    poses : ndarray, shape (F, D)
        Keyed (and IK-corrected) poses.
    mode : {"passive", "track"}
        ``passive``: a ragdoll released from the first pose; ``track``: the keys followed.
    root : {"free", "assisted"}, optional
        ``track``: nothing holds the pelvis, or a support spring does ("hand of god"); default
        the scene's ``dynamics.root`` (``free``).
    controller : {"wbc", "pd"}, optional
        ``track``: the whole-body QP controller (free root) or PD servos with inverse-dynamics
        feed-forward; default the scene's ``dynamics.controller`` (``wbc``).
    pushes : sequence of dynamics.simulate.Push, optional
        Added to the scene's ``dynamics.pushes``.
    record_every : int
        Keep one simulation state in this many physics steps (and the last); the frames are
        resampled from the kept states (see :func:`dynamics.simulate.run_steps`).

    Returns
    -------
    SimRun
        With ``cheat`` (:class:`dynamics.wbc.cheat.CheatReport`, track mode, free-root figures).
    """
    from kinematics.errors import KinetoscopeError, SceneError
    if len(times) < 2 and mode != "passive":
        raise SceneError(f"{scene.loc.file}: duration: {scene.duration:g} s at {scene.fps} fps is "
                         "one frame; tracking needs at least two (a longer duration or a higher fps)")
    model, simulate = dyn_model, dyn_simulate
    spec = scene.spec["dynamics"]
    root = spec.get("root", "free") if root is None else root
    controller = spec.get("controller", "wbc") if controller is None else controller
    fig = scene.figure
    step = float(spec["timestep"])
    # the whole-body controller stands on flat soles; the PD servos on the ellipsoid feet they
    # were tuned on (see dynamics.simulate.track)
    fm = model.build_model(fig, timestep=step, soles=not (mode == "track" and controller == "pd"))
    all_pushes = [simulate.Push(p["body"], force=tuple(p["force"]), time=float(p["time"]),
                                duration=float(p["duration"])) for p in spec.get("pushes", [])]
    all_pushes += list(pushes or ())
    bodies = set(fig.skeleton.joint_names)
    n_scene = len(spec.get("pushes", []))
    for i, p in enumerate(all_pushes):  # name the push where the user wrote it
        if p.body not in bodies:
            from kinematics.errors import unknown_name
            where = f"{scene.loc.file}: dynamics.pushes[{i}].body" if i < n_scene else f"--push {i - n_scene + 1}"
            raise unknown_name("body", p.body, fig.skeleton.joint_names, where)
    contacts = [{"foot": c["foot"], "start": float(c["start"]),
                 "end": float("inf") if c.get("end") is None else float(c["end"]), "stance": bool(c["stance"])}
                for c in spec.get("contacts", [])]
    fps = 1.0 / float(np.median(np.diff(times))) if len(times) > 1 else float(scene.fps)
    duration = float(times[-1] - times[0]) if len(times) > 1 else 1.0 / fps
    t0 = time.perf_counter()
    cheat = None
    try:
        if mode == "passive":
            res = simulate.passive(fm, poses[0], duration=max(duration, step * 2), pushes=all_pushes,
                                   record_every=record_every)
        else:
            res = simulate.track(fm, poses, fps=fps, root=root, controller=controller, pushes=all_pushes,
                                 contacts=contacts or None, record_every=record_every)
    except KinetoscopeError as e:
        if "pushes[" in str(e) or "contacts[" in str(e):
            raise SceneError(f"{scene.loc.file}: dynamics.{e}") from None
        raise
    wall = time.perf_counter() - t0
    if mode != "passive" and fm.free_root:
        from dynamics.reference import sample_reference
        from dynamics.wbc.cheat import cheat_report
        from dynamics.wbc.run import schedule_for
        t_ref, p_ref = sample_reference(fm, poses, fps=fps)
        cheat = cheat_report(fm, fm.to_qpos(p_ref), schedule_for(fm, t_ref, p_ref, contacts or None))
        res.cheat = cheat
    sim = _resample(np.asarray(res.times, float) - float(res.times[0]), np.asarray(res.poses, float),
                    np.asarray(times, float) - float(times[0]))
    run = SimRun(mode, sim, poses, np.asarray(times, float), res, wall, fig)
    run.root, run.controller = (root, controller) if mode != "passive" else ("free", "none")
    return run


def _resample(t_src: np.ndarray, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Linear resampling of (N, D) samples at ``t_src`` onto ``t`` (F,), all DOFs at once."""
    i = np.clip(np.searchsorted(t_src, t) - 1, 0, len(t_src) - 2) if len(t_src) > 1 else np.zeros(len(t), int)
    if len(t_src) < 2:
        return np.repeat(x[:1], len(t), axis=0)
    u = np.clip((t - t_src[i]) / np.maximum(t_src[i + 1] - t_src[i], 1e-12), 0.0, 1.0)[:, None]
    return x[i] * (1.0 - u) + x[i + 1] * u


def metrics(run: SimRun) -> dict:
    """``simulate --json``.

    Keys: ``mode``, ``root``, ``controller``, ``duration_s``, ``fell`` (pelvis below half its
    start height, or a body other than the feet and hands on the floor), ``fell_at_s``,
    ``rms_joint_error_deg`` (rotational DOFs, simulated against the keyed poses on the frame
    times), ``support_force_rms_N`` (the assisted root's support force; 0 when free),
    ``cheat_wrench_rms_N`` (the keyframed motion's hand-of-god force, :mod:`dynamics.wbc.cheat`),
    ``max_floor_penetration_m`` (deepest any body volume goes below the floor at any simulation
    step), ``max_rom_excess_deg`` (furthest any DOF goes past its range of motion at any step;
    with ``record_every`` > 1 both see the kept steps only), ``realtime_factor``;
    ``max_group_excess_deg`` and ``rom_excess_by_group_deg`` (each joint group's furthest
    excursion past its anatomical range, :func:`dynamics.groups.group_excess`).
    """
    sk = run.figure.skeleton
    res = run.result
    rot = ~np.asarray(sk.dof_is_translation, bool)
    err = run.poses[:, rot] - run.reference[:, rot]
    err = (err + np.pi) % (2 * np.pi) - np.pi
    rms = float(np.degrees(np.sqrt(np.mean(err ** 2)))) if err.size else 0.0
    steps = np.asarray(res.poses, float)  # every simulation step
    from dynamics.ground import lowest_points
    low = float(np.min(lowest_points(run.figure, steps)))
    lo, hi = np.asarray(sk.lower, float), np.asarray(sk.upper, float)
    joint_dofs = rot & (np.asarray(sk.dof_joint) != 0)  # the root's angles are unbounded (unwrapped)
    over = np.maximum(steps - hi, lo - steps)[:, joint_dofs]
    over = over[:, np.isfinite(over).all(axis=0)] if over.size else over
    rom = float(np.degrees(max(0.0, over.max()))) if over.size else 0.0
    fell_at = getattr(res, "fell_at", None)
    if run.mode == "passive" and getattr(res.fm, "free_root", False):
        from dynamics.wbc.controller import (
            fall_check,  # the same rule as the controller's
        )
        fell_at = fall_check(res.fm, res.qpos, res.in_contact, float(res.qpos[0, res.fm.pose_map.free_qadr + 2]),
                             res.times - res.times[0])[1]
    support = 0.0
    if getattr(res, "root_wrench", None) is not None:
        support = float(np.sqrt(np.mean(np.sum(res.root_wrench[:-1, :3] ** 2, axis=1))))
    cheat = getattr(res, "cheat", None)
    duration = float(run.times[-1] - run.times[0]) if len(run.times) > 1 else 0.0
    out = {"mode": run.mode, "root": getattr(run, "root", "free"), "controller": getattr(run, "controller", "pd"),
           "duration_s": duration, "fell": fell_at is not None,
           "fell_at_s": None if fell_at is None else float(fell_at), "rms_joint_error_deg": rms,
           "support_force_rms_N": support,
           "cheat_wrench_rms_N": None if cheat is None else cheat.summary()["cheat_wrench_rms_N"],
           "max_floor_penetration_m": max(0.0, -low), "max_rom_excess_deg": rom,
           "realtime_factor": float(duration / run.wall_s) if run.wall_s > 0 else float("inf")}
    from dynamics.groups import group_excess
    by_group = group_excess(sk, steps)  # the anatomical groups (dynamics.groups), every step
    out["max_group_excess_deg"] = max(by_group.values(), default=0.0)
    out["rom_excess_by_group_deg"] = by_group
    ctl = getattr(res, "controller", None)
    if ctl is not None:
        q = ctl["qp_ms"]
        out["qp_ms_median"] = float(np.median(q)) if len(q) else None
        out["qp_solver"] = ctl["solver"]
        out["max_torque_over_strength"] = float(ctl["torque_ratio"].max())
    return out
