"""Argument checks of :func:`kinematics.ik.solve` and the clip of its result into the limits.

One place for what every method shares (the start pose, the solved DOFs, iteration counts, the
seed, the damping and the tolerance), so that a bad value is refused with the argument's name
before any solver runs (a negative ``max_iterations`` used to end in an ``UnboundLocalError``, a
NaN damping in LAPACK's "SVD did not converge").
"""

from __future__ import annotations

import weakref

import numpy as np

from .. import validate
from ..errors import SolverError

__all__ = ["check_arguments", "into_limits", "MAX_ITERATIONS", "MAX_RESTARTS"]

#: Largest accepted ``max_iterations`` (per attempt); more never helps a solver that has settled.
MAX_ITERATIONS = 1_000_000
#: Largest accepted ``restarts``.
MAX_RESTARTS = 10_000


def check_arguments(skeleton, pose, dofs, max_iterations, restarts, seed, damping, options) -> None:
    """Refuse bad shared arguments of :func:`kinematics.ik.solve` (the message names the argument).

    Raises
    ------
    ShapeError, LimitError, UnknownNameError, SolverError
    """
    D = len(skeleton.dofs)
    if pose is not None:
        arr = validate.finite_array(pose, "pose")
        if arr.ndim not in (1, 2) or arr.shape[-1] != D:
            raise SolverError(f"pose: shape {arr.shape} is not ({D},) or (F, {D})")
    if dofs is not None:
        if isinstance(dofs, (str, bytes)):
            raise SolverError(f"dofs: give a list of DOF names or indices, not the string {dofs!r}")
        try:
            items = list(dofs)
        except TypeError:
            raise SolverError(f"dofs: {dofs!r} is not a list of DOF names or indices") from None
        names = _dof_names(skeleton)
        for d in items:
            if isinstance(d, (bool, np.bool_)):
                raise SolverError(f"dofs: {d!r} is not a DOF name or index")
            if isinstance(d, (int, np.integer)):
                if not 0 <= int(d) < D:
                    raise SolverError(f"dofs: index {d} out of range 0..{D - 1}")
            elif not isinstance(d, str) or d not in names:
                validate.choice(d, "dofs", skeleton.dofs, "DOF")
    if max_iterations is not None:
        validate.count(max_iterations, "max_iterations", lo=1, hi=MAX_ITERATIONS)
    validate.count(restarts, "restarts", lo=0, hi=MAX_RESTARTS)
    if seed is not None:
        validate.count(seed, "seed", lo=0)
    validate.positive(damping, "damping", allow_zero=True, hi=1e6)
    if "tolerance" in options and options["tolerance"] is not None:
        validate.positive(options["tolerance"], "tolerance", hi=1e6)
    if "mu" in options:
        validate.number(options["mu"], "mu", lo=0.0, hi=1e6)
    for key in ("cone",):
        if options.get(key) is not None:
            validate.number(options[key], key, lo=0.0, hi=np.pi)
    if options.get("cones") is not None:
        cones = options["cones"]
        if not hasattr(cones, "items"):
            raise SolverError(f"cones: {cones!r} is not a mapping joint name -> half-angle (radians)")
        for name, v in cones.items():
            validate.choice(name, "cones", skeleton.joint_names, "joint")
            validate.number(v, f"cones[{name!r}]", lo=0.0, hi=np.pi)


def into_limits(skeleton, result):
    """Clip a result's pose into the joint limits (only the solved DOFs move).

    The solvers keep DOFs inside their limits up to rounding; a value one ulp outside would then be
    refused by ``Skeleton.validate``. DOFs that were not solved keep the caller's values.
    """
    pose = np.asarray(result.pose, dtype=float)
    if result.dofs:
        idx, lo, hi = _dof_bounds(skeleton, tuple(result.dofs))
        sub = pose[..., idx]
        clipped = np.minimum(np.maximum(sub, lo), hi)
        if np.count_nonzero(clipped != sub):
            pose = pose.copy()
            pose[..., idx] = clipped
            result.pose = pose
    return result


_NAMES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_BOUNDS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _dof_names(skeleton) -> frozenset:
    """The skeleton's DOF names as a set, built once per skeleton (a solve checks its ``dofs=``
    against it on every call)."""
    try:
        got = _NAMES.get(skeleton)
        if got is None:
            got = _NAMES[skeleton] = frozenset(skeleton.dofs)
        return got
    except TypeError:  # not weak-referenceable
        return frozenset(skeleton.dofs)


def _dof_bounds(skeleton, dofs: tuple):
    """(indices, lower, upper) of named DOFs, remembered per skeleton and name list."""
    try:
        cache = _BOUNDS.setdefault(skeleton, {})
    except TypeError:
        cache = {}
    got = cache.get(dofs)
    if got is None:
        idx = np.array([skeleton.dof_index(d) for d in dofs], dtype=int)
        got = (idx, np.asarray(skeleton.lower, dtype=float)[idx], np.asarray(skeleton.upper, dtype=float)[idx])
        for a in got:
            a.setflags(write=False)
        if len(cache) > 64:
            cache.clear()
        cache[dofs] = got
    return got
