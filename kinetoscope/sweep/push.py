"""The push-recovery sweep: the whole-body controller standing, pushed at the pelvis with one
force magnitude, from one direction, at one time; recovered, fell, or still moving at the end
(undecided), per cell.

A task carries the figure's parameters (stature, mass, build), builds the MuJoCo model once per
worker process and runs :func:`dynamics.wbc.run.track_wbc` on a standing reference with the push
(``dynamics.stepping.Push``); it stops at the fall. Directions are radians in Python (azimuth in
the floor plane: 0 pushes toward +X, the way the figure faces; pi/2 toward its left); a spec file
gives them in degrees (``direction_deg``).

>>> from kinetoscope.sweep.push import push_task                    # doctest: +SKIP
>>> push_task(900.0, 0.0, 0.1)["recovered"]
True
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from dynamics.ground import stand_on_floor
from dynamics.model import build_model
from dynamics.stepping import Push
from dynamics.wbc.run import track_wbc
from figures import human
from kinematics import validate

from .spec import Sweep

__all__ = ["push_task", "push_sweep"]


@lru_cache(maxsize=4)
def _model(height: float, mass: float, build: str):
    """(model, standing pose) of one figure, built once per worker process."""
    fig = human.build(height=height, mass=mass, build=build)
    fm = build_model(fig)
    pose = stand_on_floor(fig, fig.pose("relaxed_stand"))  # in contact from the first step
    return fm, pose


def push_task(magnitude: float, direction: float, push_time: float, *, height: float = 1.75,
              mass: float = 70.0, build: str = "average", body: str = "pelvis",
              push_duration: float = 0.1, duration: float = 1.5, settle_speed: float = 0.2) -> dict:
    """One push on the standing whole-body-controlled figure.

    Parameters
    ----------
    magnitude : float
        Force, N (>= 0), horizontal.
    direction : float
        Azimuth of the force in the floor plane, radians (0 = +X).
    push_time : float
        Start of the push, s (before ``duration``).
    height, mass, build : figure parameters (m, kg, build name)
    body : str
        Body pushed (at its centre of mass).
    push_duration : float
        Seconds the force lasts.
    duration : float
        Seconds simulated (the run stops earlier at a fall).
    settle_speed : float
        m/s: a figure still standing at the end counts as recovered only if its pelvis moves
        slower than this; else the outcome is ``"moving"`` (undecided: simulate longer).

    Returns
    -------
    dict
        ``outcome`` (``"recovered"``, ``"fell"`` or ``"moving"``), ``recovered`` (bool),
        ``fell_at_s`` (s or None), ``impulse_Ns``, ``peak_travel_m`` (the pelvis's largest
        horizontal move), ``final_speed_m_s`` (its horizontal speed at the end).
    """
    magnitude = validate.positive(magnitude, "magnitude", hi=1e5, allow_zero=True)
    direction = validate.number(direction, "direction")
    duration = validate.positive(duration, "duration", hi=60.0)
    push_time = validate.number(push_time, "push_time", lo=0.0, hi=duration)
    push_duration = validate.positive(push_duration, "push_duration", hi=duration)
    settle_speed = validate.positive(settle_speed, "settle_speed")
    fm, pose = _model(float(height), float(mass), build)
    force = (magnitude * np.cos(direction), magnitude * np.sin(direction), 0.0)
    ref = np.stack([pose, pose])
    res = track_wbc(fm, ref, times=[0.0, duration],
                    pushes=[Push(body, force=force, time=push_time, duration=push_duration)],
                    stop_on_fall=True)
    xy = res.qpos[:, fm.pose_map.free_qadr:fm.pose_map.free_qadr + 2]
    travel = np.linalg.norm(xy - xy[:1], axis=1)
    speed = float(np.linalg.norm(res.qvel[-1, :2]))
    fell = res.fell_at is not None
    outcome = "fell" if fell else "recovered" if speed < settle_speed else "moving"
    return {"outcome": outcome, "recovered": outcome == "recovered",
            "fell_at_s": float(res.fell_at) if fell else None,
            "impulse_Ns": float(magnitude * push_duration), "peak_travel_m": float(travel.max()),
            "final_speed_m_s": speed}


def push_sweep(magnitudes=(300.0, 600.0, 900.0, 1200.0, 1500.0), directions_deg=tuple(range(0, 360, 45)),
               push_times=(0.1,), seed: int = 0, **figure) -> Sweep:
    """Push recovery over magnitudes (N) x directions (degrees here, radians in the table) x
    push times (s); ``figure`` are constants of :func:`push_task` (``height``, ``mass``,
    ``build``, ``duration``, ``push_duration``, ``body``, ``settle_speed``)."""
    grid = {"magnitude": [float(m) for m in magnitudes],
            "direction": [float(np.radians(d)) for d in directions_deg],
            "push_time": [float(t) for t in push_times]}
    return Sweep(push_task, grid, constants=figure, seed=seed, name="push")
