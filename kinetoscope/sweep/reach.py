"""The reach-workspace sweep: who can reach this control panel? (SAMMIE's and Boeman's question)

One task = one person (body build, stature, sex, body-mass index) standing at the origin facing
+X, feet planted, balance kept (the centre of mass over the feet, so the build's mass
distribution matters), reaching with one effector for every target of one target set. Its row:
how many targets are reached, the fraction, the residuals, and which ones (a 0/1 pattern in
target order).

A person without a sex is the anthropometric volume figure (Winter's tables are the same for
both sexes); ``sex="female"`` or ``"male"`` builds the MakeHuman body of that sex (heavier: about
a second per figure).

>>> from kinetoscope.sweep.reach import reach_task
>>> row = reach_task("average", 1.75, targets=[[0.5, -0.25, 1.1]])
>>> row["reached"], row["fraction"]
(1, 1.0)
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from figures import human, reach
from figures.anthropometry import BUILDS  # re-exported: the builds a sweep may name
from kinematics import validate
from kinematics.validate import check_finite, check_shape

from .spec import Sweep

__all__ = ["reach_task", "reach_sweep", "DEFAULT_TARGETS", "BUILDS", "BMI"]


#: Default body-mass index (kg/m^2): 70 kg at 1.75 m.
BMI = 22.9

#: A control panel in front of and above a standing operator (metres, world frame: +X forward,
#: +Y left, Z up; the right hand reaches): low, middle and overhead rows, near and far.
DEFAULT_TARGETS = (
    (0.45, -0.25, 0.95), (0.60, -0.25, 1.10), (0.70, -0.20, 1.30), (0.80, -0.25, 1.00),
    (0.50, -0.10, 1.60), (0.40, -0.35, 1.85), (0.60, -0.30, 1.75), (0.90, -0.20, 1.20),
    (0.55, -0.45, 0.60), (0.85, -0.15, 0.70), (0.35, -0.20, 2.00), (0.75, -0.40, 1.50),
)


@lru_cache(maxsize=8)
def _figure(stature: float, mass: float, build: str, sex):
    # per worker process: the tasks of one person share the figure
    return human.build(height=stature, mass=mass, build=build, sex=sex)


def reach_task(build: str = "average", stature: float = 1.75, sex: str | None = None,
               bmi: float = BMI, mass: float | None = None, effector: str = "right_hand",
               targets=DEFAULT_TARGETS, tolerance: float = 0.01, balance: bool = True,
               restarts: int = 1, max_iterations: int = 80, seed: int = 0) -> dict:
    """Reach every target of a set with one person; the row of the reach-workspace sweep.

    Parameters
    ----------
    build : {"slim", "average", "muscled", "heavy"}
    stature : float
        Metres.
    sex : {"female", "male"} or None
        None: the anthropometric volume figure; else the MakeHuman body of that sex.
    bmi : float
        Body-mass index (kg/m^2) giving the mass from the stature, unless ``mass`` is given.
    mass : float, optional
        Body mass, kg.
    effector : str
        ``right_hand``, ``left_hand``, ...
    targets : array_like, shape (N, 3)
        World points, metres (the person stands at the origin facing +X).
    tolerance : float
        Distance (m) that counts as reached.
    balance : bool
        Keep the centre of mass over the feet.
    restarts, max_iterations : int
        The IK's random restarts for a target not reached, and iterations per solve.
    seed : int
        Seed of the IK's random restarts.

    Returns
    -------
    dict
        ``mass_kg``, ``targets``, ``reached`` (count), ``fraction``, ``mean_residual_m``,
        ``worst_residual_m``, ``pattern`` (``"1"``/``"0"`` per target, in order).
    """
    stature = validate.positive(stature, "stature", hi=3.0)
    bmi = validate.positive(bmi, "bmi", hi=100.0)
    mass = stature * stature * bmi if mass is None else validate.positive(mass, "mass", hi=500.0)
    tolerance = validate.positive(tolerance, "tolerance")
    pts = check_shape(check_finite(np.asarray(targets, dtype=float).reshape(-1, 3), "targets"),
                      (3,), "targets")
    fig = _figure(float(stature), float(mass), build, sex)
    res = reach.reach(fig, effector, pts, keep_feet=True, balance=bool(balance), tolerance=None,
                      restarts=validate.count(restarts, "restarts", lo=0, hi=100),
                      max_iterations=validate.count(max_iterations, "max_iterations", lo=1, hi=10000),
                      seed=int(seed))
    resid = np.asarray(res.residuals[effector], dtype=float).reshape(-1)
    ok = resid <= tolerance
    for k, v in res.residuals.items():  # the feet stayed where they stand (as workspace_map)
        if k.startswith("pin:") and not k.endswith(".rotation"):
            ok &= np.asarray(v, dtype=float).reshape(-1) <= 1e-4
    return {"mass_kg": float(mass), "targets": int(len(pts)), "reached": int(ok.sum()),
            "fraction": float(ok.mean()), "mean_residual_m": float(resid.mean()),
            "worst_residual_m": float(resid.max()), "pattern": "".join("1" if o else "0" for o in ok)}


def reach_sweep(builds=BUILDS, statures=(1.60, 1.75, 1.90), sexes=(None,), targets=DEFAULT_TARGETS,
                seed: int = 0, **options) -> Sweep:
    """The reach-workspace sweep over builds x statures x sexes for one target set.

    ``options`` are further constants of :func:`reach_task` (``effector``, ``bmi``,
    ``tolerance``, ``balance``, ``restarts``, ``max_iterations``).
    """
    grid = {"build": list(builds), "stature": [float(s) for s in statures]}
    if list(sexes) != [None]:
        grid["sex"] = list(sexes)
    consts = {"targets": np.asarray(targets, dtype=float).tolist(), **options}
    return Sweep(reach_task, grid, constants=consts, seed=seed, name="reach")
