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

__all__ = ["SimRun", "simulate_poses", "metrics", "ROOT_MODES"]

ROOT_MODES = ("assisted", "free")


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


def simulate_poses(scene, times: np.ndarray, poses: np.ndarray, mode: str = "track",
                   root: str = "assisted") -> SimRun:
    """Simulate a scene's motion.

    Parameters
    ----------
    scene : kinetoscope.scene.Scene
    times : ndarray, shape (F,)
        Frame times, seconds (uniform).
    poses : ndarray, shape (F, D)
        Keyed (and IK-corrected) poses.
    mode : {"passive", "track"}
        ``passive``: a ragdoll released from the first pose; ``track``: PD servos follow the
        poses (with inverse-dynamics feed-forward).
    root : {"assisted", "free"}
        ``track`` only: the pelvis is held by a support spring ("hand of god") or free.

    Returns
    -------
    SimRun
    """
    if len(times) < 2 and mode != "passive":
        from kinematics.errors import SceneError
        raise SceneError(f"{scene.loc.file}: duration: {scene.duration:g} s at {scene.fps} fps is "
                         "one frame; tracking needs at least two (a longer duration or a higher fps)")
    model, simulate = dyn_model, dyn_simulate
    fig = scene.figure
    step = float(scene.spec["dynamics"]["timestep"])
    fm = model.build_model(fig, timestep=step)
    fps = 1.0 / float(np.median(np.diff(times))) if len(times) > 1 else float(scene.fps)
    duration = float(times[-1] - times[0]) if len(times) > 1 else 1.0 / fps
    t0 = time.perf_counter()
    if mode == "passive":
        res = simulate.passive(fm, poses[0], duration=max(duration, step * 2))
    else:
        res = simulate.track(fm, poses, fps=fps, root=root)
    wall = time.perf_counter() - t0
    sim = _resample(np.asarray(res.times, float) - float(res.times[0]), np.asarray(res.poses, float),
                    np.asarray(times, float) - float(times[0]))
    return SimRun(mode, sim, poses, np.asarray(times, float), res, wall, fig)


def _resample(t_src: np.ndarray, x: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Linear resampling of (N, D) samples at ``t_src`` onto ``t`` (F,), all DOFs at once."""
    i = np.clip(np.searchsorted(t_src, t) - 1, 0, len(t_src) - 2) if len(t_src) > 1 else np.zeros(len(t), int)
    if len(t_src) < 2:
        return np.repeat(x[:1], len(t), axis=0)
    u = np.clip((t - t_src[i]) / np.maximum(t_src[i + 1] - t_src[i], 1e-12), 0.0, 1.0)[:, None]
    return x[i] * (1.0 - u) + x[i + 1] * u


def metrics(run: SimRun) -> dict:
    """``simulate --json``: mode, duration, RMS joint error, floor penetration, fell, real-time factor.

    ``rms_joint_error_deg`` is over the rotational DOFs, simulated against the keyed poses on the
    frame times. ``max_floor_penetration_m`` is the deepest any body volume goes below the floor
    (0 if none does). ``fell`` is true when the pelvis drops below 60 % of its keyed height.
    """
    sk = run.figure.skeleton
    rot = ~np.asarray(sk.dof_is_translation, bool)
    err = run.poses[:, rot] - run.reference[:, rot]
    err = (err + np.pi) % (2 * np.pi) - np.pi
    rms = float(np.degrees(np.sqrt(np.mean(err ** 2)))) if err.size else 0.0
    try:
        from dynamics.ground import lowest_points
        low = float(np.min(lowest_points(run.figure, run.poses)))
    except ImportError:
        low = float(np.min(sk.joint_positions(run.poses)[..., 2]))
    pelvis = sk.joint_index("pelvis")
    z_sim = sk.joint_positions(run.poses)[:, pelvis, 2]
    z_ref = sk.joint_positions(run.reference)[:, pelvis, 2]
    fell = bool(np.any(z_sim < 0.6 * z_ref)) or getattr(run.result, "fell_at", None) is not None
    duration = float(run.times[-1] - run.times[0]) if len(run.times) > 1 else 0.0
    return {"mode": run.mode, "duration_s": duration, "rms_joint_error_deg": rms,
            "max_floor_penetration_m": max(0.0, -low), "fell": fell,
            "realtime_factor": float(duration / run.wall_s) if run.wall_s > 0 else float("inf")}
