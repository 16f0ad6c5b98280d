"""The human's reach tasks: chains, ``reach``, reach clips and workspace maps.

Builds :mod:`kinematics.ik` tasks for a :class:`figures.human.Figure`: put an effector (a hand,
a foot, the head) on a target, keep both feet planted (the pelvis and legs may then help: bend the
knees, lean), let the spine help, look at the target, stay clear of obstacles. SAMMIE's and
Boeman's question — what can this person reach from here? — is :func:`workspace_map`.

>>> from figures import human, reach
>>> fig = human.build()
>>> res = reach.reach(fig, "right_hand", [0.45, -0.25, 1.2], look=True)
>>> bool(res.reached)
True
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from kinematics import ik, validate
from kinematics.easing import ease as ease_fn
from kinematics.errors import SolverError, unknown_name
from kinematics.validate import check_finite

from .human import CHAINS as HUMAN_CHAINS

__all__ = ["CHAINS", "EFFECTOR_CHAINS", "reach", "reach_dofs", "reach_tasks", "body_capsules",
           "mass_model", "support_polygon", "reach_clip", "ReachClip", "workspace_map", "WorkspaceMap"]

#: Reach chains (joint names from base to tip): the human's own table, one source for both.
CHAINS = HUMAN_CHAINS

#: Effector -> the chain that moves it.
EFFECTOR_CHAINS = {
    "right_hand": "right_arm", "left_hand": "left_arm",
    "right_foot": "right_leg", "left_foot": "left_leg",
    "head": "neck", "left_eye": "eyes", "right_eye": "eyes",
}

_LOWER = ["pelvis", "left_hip", "right_hip", "left_thigh", "left_knee", "left_ankle",
          "right_thigh", "right_knee", "right_ankle"]


def _chains(figure) -> dict[str, list[str]]:
    # a figure may carry chains of its own (another skeleton built like the human's)
    return {**CHAINS, **dict(getattr(figure, "chains", {}) or {})}


def reach_dofs(figure, effectors, keep_feet=True, spine=True, look=False) -> list[str]:
    """DOF names a reach moves: the effectors' chains, the spine, the neck, and with planted feet
    the pelvis and both legs."""
    sk = figure.skeleton
    chains = _chains(figure)
    joints: list[str] = []
    for e in effectors:
        if e not in EFFECTOR_CHAINS:
            if isinstance(e, str) and e in getattr(figure, "effectors", {}):
                # an effector of the figure (the pelvis) that no limb chain ends at
                raise SolverError(
                    f"reach: effector {e!r} is the root of the body, not the end of a limb: no chain "
                    f"reaches with it; move it with the root DOFs in a pose, or reach with one of "
                    f"{', '.join(EFFECTOR_CHAINS)}")
            raise unknown_name("effector", e, list(EFFECTOR_CHAINS), where="reach")
        joints += chains[EFFECTOR_CHAINS[e]]
    if spine:
        joints += chains["spine"]
    if look:
        joints += chains["neck"]
    if keep_feet and spine:
        joints += _LOWER
    keep = set(joints)
    return [d for d in sk.dofs if d.split(".", 1)[0] in keep]


def mass_model(figure) -> tuple[dict, dict]:
    """Per-joint masses (kg) and local centres of mass (m) summed from ``figure.segments``."""
    masses: dict[str, float] = {}
    moments: dict[str, np.ndarray] = {}
    for s in figure.segments.values():
        masses[s.joint] = masses.get(s.joint, 0.0) + float(s.mass)
        moments[s.joint] = moments.get(s.joint, np.zeros(3)) + float(s.mass) * np.asarray(s.com, dtype=float)
    coms = {j: moments[j] / masses[j] for j in masses if masses[j] > 0}
    return {j: m for j, m in masses.items() if m > 0}, coms


def support_polygon(figure, pose) -> np.ndarray:
    """Convex hull (n, 2) of both feet's heel and toe points on the ground, metres."""
    from scipy.spatial import ConvexHull

    names = [n for n in ("left_heel", "left_toe_tip", "right_heel", "right_toe_tip")
             if n in figure.skeleton.sites]
    pts = figure.skeleton.site_positions(np.asarray(pose, dtype=float), names)[:, :2]
    # widen each point sideways by half a foot width so the hull is not degenerate
    wid = 0.055 * figure.height / 2
    pts = np.concatenate([pts + [0, wid], pts - [0, wid]])
    hull = ConvexHull(pts)
    return pts[hull.vertices]


def body_capsules(figure, joints=None) -> list[ik.Capsule]:
    """The figure's volume primitives as capsules (ellipsoids: along their axis, ends pulled in
    by the radius so the capsule is no longer than the segment)."""
    out = []
    for s in figure.segments.values():
        if joints is not None and s.joint not in joints:
            continue
        a, b, r = np.asarray(s.start, float), np.asarray(s.end, float), float(s.radius)
        if s.shape == "sphere":
            c = (a + b) / 2 if np.linalg.norm(b - a) > 0 else a
            a = b = c
        else:
            L = np.linalg.norm(b - a)
            if L <= 2 * r:
                a = b = (a + b) / 2
            else:
                u = (b - a) / L
                a, b = a + u * r, b - u * r
        out.append(ik.Capsule(s.joint, a, b, r, s.name))
    return out


def _targets(effector, target, orientation):
    if isinstance(effector, Mapping):
        if target is not None:
            raise SolverError("reach: give targets in the effector mapping or as target=, not both")
        return {k: (v, None) for k, v in effector.items()}
    if not isinstance(effector, str):
        raise unknown_name("effector", effector, EFFECTOR_CHAINS, where="reach")
    return {effector: (target, orientation)}


# (skeleton id, effectors, keep_feet, spine, look, balance) -> the DOFs a reach moves: the same
# for every target, so reach() called in a loop does not redo the name walk (held with the
# skeleton, which a weak reference would need to outlive)
_DOF_CACHE: dict = {}


def reach_tasks(figure, effector, target=None, orientation=None, keep_feet=True, look=False,
                spine=True, pose=None, posture_weight=0.02, balance=False, look_target=None,
                posture_dof_weights=None, tolerance=None):
    """The tasks and DOFs of a reach (what :func:`reach` solves).

    ``tolerance`` (metres, optional) is the effectors' position tolerance (default: the task's,
    0.1 mm); the other parameters are :func:`reach`'s.

    Returns
    -------
    tasks : list of kinematics.ik.Task
    dofs : list of str
    """
    sk = figure.skeleton
    goals = _targets(effector, target, orientation)
    pose = sk.defaults if pose is None else np.asarray(pose, dtype=float)
    tasks: list[ik.Task] = []
    if keep_feet and spine:
        for foot in ("left_foot", "right_foot"):
            if foot not in goals:
                tasks.append(ik.Pin(site=figure.effectors[foot], level=0, name=f"pin:{foot}"))
        if balance:
            masses, coms = mass_model(figure)
            poly = support_polygon(figure, pose if pose.ndim == 1 else pose[0])
            tasks.append(ik.CenterOfMass(masses, coms, poly, level=0, name="balance"))
    for name, (tgt, ori) in goals.items():
        site = figure.effectors.get(name) if isinstance(name, str) else None
        if site is None:
            raise unknown_name("effector", name, list(figure.effectors), where="reach")
        if not (type(tgt) is np.ndarray and tgt.dtype == np.float64 and tgt.shape == (3,)
                and float(np.abs(tgt).max()) <= validate.MAX_COORDINATE):  # NaN fails the test too
            # anything but a plain in-range float (3,) array (which passes as it is) is checked
            # in full, with the message naming the field
            tgt = validate.points(tgt, f"reach target for {name!r}", min_count=1, max_abs=validate.MAX_COORDINATE)
        tol = {} if tolerance is None else {"tolerance": float(tolerance)}
        if ori is None:
            tasks.append(ik.Position(tgt, site=site, level=1, name=name, **tol))
        else:
            tasks.append(ik.Frame(tgt, ori, site=site, level=1, name=name, **tol))
    if look:
        lt = look_target
        if lt is None:
            lt = next(iter(goals.values()))[0]
        eyes = [s for s in ("left_eye", "right_eye") if s in sk.sites]
        origin = np.mean([sk.sites[s].offset for s in eyes], axis=0) if eyes else None
        aim = ik.Aim(lt, joint="head", axis=(1.0, 0.0, 0.0), origin=origin, level=2, name="look")
        aim.goal = False  # looking is a wish: its residual is reported, `reached` is about reaching
        tasks.append(aim)
    ref = pose if pose.ndim == 1 else pose[0]
    # The posture pull gets its own, lowest level so it never trades against a goal.
    tasks.append(ik.Posture(ref, weight=posture_weight, level=3, name="posture",
                            dof_weights=posture_dof_weights))
    key = (id(sk), tuple(goals), bool(keep_feet), bool(spine), bool(look), bool(balance))
    hit = _DOF_CACHE.get(key)
    if hit is not None and hit[0] is sk:
        return tasks, list(hit[1])
    dofs = reach_dofs(figure, list(goals), keep_feet, spine, look)
    # keep only DOFs that move some task's point (the spine does not move a foot)
    moved = set()
    for t in tasks:
        inner = getattr(t, "pos", None)  # a Frame keeps its reference in its position part
        ref = (getattr(t, "_pin_ref", None) or getattr(t, "_ref", None)
               or getattr(inner, "_ref", None))
        if not ref:
            continue
        joint, site = ref[0], ref[1]
        j = sk.joint_index(sk.sites[site].joint if site is not None else joint)
        while j >= 0 and j not in moved:
            moved.add(j)
            j = int(sk.parents[j])
    names = {sk.joint_names[j] for j in moved}
    dofs = [d for d in dofs if d.split(".", 1)[0] in names]
    if len(_DOF_CACHE) > 256:
        _DOF_CACHE.clear()
    _DOF_CACHE[key] = (sk, tuple(dofs))
    return tasks, dofs


def reach(figure, effector, target=None, orientation=None, keep_feet=True, look=False, spine=True,
          pose=None, obstacles=(), self_collision=False, method="dls", balance=False,
          posture_weight=0.02, posture_dof_weights=None, tolerance=None, **options) -> ik.IKResult:
    """Reach for a target with a figure: "right hand on the cup, feet planted, look at it".

    Parameters
    ----------
    figure : figures.human.Figure
    effector : str or mapping
        An effector name (``"right_hand"``, ``"left_foot"``, ``"head"``, ...) or a mapping
        effector -> target for several at once (both hands).
    target : array_like, shape (3,) or (F, 3)
        World target, metres; (F, 3) solves F independent reaches in one batched call.
    orientation : array_like, optional
        Target orientation of the effector site (wxyz or 3x3).
    keep_feet : bool
        Pin both feet where they are (position and orientation) and let the pelvis and legs help
        (with ``spine``); False keeps the whole lower body as it is.
    look : bool
        Also turn the neck and head so the head's forward axis points at the target (lower
        priority than reaching).
    spine : bool
        Let the five vertebrae help.
    pose : array_like, shape (D,), optional
        Start pose (default: the skeleton's defaults, standing).
    obstacles : sequence of kinematics.ik obstacles
        Spheres, boxes, capsules, planes the body volumes must stay outside.
    self_collision : bool
        Keep non-adjacent body capsules apart too.
    balance : bool
        Keep the centre of mass over the feet's support polygon.
    posture_weight : float
        Weight of the pull toward ``pose`` (lowest priority).
    posture_dof_weights : mapping of str to float, optional
        Relative posture weight per DOF (:class:`kinematics.ik.Posture`'s ``dof_weights``):
        ``{"right_clavicle.flexion": 20, "right_clavicle.pivot": 20}`` keeps the shoulder down.
    tolerance : float, optional
        How close (metres) an effector must come to its target to count as reached; default
        the position task's 1e-4 (0.1 mm). ``1e-3`` stops at a millimetre, as mink's examples do.
    **options
        Passed to :func:`kinematics.ik.solve` (``max_iterations``, ``restarts``, ``start``, ...).

    Returns
    -------
    kinematics.ik.IKResult
    """
    sk = figure.skeleton
    tasks, dofs = reach_tasks(figure, effector, target, orientation, keep_feet, look, spine, pose,
                              posture_weight, balance, posture_dof_weights=posture_dof_weights,
                              tolerance=tolerance)
    collision = None
    if obstacles or self_collision:
        moving = {d.split(".", 1)[0] for d in dofs}
        parents = sk.parents
        names = list(sk.joint_names)
        # capsules on joints a solved DOF moves (others cannot get out of the way)
        movable = set()
        for j, n in enumerate(names):
            jj = j
            while jj >= 0:
                if names[jj] in moving:
                    movable.add(n)
                    break
                jj = int(parents[jj])
        collision = ik.CollisionModel(sk, body_capsules(figure, movable), obstacles,
                                      self_collision=self_collision,
                                      start_pose=sk.defaults if pose is None else pose)
    return ik.solve(sk, tasks, pose=pose, method=method, dofs=dofs, collision=collision, **options)


@dataclass
class ReachClip:
    """A reach as motion: poses over time.

    Attributes
    ----------
    times : ndarray, shape (F,)
        Seconds.
    poses : ndarray, shape (F, D)
    reached : ndarray, shape (F,) of bool
        Each frame's effector on its (interpolated) target.
    residual : ndarray, shape (F,)
        Effector distance to the frame's target, metres.
    targets : ndarray, shape (F, 3)
    dofs : tuple of str
        The skeleton's DOF names (columns of ``poses``).
    """

    times: np.ndarray
    poses: np.ndarray
    reached: np.ndarray
    residual: np.ndarray
    targets: np.ndarray
    dofs: tuple


def reach_clip(figure, effector, target, duration=1.0, fps=30.0, pose=None, ease="sine_in_out",
               keep_feet=True, look=False, spine=True, obstacles=(), **options) -> ReachClip:
    """Reach as a clip, solved per frame: the target moves from the effector's start position to
    ``target`` along an eased straight line and each frame is warm-started from the last.

    Parameters
    ----------
    figure, effector, target, keep_feet, look, spine, obstacles : as :func:`reach`
    duration : float
        Seconds (> 0).
    fps : float
        Frames per second (> 0).
    ease : str
        A :mod:`kinematics.easing` name for the timing of the approach.

    Returns
    -------
    ReachClip
    """
    if not duration > 0 or not fps > 0:
        raise SolverError(f"reach_clip: duration ({duration}) and fps ({fps}) must be positive")
    sk = figure.skeleton
    if isinstance(effector, Mapping):
        raise SolverError("reach_clip: one effector at a time")
    pose = sk.defaults if pose is None else check_finite(pose, "pose")
    site = figure.effectors.get(effector)
    if site is None:
        raise unknown_name("effector", effector, list(figure.effectors), where="reach_clip")
    start = sk.site_positions(pose, [site])[0]
    target = check_finite(target, "target")
    n = int(round(duration * fps)) + 1
    times = np.linspace(0.0, duration, n)
    u = times / duration
    u = np.asarray(ease_fn(ease, u), dtype=float)
    path = start + u[:, None] * (target - start)
    tasks, dofs = reach_tasks(figure, effector, path, None, keep_feet, look, spine, pose,
                              look_target=target)
    collision = None
    if obstacles:
        collision = ik.CollisionModel(sk, body_capsules(figure), obstacles, self_collision=False,
                                      start_pose=pose)
    res = ik.track(sk, tasks, pose=pose, dofs=dofs, collision=collision, **options)
    return ReachClip(times=times, poses=res.pose, reached=np.asarray(res.reached),
                     residual=np.asarray(res.residuals[effector]), targets=path, dofs=tuple(sk.dofs))


@dataclass
class WorkspaceMap:
    """Which grid points an effector reaches, as data.

    Attributes
    ----------
    points : ndarray, shape (N, 3)
        Grid targets, world metres (x fastest-varying last: C order over ``shape``).
    reachable : ndarray, shape (N,) of bool
    residual : ndarray, shape (N,)
        Remaining distance to each target, metres.
    shape : tuple of int
        (nx, ny, nz) of the grid; ``reachable.reshape(shape)`` gives a volume.
    axes : tuple of ndarray
        The x, y, z grid coordinates.
    poses : ndarray, shape (N, D)
        The solved pose per target.
    """

    points: np.ndarray
    reachable: np.ndarray
    residual: np.ndarray
    shape: tuple
    axes: tuple
    poses: np.ndarray

    @property
    def fraction(self) -> float:
        """Fraction of grid points reached."""
        return float(np.mean(self.reachable))


def workspace_map(figure, effector="right_hand", x=None, y=None, z=None, spacing=0.15,
                  keep_feet=True, spine=True, pose=None, tolerance=1e-3, **options) -> WorkspaceMap:
    """For a grid of targets around the figure, which can the effector reach standing?

    All targets are solved in one batched call (vectorised over targets).

    Parameters
    ----------
    figure : Figure
    effector : str
    x, y, z : array_like, optional
        Grid coordinates (metres); default a box around the figure at ``spacing``.
    keep_feet, spine : as :func:`reach`
    tolerance : float
        Distance (m) that counts as reached.

    Returns
    -------
    WorkspaceMap
    """
    H = figure.height
    if x is None:
        x = np.arange(-0.4 * H, 0.6 * H + 1e-9, spacing)
    if y is None:
        y = np.arange(-0.6 * H, 0.6 * H + 1e-9, spacing)
    if z is None:
        z = np.arange(0.0, 1.3 * H + 1e-9, spacing)
    x, y, z = (check_finite(v, n) for v, n in ((x, "x"), (y, "y"), (z, "z")))
    X, Y, Z = np.meshgrid(x, y, z, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    options.setdefault("restarts", 1)
    options.setdefault("max_iterations", 80)
    res = reach(figure, effector, pts, keep_feet=keep_feet, spine=spine, pose=pose,
                tolerance=None, **options)
    resid = np.asarray(res.residuals[effector])
    ok = resid <= tolerance
    feet = [k for k in res.residuals if k.startswith("pin:") and not k.endswith(".rotation")]
    for k in feet:
        ok &= np.asarray(res.residuals[k]) <= 1e-4
    return WorkspaceMap(points=pts, reachable=ok, residual=resid, shape=X.shape, axes=(x, y, z),
                        poses=res.pose)
