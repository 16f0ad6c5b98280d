"""Binding tasks to a skeleton: the solved DOFs, the start pose and the compiled model.

Shared by every solver (:func:`kinematics.ik.solve`'s Jacobian loop, CCD, tracking), so that none
of them reaches into another's module for it.
"""

from __future__ import annotations

import weakref

import numpy as np

from ..errors import SolverError, unknown_name
from ..validate import check_finite
from .model import KinematicModel
from .tasks import Task

__all__ = ["prepare"]


def _resolve_dofs(skeleton, dofs, joints) -> np.ndarray:
    if dofs is None:
        parents = np.asarray(skeleton.parents)
        anc = set()
        for j in joints:
            j = int(j)
            while j >= 0 and j not in anc:
                anc.add(j)
                j = int(parents[j])
        dj = np.asarray(skeleton.dof_joint)
        return np.array([d for d in range(len(skeleton.dofs)) if int(dj[d]) in anc], dtype=int)
    try:
        key = tuple(dofs)
        hash(key)
    except TypeError:
        key = None
    cache = _dof_lists(skeleton)
    if key is not None and key in cache:
        return cache[key]
    index = _dof_index(skeleton)
    out = []
    for d in dofs:
        if isinstance(d, (int, np.integer)):
            if not 0 <= int(d) < len(skeleton.dofs):
                raise SolverError(f"dofs: index {d} out of range 0..{len(skeleton.dofs) - 1}")
            out.append(int(d))
        else:
            i = index.get(d)
            if i is None:
                raise unknown_name("DOF", d, skeleton.dofs, where="dofs")
            out.append(i)
    arr = np.array(out, dtype=int)
    arr.setflags(write=False)  # shared by every solve that names the same DOFs
    if key is not None:
        if len(cache) > 64:
            cache.clear()
        cache[key] = arr
    return arr


_DOF_LISTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _dof_lists(skeleton) -> dict:
    """Resolved ``dofs=`` name lists, remembered per skeleton (a reach resolves the same list
    every call)."""
    try:
        return _DOF_LISTS.setdefault(skeleton, {})
    except TypeError:
        return {}


_DOF_INDEX: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _dof_index(skeleton) -> dict:
    """DOF name -> index, built once per skeleton."""
    try:
        idx = _DOF_INDEX.get(skeleton)
        if idx is None:
            idx = _DOF_INDEX[skeleton] = {n: i for i, n in enumerate(skeleton.dofs)}
        return idx
    except TypeError:  # not weak-referenceable
        return {n: i for i, n in enumerate(skeleton.dofs)}


def prepare(skeleton, tasks, pose=None, dofs=None, extra_joints=()):
    """Validate and bind tasks, pick the solved DOFs, compile the model.

    Returns
    -------
    tasks : list of Task
    pose0 : ndarray, shape (Fb, D)
    F : int
        Number of independent targets.
    model : KinematicModel
    """
    if isinstance(tasks, Task):
        tasks = [tasks]
    tasks = list(tasks)
    if not tasks:
        raise SolverError("solve: no tasks given; pass Position/Orientation/Aim/Pin/... tasks")
    for i, t in enumerate(tasks):
        if not isinstance(t, Task):
            raise SolverError(f"tasks[{i}]: {t!r} is not a kinematics.ik task")
    D = len(skeleton.dofs)
    if pose is None:  # the skeleton's defaults are finite by construction
        pose0 = np.asarray(skeleton.defaults, dtype=float)
    else:
        pose0 = check_finite(pose, "pose")
    if pose0.shape[-1:] != (D,) or pose0.ndim > 2:
        raise SolverError(f"pose: shape {pose0.shape} is not ({D},) or (F, {D})")
    pose0 = np.atleast_2d(pose0)
    for t in tasks:
        t.bind(skeleton, pose0)
    names = [t.name for t in tasks]
    seen = {}
    for t in tasks:  # unique residual keys
        n = t.name
        if names.count(n) > 1:
            seen[n] = seen.get(n, 0) + 1
            t.name = f"{n}#{seen[n]}"
    batches = {t.batch for t in tasks} | {pose0.shape[0]}
    if 0 in batches:  # an empty batch (target (0, 3), pose (0, D)) has nothing to solve
        what = "pose" if pose0.shape[0] == 0 else f"tasks[{[t.batch for t in tasks].index(0)}]"
        raise SolverError(f"solve: {what} has no targets (a batch of 0); give at least one")
    batches.discard(1)
    if len(batches) > 1:
        raise SolverError(f"solve: targets and pose disagree on the number of targets: {sorted(batches)}")
    F = batches.pop() if batches else 1
    joints = sorted({j for t in tasks for j in t.joints} | {int(j) for j in extra_joints})
    active = _resolve_dofs(skeleton, dofs, joints)
    if active.size == 0:
        raise SolverError("solve: no DOF moves any task's joint; pass dofs=")
    model = _model(skeleton, joints, active, pose0)
    return tasks, pose0, F, model


_MODELS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _model(skeleton, joints, active, pose0) -> KinematicModel:
    """A compiled model, reused across solves with the same joints and DOFs (set-up is the
    expensive part of a small solve)."""
    try:
        cache = _MODELS.setdefault(skeleton, {})
    except TypeError:  # not weak-referenceable: no cache
        return KinematicModel(skeleton, joints, active, pose0)
    key = (tuple(joints), np.asarray(active, dtype=np.int64).tobytes())
    model = cache.get(key)
    if model is None:
        if len(cache) > 32:
            cache.clear()
        model = cache[key] = KinematicModel(skeleton, joints, active, pose0)
    else:
        model.set_base(pose0)
    return model
