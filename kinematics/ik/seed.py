"""Analytic starts for the Jacobian solvers: each limb's two-bone solution before iterating.

A Jacobian solver started at the rest pose spends most of its iterations swinging a limb
through a large rotation, a few tenths of a radian per step, because the linearisation holds
only that far (measured on the human's right arm, 200 random targets: 7 iterations median,
12 mean). The law-of-cosines solution of :func:`.analytic.two_bone` puts a limb's effector on
its target in one closed-form step, so the solver starts where it would otherwise arrive and
only polishes: the remaining DOFs (clavicle, wrist, spine, pelvis), the limits, the other tasks.

A limb qualifies for a goal :class:`~.tasks.Position` task (or the position part of a
:class:`~.tasks.Frame`: the iterations then turn the wrist) when the task's joint has a parent
(the middle joint, with a hinge DOF) and a grandparent (the root, with exactly three rotation
DOFs, no translations) whose DOFs are all being solved, and when no pin or other goal task sits
on the root's subtree (the analytic step would move it). Limbs whose subtrees overlap keep the
first. The start is the given pose with only those roots' and hinges' DOFs changed, clamped to
the limits; ``solve(..., start="pose")`` skips it.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import SolverError
from .analytic import limb_constants, two_bone_core, two_bone_many

__all__ = ["analytic_start", "analytic_start_many", "limb_tasks"]


def _subtree(parents, r: int) -> set[int]:
    """Joint ``r`` and every joint below it."""
    out = {r}
    for j in range(r + 1, len(parents)):  # joints are in topological order
        if int(parents[j]) in out:
            out.add(j)
    return out


def limb_tasks(skeleton, tasks, model, batched: bool = False) -> list[tuple]:
    """The tasks that get an analytic start, with their limbs.

    Parameters
    ----------
    batched : bool
        The solve has many targets (tasks with (F, 3) targets qualify too).

    Returns
    -------
    list of (task, limb constants (:func:`.analytic.limb_constants`), effector joint index)
    """
    key = (batched,) + tuple((t.kind, tuple(getattr(t, "joints", ())), bool(t.goal), t.level) for t in tasks)
    cache = model.__dict__.setdefault("_limb_tasks", {})
    plan = cache.get(key)
    if plan is None:
        plan = cache[key] = _limb_plan(skeleton, tasks, model, batched)
    return [(tasks[i], limb, ej) for i, limb, ej in plan]


def _limb_plan(skeleton, tasks, model, batched=False) -> list[tuple]:
    parents = skeleton.parents
    active = {int(d) for d in model.active}
    trans = np.asarray(skeleton.dof_is_translation)
    dof_joint = np.asarray(skeleton.dof_joint)
    plan: list = []
    taken: set[int] = set()
    for i, t in enumerate(tasks):
        if t.kind not in ("position", "frame") or not t.goal or (t.batch != 1 and not batched):
            continue
        ej = int(t.joint if t.kind == "position" else t.pos.joint)
        m = int(parents[ej])
        r = int(parents[m]) if m >= 0 else -1
        if r < 0:
            continue
        if np.any(trans[dof_joint == r]):
            continue
        try:
            limb = limb_constants(skeleton, r, m)
        except SolverError:  # not a ball-and-hinge pair
            continue
        if not set(limb["root_dofs"]) | {limb["h"]} <= active:
            continue
        sub = _subtree(parents, r)
        if sub & taken:
            continue
        # another task on the subtree (a pin, a second effector) would be moved by the step
        others = [u for k, u in enumerate(tasks) if k != i and u.kind != "posture"]
        if any({int(j) for j in getattr(u, "joints", ())} & sub for u in others):
            continue
        try:  # the frames the step reads must be in the compiled model
            for j in (int(parents[r]), r, ej):
                if j >= 0:
                    model.ext(j)
        except SolverError:
            continue
        taken |= sub
        plan.append((i, limb, ej))
    return plan


def _limb_frames(skeleton, model, limbs, q):
    """The full pose (D,) of solved values ``q`` (k,) and the world transforms (J, 4, 4) the
    two-bone step reads (each limb root's parent, the root, the effector's joint; the others
    stay zero), from one :meth:`KinematicModel.fk_one`."""
    WR, WP, _, _ = model.fk_one(q)
    return model.pose_from_q(q[None])[0], _frames_from(skeleton, model, limbs, WR, WP)


def _frames_from(skeleton, model, limbs, WR, WP):
    """The world transforms (J, 4, 4) the two-bone step reads (each limb root's parent, the
    root, the effector's joint; the others zero) from the model's rotations ``WR`` and
    positions ``WP`` of one :meth:`KinematicModel.fk_one`."""
    W = np.zeros((len(skeleton.joints), 4, 4))
    for _, limb, ej in limbs:
        for j in (int(skeleton.parents[limb["r"]]), limb["r"], ej):
            if j >= 0:
                e = model.ext(j)
                W[j, :3, :3], W[j, :3, 3] = WR[e], WP[e]
    return W


def _packed(skeleton, model, limb, ej):
    """The limb packed for the compiled two-bone step (``(LI, LF)``, see
    :mod:`kinematics.kernels._ik`), once per compiled model; None where the kernel does not
    apply (root axes not along coordinate axes, open root limits, a hinge joint whose parent is
    not the root): the Python core then solves it."""
    cache = model.__dict__.setdefault("_limb_packed", {})
    key = (limb["r"], limb["m"], limb["h"], int(ej))
    if key in cache:
        return cache[key]
    got = None
    codes, lower, upper = limb["codes"], limb["lower"], limb["upper"]
    pr, rest_r, off_r, before_r = limb["root_frame"]
    pm, rest_m, off_m, before_m = limb["hinge_frame"]
    h = limb["h"]
    if (codes is not None and pm == limb["r"] and bool(np.all(np.isfinite(lower)))
            and bool(np.all(np.isfinite(upper)))):
        LI = [model.ext(pr) if pr >= 0 else -1, model.ext(limb["r"]), model.ext(int(ej)), h,
              *limb["root_dofs"], *(c[0] for c in codes), len(before_r), len(before_m)]
        LF = [v for row in rest_r for v in row] + list(off_r) + [v for row in rest_m for v in row] + list(off_m)
        LF += [float(v) for v in limb["hinge_axis"]] + [float(skeleton.lower[h]), float(skeleton.upper[h])]
        LF += [float(v) for v in lower] + [float(v) for v in upper] + [float(c[1]) for c in codes]
        for d, a, is_t in tuple(before_r) + tuple(before_m):
            LI += [int(d), int(is_t)]
            LF += list(a)
        got = (np.array(LI, dtype=np.int64), np.array(LF, dtype=float))
    cache[key] = got
    return got


_KERNELS: list = []


def _kernels():
    """The compiled two-bone step, loaded on first use (``import kinematics`` stays light)."""
    if not _KERNELS:
        from ..kernels import ik_module

        _KERNELS.append(ik_module())
    return _KERNELS[0]


def analytic_start(skeleton, tasks, model, q0: np.ndarray):
    """The start of a single-target solve with each qualifying limb solved analytically.

    Parameters
    ----------
    skeleton : Skeleton
    tasks : list of Task
        Bound tasks of the solve.
    model : KinematicModel
        The compiled model (one base pose).
    q0 : ndarray, shape (k,)
        The given start of the solved DOFs (inside the limits).

    Returns
    -------
    q : ndarray, shape (k,)
        The start to iterate from (``q0`` itself when no limb moved).
    seeded : int
        How many limbs were placed analytically (0: none qualified or all already reached).

    Notes
    -----
    Each limb is placed by the compiled step (:func:`kinematics.kernels._ik.two_bone_seed`,
    a few microseconds against 70-360 for the scalar Python core) where it applies, by
    :func:`.analytic.two_bone_core` otherwise; the two agree to round-off.
    """
    limbs = limb_tasks(skeleton, tasks, model)
    if not limbs:
        return q0, 0
    WR, WP, _, _ = model.fk_one(q0)
    pose = model.base[0].copy()
    pose[model.active] = q0
    q = None
    W = None
    seeded = 0
    for t, limb, ej in limbs:
        pos = t if t.kind == "position" else t.pos  # a frame: its position part (the polish turns the wrist)
        point = np.asarray(pos.point, dtype=float)
        target = np.asarray(pos.target, dtype=float).reshape(3)
        packed = _packed(skeleton, model, limb, ej) if isinstance(WR, np.ndarray) else None
        if packed is not None:
            out = np.empty(4)
            status = _kernels().two_bone_seed(WR, WP, pose, packed[0], packed[1], point, target,
                                              float(pos.tolerance), out)
            if status == 2:  # THERE: already on the target, keep the given pose
                continue
            if status == 1:  # DONE
                if not math.isfinite(out.sum()):
                    continue
                cols = _columns(model, limb)
                if q is None:
                    q = q0.copy()
                q[cols] = out
                seeded += 1
                continue
        # the Python core: the cases the kernel leaves to it (degenerate frames, gimbal lock)
        if W is None:
            W = _frames_from(skeleton, model, limbs, WR, WP)
        x = W[ej, :3, :3] @ point + W[ej, :3, 3]
        if float(np.linalg.norm(target - x)) <= pos.tolerance:
            continue
        trial = pose.copy()
        try:
            two_bone_core(skeleton, limb, trial, W, ej, point, target)
        except SolverError:  # a target on the root's centre, a degenerate limb: iterate instead
            continue
        if not np.all(np.isfinite(trial)):
            continue
        cols = _columns(model, limb)
        if q is None:
            q = q0.copy()
        q[cols] = trial[[limb["h"], *limb["root_dofs"]]]
        seeded += 1
    if not seeded or q is None:
        return q0, 0
    return np.minimum(np.maximum(q, model.lower), model.upper), seeded


def _columns(model, limb) -> np.ndarray:
    """Columns of q (k,) holding the hinge's and the root's three DOFs, once per model."""
    cache = model.__dict__.setdefault("_limb_columns", {})
    key = (limb["h"], *limb["root_dofs"])
    cols = cache.get(key)
    if cols is None:
        col = {int(d): c for c, d in enumerate(model.active)}
        cols = cache[key] = np.array([col[d] for d in key], dtype=np.intp)
    return cols


def analytic_start_many(skeleton, tasks, model, q0: np.ndarray):
    """:func:`analytic_start` for a batched solve: F targets from one shared start pose.

    The two-bone step is vectorised over the targets (:func:`.analytic.two_bone_many`);
    targets where it does not apply (a degenerate frame, gimbal lock) are placed one at a time,
    and targets already within tolerance keep the start.

    Parameters
    ----------
    q0 : ndarray, shape (F, k)
        The start of every target (the same row F times: a batched base pose, or different
        starts per target, return ``q0`` unchanged).

    Returns
    -------
    q : ndarray, shape (F, k)
    seeded : int
        How many targets got an analytic start.
    """
    F = q0.shape[0]
    if model.base.shape[0] != 1 or not np.all(q0 == q0[:1]):
        return q0, 0
    limbs = limb_tasks(skeleton, tasks, model, batched=True)
    if not limbs:
        return q0, 0
    pose, W = _limb_frames(skeleton, model, limbs, q0[0])
    col = {int(d): c for c, d in enumerate(model.active)}
    Q = q0.copy()
    seeded = np.zeros(F, dtype=bool)
    for t, limb, ej in limbs:
        pos = t if t.kind == "position" else t.pos
        targets = np.broadcast_to(np.asarray(pos.target, dtype=float).reshape(-1, 3), (F, 3))
        point = np.asarray(pos.point, dtype=float)
        x = W[ej, :3, :3] @ point + W[ej, :3, 3]
        todo = np.linalg.norm(targets - x, axis=1) > pos.tolerance
        if not todo.any():
            continue
        rows = np.flatnonzero(todo)
        theta, root, ok = two_bone_many(skeleton, limb, pose, W, ej, point, targets[rows])
        cols = [col[d] for d in limb["root_dofs"]]
        h = col[limb["h"]]
        good = rows[ok]
        Q[good, h] = theta[ok]
        Q[np.ix_(good, cols)] = root[ok]
        seeded[good] = True
        for f in rows[~ok]:  # one at a time where the vectorised step does not apply
            trial = pose.copy()
            try:
                two_bone_core(skeleton, limb, trial, W, ej, point, targets[f])
            except SolverError:
                continue
            if np.all(np.isfinite(trial)):
                Q[f, h] = trial[limb["h"]]
                Q[f, cols] = trial[limb["root_dofs"]]
                seeded[f] = True
    Q = np.minimum(np.maximum(Q, model.lower), model.upper)
    return Q, int(seeded.sum())
