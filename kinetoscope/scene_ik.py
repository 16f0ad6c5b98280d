"""IK over time for scenes, and the single reach of ``kinetoscope reach``, on :mod:`kinematics.ik`.

A scene's IK tasks (``reach``, ``look_at``, ``pin``) each have a time window and a ``blend``. At a
frame, a task's weight ``w`` ramps 0 -> 1 over ``blend`` seconds after ``start`` and back to 0
before ``end`` (smoothstep). Rather than blending solved poses (which mixes incompatible joint
configurations), the *targets* are blended: a reach target moves from where the keyed pose puts
the hand to the task's target as ``w`` grows, and a look-at point from straight ahead of the
head to the target.

Frames are solved in time order with :func:`kinematics.ik.solve`, each warm-started from the
previous frame's IK correction (tracking IK: consecutive frames stay in the same joint
configuration, and each solve takes a few iterations). Pinned feet (held where the keyed pose
puts them) and reaches share the first priority level; a small posture term toward the keyed
pose (so the body does not wander in the reach's null space) is the second. A frame whose solve
leaves a pin or reach more than 2 cm off is retried from the keyed pose and without the posture
term, and otherwise keeps the previous frame's correction.

A look-at is not an IK task: it is applied first, by :func:`figures.gaze.look_at`, which shares
the turn over the eyes, head, neck and upper spine with soft limits (a smooth function of the
target and the task's weight, so no hitch between frames); the body's pins and reaches are then
solved without the chain's twists and flexions, so they keep the gaze's angles while the feet
and the hand still reach. The face rig's eyes (``face.gaze``) take the rest of the turn exactly.
"""

from __future__ import annotations

import numpy as np

from figures import gaze
from figures import reach as reach_mod
from kinematics import ik as _ik_package
from kinematics.errors import KinetoscopeError, SolverError, unknown_name
from kinematics.ik import JACOBIAN_METHODS

__all__ = ["apply_ik", "reach", "methods", "task_weights", "obstacles_of", "ReachReport",
           "FOOT_EFFECTORS"]

FOOT_EFFECTORS = ("left_foot", "right_foot")
_AHEAD = 1.0  # metres: the neutral look-at point is this far in front of the head
_ACCEPT_M = 0.02  # metres: a frame's solve is accepted if every body task is this close


def methods() -> tuple[str, ...]:
    """IK method names accepted by ``--method`` and ``ik[].method``."""
    return tuple(_ik_package.METHODS)


def task_weights(times: np.ndarray, start: float, end: float, blend: float) -> np.ndarray:
    """Smoothstep ramp 0 -> 1 -> 0 over a task window, shape (F,)."""
    t = np.asarray(times, float)
    if blend <= 0:
        return ((t >= start) & (t <= end)).astype(float)
    up = np.clip((t - start) / blend, 0.0, 1.0)
    down = np.clip((end - t) / blend, 0.0, 1.0) if np.isfinite(end) else np.ones_like(t)
    u = np.minimum(up, down)
    return u * u * (3.0 - 2.0 * u)


def _head_ahead(figure, poses: np.ndarray) -> np.ndarray:
    """Point ``_AHEAD`` metres along the head's +X for each pose, shape (F, 3)."""
    sk = figure.skeleton
    w = sk.fk(poses)[:, sk.joint_index("head")]
    return w[:, :3, 3] + _AHEAD * w[:, :3, 0]


def apply_ik(scene, times: np.ndarray, poses: np.ndarray) -> tuple[np.ndarray, dict]:
    """Solve the scene's IK tasks on keyed poses (see the module docstring).

    Parameters
    ----------
    scene : kinetoscope.scene.Scene
    times : ndarray, shape (F,)
    poses : ndarray, shape (F, D)
        Keyed poses (radians / metres).

    Returns
    -------
    poses : ndarray, shape (F, D)
    report : dict
        ``targets`` (F, T, 3) the blended targets (pins: the held point), ``active`` (F, T),
        ``residual_m`` (F, T) (NaN where a task is inactive).
    """
    ik = _ik_package
    fig = scene.figure
    sk = fig.skeleton
    from .scene_grasp import (
        grasp_tasks,  # hands.grasp / hands.carry as tasks (issue 16)
    )
    tasks = list(scene.spec["ik"]) + grasp_tasks(scene, times, poses)
    n, T = len(times), len(tasks)
    poses, frozen, look_left = _look(scene, tasks, times, poses)
    world = sk.fk(poses)
    weights = np.zeros((n, T))
    targets = np.zeros((n, T, 3))
    for i, task in enumerate(tasks):
        end = np.inf if task["end"] is None else task["end"]  # no end: held to the last frame
        weights[:, i] = task_weights(times, task["start"], end, task["blend"])
        if task["task"] == "grasp":  # planned path and weights (kinetoscope.scene_grasp)
            weights[:, i], targets[:, i] = task["weights"], task["positions"]
            continue
        if task["task"] == "pin":
            site = fig.effectors[task["effector"]]
            targets[:, i] = sk.site_positions(poses, [site])[:, 0]
            weights[:, i] = (weights[:, i] > 0).astype(float)  # a pin is all or nothing
            continue
        goal = scene.point_path(task["target"], times, world, poses) + np.asarray(task["offset"])
        if task["task"] == "reach":
            start = sk.site_positions(poses, [fig.effectors[task["effector"]]])[:, 0]
        else:
            start = _head_ahead(fig, poses)
        targets[:, i] = start + weights[:, i, None] * (goal - start)
    active = weights > 0
    collision = _collision(ik, fig, obstacles_of(scene), poses[0])
    out, residual = _track(ik, fig, tasks, targets, active, poses, collision, frozen)
    for task in tasks:  # the fingers follow their grasp plan (they move no other task's point)
        if task["task"] == "grasp":
            out[:, task["finger_index"]] = task["finger_values"]
    if look_left and any(t["task"] in ("reach", "grasp") for t in tasks):
        out = _gaze_with_contacts(scene, tasks, out, look_left, targets, active, residual, collision)
    for i, (res, _goal, _w) in look_left.items():
        left = np.hypot(res.eye_yaw, res.eye_pitch)
        residual[active[:, i], i] = left[active[:, i]]
    return out, {"targets": targets, "active": active, "residual_m": residual}


def _look(scene, tasks, times, keyed):
    """The look-at tasks, first: the turn shared over the eyes, head, neck and upper spine
    (:func:`figures.gaze.look_at`), blended in by the task's weight (a smooth function of time,
    so no hitch). The body's pins and reaches are solved afterwards without the chain's twists
    and flexions (``frozen``), so they keep the gaze's angles and the hand and feet still reach.

    Returns the poses (F, D), the frozen DOF names, and per look-at task (its index) the
    :class:`figures.gaze.GazeResult`, the target path (F, 3) and the weights (F,)."""
    out, frozen, left = keyed, [], {}
    world = None
    for i, task in enumerate(tasks):
        if task["task"] != "look_at":
            continue
        end = np.inf if task["end"] is None else task["end"]
        w = task_weights(times, task["start"], end, task["blend"]) * min(float(task["weight"]), 1.0)
        if world is None:
            world = scene.figure.skeleton.fk(keyed)
        goal = scene.point_path(task["target"], times, world, keyed) + np.asarray(task["offset"])
        res = gaze.look_at(scene.figure, out, goal, w)
        out = res.pose
        left[i] = (res, goal, w)
        if not frozen:
            twist, flex = gaze.gaze_dofs(scene.figure)
            frozen = twist + flex
    return out, frozen, left


def _method(tasks, which) -> str:
    named = [tasks[i]["method"] for i in which if tasks[i]["method"]]
    return named[0] if named else "dls"


def _gaze_with_contacts(scene, tasks, out, looks, targets, active, residual, collision):
    """The second look-at pass, after the body's IK (which leaned and turned the trunk under the
    head): the whole gaze chain (head, neck, upper spine) turns again from the first pass's
    angles, by what the lean changed, measured in the first pass's base frame, so the turn is shared with the spine's range left
    (no head or neck on its limit while a vertebra has room); then the hands' tasks (reaches and
    grasps, whose shoulders the spine moved) are solved again over the arms alone (clavicle to
    wrist), so every hand contact holds. The feet are not moved by either (their pins hold).

    ``residual`` (F, T) is updated for the hand tasks; returns the poses (F, D)."""
    fig = scene.figure
    sk = fig.skeleton
    base = sk.joint_names[int(sk.parents[sk.joint_index(gaze.GAZE_CHAIN[-1])])]  # the first pass's
    for i, (_res, goal, w) in looks.items():
        again = gaze.look_at(fig, out, goal, w, base=base)
        out = again.pose
        looks[i] = (again, goal, w)
    hands = [i for i, t in enumerate(tasks) if t["task"] in ("reach", "grasp")]
    arms = set(_arm_dofs(fig, [tasks[i]["effector"] for i in hands]))
    still = tuple(d for d in sk.dofs if d not in arms)
    solved, res = _track(_ik_package, fig, [tasks[i] for i in hands], targets[:, hands],
                         active[:, hands], out, collision, still)
    residual[:, hands] = res
    return solved


def _arm_dofs(fig, effectors) -> list[str]:
    """The DOFs between each effector and the spine (the joints on the effector's way to the
    root that are not on the head's), fingers left out: for a hand, clavicle to wrist."""
    from figures.hand_tree import finger_dofs
    sk = fig.skeleton

    def path(j):
        out = []
        while j >= 0:
            out.append(j)
            j = int(sk.parents[j])
        return out

    spine = set(path(sk.joint_index("head")))
    names = set()
    for e in effectors:
        names |= {sk.joint_names[j] for j in path(sk.joint_index(sk.sites[fig.effectors[e]].joint))
                  if j not in spine}
    fingers = set(finger_dofs(sk))
    return [d for d in sk.dofs if d.split(".", 1)[0] in names and d not in fingers]


def _track(ik, fig, tasks, targets, active, poses, collision=None, frozen=()):
    """Solve the active frames in time order, each warm-started from the previous solution.

    The IK correction of the previous frame (solved - keyed) is carried over to the next frame's
    start pose, so consecutive frames land in the same joint configuration (no flips between
    solutions) and each solve needs only a few iterations. The ``frozen`` DOFs (the look-at's
    chain, turned before) do not move.
    """
    sk = fig.skeleton
    n, T = active.shape
    out = poses.copy()
    residual = np.full((n, T), np.nan)
    body = [i for i, t in enumerate(tasks) if t["task"] != "look_at"]
    delta = np.zeros(sk.n_dofs)
    prev_active = False
    for f in range(n):
        which = [i for i in body if active[f, i]]
        solves_body = any(tasks[i]["task"] != "pin" for i in which) or (
            which and _pins_off(fig, tasks, which, targets[f], out[f]))
        if which and solves_body:
            starts = [poses[f] + delta, poses[f]] if prev_active else [poses[f]]
            specs = [dict(tasks[i], orientation=tasks[i]["orientations"][f]) if tasks[i]["task"] == "grasp"
                     else tasks[i] for i in which]
            best = _solve_body(ik, fig, specs, targets[f][None, which],
                               poses[f], starts, _method(tasks, which), collision, ik_start="pose",
                               frozen=frozen)
            if best is not None:
                out[f], err, _ = best
                delta = out[f] - poses[f]
                residual[f, which] = err
            elif prev_active:
                out[f] = poses[f] + delta
            prev_active = True
        else:
            prev_active = False
    return out, residual


def _pins_off(fig, tasks, which, targets, pose) -> bool:
    """Whether any pin in ``which`` is violated by more than 0.1 mm (a solve is needed)."""
    sk = fig.skeleton
    for i in which:
        site = fig.effectors[tasks[i]["effector"]]
        if np.linalg.norm(sk.site_positions(pose, [site])[0] - targets[i]) > 1e-4:
            return True
    return False


def _head_site(fig) -> str:
    site = fig.effectors.get("head", "head_centre")
    return site if site in fig.skeleton.site_names else "face_mount"


def _build_tasks(ik, fig, specs, targets, start_pose, posture: bool = True):
    """Tasks for one solve: pins and reaches on level 0, a light posture term on level 1."""
    built = []
    for spec, tgt in zip(specs, np.moveaxis(targets, 1, 0)):
        tgt = tgt[0] if len(tgt) == 1 else tgt  # one frame: an unbatched target
        kind = spec["task"]
        if kind == "pin":
            built.append(ik.Pin(site=fig.effectors[spec["effector"]], level=0,
                                name=f"pin:{spec['effector']}"))
        elif kind == "grasp":  # the wrist frame of a planned grasp (kinetoscope.scene_grasp)
            built.append(ik.Frame(tgt, spec["orientation"], site=fig.effectors[spec["effector"]], level=0,
                                  weight=spec["weight"], tolerance=1e-4, rotation_tolerance=2e-3,
                                  name=f"grasp:{spec['effector']}"))
        elif kind == "reach":
            built.append(ik.Position(tgt, site=fig.effectors[spec["effector"]], level=0,
                                     weight=spec["weight"], tolerance=1e-3,
                                     name=f"reach:{spec['effector']}"))
        else:
            built.append(ik.Aim(tgt, site=_head_site(fig), level=0, weight=spec["weight"],
                                tolerance=np.radians(1.0), name="look_at"))
    if posture:
        built.append(ik.Posture(np.asarray(start_pose, float), weight=0.05, level=1))
    return built


def obstacles_of(scene) -> list:
    """IK obstacles for the scene's props with ``avoid: true``.

    Boxes are exact (``kinematics.ik.Box`` with the prop's rotation), spheres exact, cylinders
    a vertical capsule of the cylinder's radius between its end-cap centres (it bulges by the
    radius past the caps), mesh props their axis-aligned bounding box.
    """
    ik = _ik_package
    out = []
    for spec in scene.spec["props"]:
        if not spec["avoid"]:
            continue
        prop = scene.props[spec["name"] or spec["type"]]
        lo, hi = prop.vertices.min(axis=0), prop.vertices.max(axis=0)
        centre = 0.5 * (lo + hi)
        if spec["type"] == "box":
            from scipy.spatial.transform import Rotation
            rot = Rotation.from_euler("XYZ", spec["rotation"], degrees=True).as_matrix()
            half = 0.5 * np.asarray(spec["size"], float)
            c = np.asarray(spec["position"], float) + rot @ np.array([0.0, 0.0, half[2]])
            out.append(ik.Box(c, half, rot))
        elif spec["type"] == "sphere":
            out.append(ik.Sphere(np.asarray(spec["position"], float), float(spec["radius"])))
        elif spec["type"] == "cylinder":
            out.append(ik.CapsuleObstacle(np.array([centre[0], centre[1], lo[2]]),
                                          np.array([centre[0], centre[1], hi[2]]), float(spec["radius"])))
        else:
            out.append(ik.Box(centre, 0.5 * (hi - lo)))
    return out


def _collision(ik, fig, obstacles, pose):
    if not obstacles:
        return None
    return ik.CollisionModel(fig.skeleton, reach_mod.body_capsules(fig), obstacles,
                             self_collision=False, start_pose=pose)


def _reach_dofs(fig, specs) -> list[str] | None:
    """DOFs a body solve may move: with a pinned foot every DOF (the pelvis and legs help);
    otherwise only the reaching chains and the spine, so the lower body stays as keyed
    (``figures.reach.reach_dofs``). None means every DOF."""
    if any(s["task"] == "pin" for s in specs):
        from figures.hand_tree import has_hands
        return _moving_body_dofs(fig, specs) if has_hands(fig) else None
    effectors = [s["effector"] for s in specs if s["task"] in ("reach", "grasp")]
    try:
        # a foot is moved by its leg alone; hands and the head get the spine's help
        spine = not all(e in FOOT_EFFECTORS for e in effectors)
        return reach_mod.reach_dofs(fig, effectors, keep_feet=False, spine=spine)
    except KinetoscopeError:
        return None  # an effector without a chain of its own (head, pelvis): everything moves


def _moving_body_dofs(fig, specs) -> list[str]:
    """The DOFs on the tasks' effectors' joints and their ancestors, fingers left out (the
    fingers follow their grasp plan; they move no body task)."""
    from figures.hand_tree import finger_dofs
    sk = fig.skeleton
    moved = set()
    for s in specs:
        j = sk.joint_index(sk.sites[fig.effectors[s["effector"]]].joint)
        while j >= 0 and j not in moved:
            moved.add(j)
            j = int(sk.parents[j])
    fingers = set(finger_dofs(sk))
    names = {sk.joint_names[j] for j in moved}
    return [d for d in sk.dofs if d.split(".", 1)[0] in names and d not in fingers]


def _solve_body(ik, fig, specs, targets, ref_pose, starts, method, collision=None, ik_start="analytic",
                frozen=()):
    """Best body solve over start poses and task variants; (pose, residuals) or None.

    Tried in order until one is accepted (every pin and reach within ``_ACCEPT_M``): each start
    with the posture term, then without it. Without any accepted solve, the one with the
    smallest worst residual is returned only if it is finite and within 10 x ``_ACCEPT_M``.
    ``ik_start`` is :func:`kinematics.ik.solve`'s ``start``: frames of a scene pass ``"pose"``, so each one
    iterates from the previous frame's solution and the motion stays continuous.
    """
    sk = fig.skeleton
    best, best_err = None, np.inf
    dofs = _reach_dofs(fig, specs)
    if frozen:  # the look-at's chain keeps its angles
        if dofs is None:  # every DOF on the way from the root to the tasks' effectors
            moving = set()
            for spec in specs:
                j = sk.joint_index(sk.sites[fig.effectors[spec["effector"]]].joint)
                while j >= 0:
                    moving.add(sk.joint_names[j])
                    j = int(sk.parents[j])
            dofs = [d for d in sk.dofs if d.split(".")[0] in moving]
        dofs = [d for d in dofs if d not in set(frozen)]
    jacobian = method in JACOBIAN_METHODS
    if not jacobian and (len(specs) != 1 or specs[0]["task"] != "reach"):
        raise SolverError(f"IK method {method!r} solves a single reach only; pinned feet and "
                          f"several tasks need one of {', '.join(JACOBIAN_METHODS)}")
    # the spine inside its comfortable range first (the hips and legs take more of a lean),
    # its whole range only when that leaves a task short
    ranges = ((comfort_skeleton(sk), sk) if jacobian and any(s["task"] != "pin" for s in specs)
              else (sk,))
    for posture, solve_sk in [(p, r) for r in ranges for p in ((True, False) if jacobian else (False,))]:
        built = _build_tasks(ik, fig, specs, targets, ref_pose, posture)
        for start in starts:
            extra = {"restarts": 0, "collision": collision, "start": ik_start} if jacobian else {}
            res = ik.solve(solve_sk, built, pose=solve_sk.clamp(np.asarray(start)[None])[0][0],
                           method=method, dofs=dofs, **extra)
            pose = np.asarray(res.pose, float).reshape(-1)
            err = [float(np.asarray(res.residuals.get(built[k].name, np.inf)))
                   for k in range(len(specs))]
            worst = max(err) if err else 0.0
            if not np.all(np.isfinite(pose)) or not np.isfinite(worst):
                continue
            if worst < best_err:
                best, best_err = (pose, err, int(np.max(res.iterations))), worst
            if worst < _ACCEPT_M:
                return best
    return best if best_err < 10 * _ACCEPT_M else None


#: Part of each vertebra's range (at either end) a scene's body solve leaves unused when it can:
#: a lean is shared with the hips instead of holding the spine on its limits.
SPINE_COMFORT_MARGIN = 0.12
_COMFORT: dict = {}


def comfort_skeleton(sk):
    """``sk`` with every vertebra's limits drawn in by :data:`SPINE_COMFORT_MARGIN` of its range at
    each end (the same joint tree, sites and mirror; cached per skeleton)."""
    from dataclasses import replace

    from kinematics.skeleton import Skeleton
    key = id(sk)
    hit = _COMFORT.get(key)
    if hit is not None and hit[0] is sk:
        return hit[1]

    def narrow(d):
        span = d.upper - d.lower
        if not np.isfinite(span):
            return d
        return replace(d, lower=d.lower + SPINE_COMFORT_MARGIN * span,
                       upper=d.upper - SPINE_COMFORT_MARGIN * span,
                       default=float(np.clip(d.default, d.lower + SPINE_COMFORT_MARGIN * span,
                                             d.upper - SPINE_COMFORT_MARGIN * span)))

    joints = [replace(j, dofs=tuple(narrow(d) for d in j.dofs)) if j.name.startswith("vertebra_") else j
              for j in sk.joints]
    out = Skeleton(joints, list(sk.sites.values()), sk.mirror)
    _COMFORT[key] = (sk, out)
    return out


class ReachReport(dict):
    """The ``reach --json`` payload (a dict) plus the solved pose as ``.pose`` (D,)."""

    pose: np.ndarray


def reach(figure, effector: str, target, keep_feet: bool = False, look: bool = False,
          method: str | None = None, start_pose: np.ndarray | None = None) -> ReachReport:
    """Reach one effector to a world point.

    Parameters
    ----------
    figure : Figure
    effector : str
        Effector name (``figure.effectors``).
    target : array_like, shape (3,)
        Metres.
    keep_feet : bool
        Pin both feet where they stand.
    look : bool
        Turn the head to the target (a lower-priority aim).
    method : str, optional
        IK method (default ``dls``).
    start_pose : ndarray (D,), optional

    Returns
    -------
    ReachReport
        ``reached``, ``residual_m``, ``effector`` (world position reached), ``iterations``,
        ``method``, ``feet_drift_m`` (largest foot displacement), ``pose`` ({"joint.dof": deg}).

    Raises
    ------
    UnknownNameError
        Unknown effector or method.
    """
    ik = _ik_package
    sk = figure.skeleton
    if effector not in figure.effectors:
        raise unknown_name("effector", effector, list(figure.effectors), where="--effector")
    method = method or "dls"
    if method not in ik.METHODS:
        raise unknown_name("IK method", method, ik.METHODS, where="--method")
    tgt = np.asarray(target, float)
    if tgt.shape != (3,) or not np.all(np.isfinite(tgt)):
        raise KinetoscopeError(f"--target: {target!r} is not three finite numbers (metres)")
    pose0 = sk.defaults.copy() if start_pose is None else np.asarray(start_pose, float)
    specs = [{"task": "reach", "effector": effector, "weight": 1.0}]
    targets = [tgt]
    if keep_feet:
        for foot in FOOT_EFFECTORS:
            if foot != effector:
                specs.append({"task": "pin", "effector": foot, "weight": 1.0})
                targets.append(np.zeros(3))
    best = _solve_body(ik, figure, specs, np.asarray(targets)[None], pose0, [pose0], method)
    if best is None:  # nothing acceptable: report the plain solve, unreached
        res = ik.solve(sk, _build_tasks(ik, figure, specs, np.asarray(targets)[None], pose0, False),
                       pose=pose0, method=method, dofs=_reach_dofs(figure, specs))
        best = (np.asarray(res.pose, float).reshape(-1), [np.inf], int(np.max(res.iterations)))
    pose, _, iterations = best
    if look:  # the head alone, after the body: it cannot disturb the reach or the feet
        head_dofs = [d for d in sk.dofs if d.split(".")[0] in ("neck", "head") and not d.endswith(".pivot")]
        aim = ik.Aim(tgt, site=_head_site(figure), tolerance=np.radians(0.5), name="look_at")
        looked = ik.solve(sk, [aim], pose=pose, dofs=head_dofs, method="dls", restarts=0)
        pose = np.asarray(looked.pose, float).reshape(-1)
        iterations += int(np.max(looked.iterations))
    feet_sites = [figure.effectors[f] for f in FOOT_EFFECTORS]
    drift = np.linalg.norm(sk.site_positions(pose, feet_sites) - sk.site_positions(pose0, feet_sites), axis=-1)
    eff = sk.site_positions(pose, [figure.effectors[effector]])[0]
    drift_ok = not keep_feet or float(drift.max()) < 1e-3
    rep = ReachReport(reached=bool(np.linalg.norm(eff - tgt) < 1e-3 and drift_ok),
                      residual_m=float(np.linalg.norm(eff - tgt)),
                      effector=[float(v) for v in eff], iterations=iterations,
                      method=str(method), feet_drift_m=float(drift.max()),
                      pose=sk.pose_to_dict(pose, degrees=True))
    rep.pose = pose
    return rep
