"""Grasps and carries in scenes (the ``hands:`` section), on :mod:`figures.grasp`.

``hands.grasp: [{object: cup, hand: right, start: 3.4, blend: 1.4}]`` plans a grasp of the prop
once, on the keyed pose at ``start + blend`` (:func:`figures.grasp.grasp`: the wrist frame and
the closed fingers), and becomes an IK task of the scene (:mod:`kinetoscope.scene_ik`): over
``blend`` seconds the wrist travels from where the keyed pose puts it, first to a point beside
and above the object (turning to the grasp orientation on the way, the fingers opening), then
onto the grasp placement; in the last part of the blend the fingers close to their contacts.
``hands.carry: [{object: cup, start: 5.2, end: 6.2, offset: [0, 0, 0.12]}]`` then moves the
wrist target by ``offset`` (smoothstep in time), and the object goes with the hand from
``start`` on: its vertices are carried by the wrist's motion since then. A grasp with an ``end``
lets go over the ``blend`` before it: in its first 35 % the fingers open off the object (the hand
held still on it), then they relax back to the scene's hand shape (``hands.pose``) while the wrist
backs off behind and above the object and returns to the keyed motion (the approach in reverse);
a carried object stays where the hand opened.
"""

from __future__ import annotations

import numpy as np
import trimesh

from figures import hand_poses
from figures.grasp import grasp as plan_grasp
from figures.grasp import hand_axes
from figures.hand_tree import finger_dofs
from kinematics.errors import KinetoscopeError
from kinematics.rotations import matrix_from_quat, quat_from_matrix, slerp

from .animation import DeformTrack

__all__ = ["grasp_tasks", "object_mesh", "carried_tracks", "carried_names", "carry_offsets", "hand_base_pose",
           "APPROACH_BACK", "APPROACH_UP", "grasp_plans"]

#: metres: the via point of the approach, behind the palm (away from the object) and above it
APPROACH_BACK = 0.10
APPROACH_UP = 0.10
_ARRIVE = 0.8   # fraction of the blend at which the wrist reaches the grasp placement
_VIA = 0.55     # fraction at which it passes the via point
_TURN = 0.3     # fraction by which the wrist has turned to the grasp orientation
_RELEASE_OPEN = 0.35  # fraction of the release (the last ``blend`` before ``end``) to open the hand


def hand_base_pose(scene, pose: np.ndarray) -> np.ndarray:
    """``pose`` with the scene's hand shape (``hands.pose``) on both hands (figures with hands)."""
    fig = scene.figure
    if not finger_dofs(fig.skeleton):
        return pose
    name = scene.spec["hands"]["pose"]
    try:
        return hand_poses.hand_pose(fig, name, side="both", pose=pose)
    except KinetoscopeError as exc:
        raise scene.error(("hands", "pose"), str(exc)) from None


def object_mesh(scene, name: str, path: tuple):
    """The prop ``name`` as a trimesh object for grasping: a primitive with its exact distance
    for boxes, cylinders and spheres, the placed mesh otherwise."""
    from scipy.spatial.transform import Rotation

    spec = next((p for p in scene.spec["props"] if (p["name"] or p["type"]) == name), None)
    if spec is None:
        from kinematics.errors import unknown_name
        raise scene.error(path, str(unknown_name("prop", name, list(scene.props))))
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("XYZ", spec["rotation"], degrees=True).as_matrix()
    T[:3, 3] = spec["position"]
    if spec["type"] == "cylinder":
        up = np.eye(4)
        up[2, 3] = 0.5 * spec["height"]  # a scene cylinder stands on its position
        return trimesh.primitives.Cylinder(radius=spec["radius"], height=spec["height"], transform=T @ up)
    if spec["type"] == "box":
        up = np.eye(4)
        up[2, 3] = 0.5 * spec["size"][2]
        return trimesh.primitives.Box(extents=spec["size"], transform=T @ up)
    if spec["type"] == "sphere":
        return trimesh.primitives.Sphere(radius=spec["radius"], center=spec["position"])
    prop = scene.props[name]
    return trimesh.Trimesh(prop.vertices, prop.faces, process=False)


def _ramp(t, a, b):
    u = np.clip((np.asarray(t, float) - a) / max(b - a, 1e-9), 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _segment(w, a, b):
    return np.clip((w - a) / (b - a), 0.0, 1.0)


def _ramp_time(a, b, level):
    """The time at which :func:`_ramp` from ``a`` to ``b`` reaches ``level`` (0..1)."""
    u = np.linspace(0.0, 1.0, 2001)
    return a + (b - a) * float(np.interp(level, u * u * (3.0 - 2.0 * u), u))


def _eased(times, a, b):
    """0 -> 1 between times ``a`` and ``b``, eased in and out (smootherstep: speed and
    acceleration 0 at both ends), for the fingers. A finger move timed as a linear segment of the
    wrist task's weight starts with a jump in speed where that weight is already rising, and runs
    its bulk in a few frames (a one-frame pop as the hand closes on the object)."""
    u = np.clip((np.asarray(times, float) - a) / max(b - a, 1e-9), 0.0, 1.0)
    return u * u * u * (10.0 + u * (6.0 * u - 15.0))


def grasp_tasks(scene, times: np.ndarray, poses: np.ndarray) -> list[dict]:
    """The scene's grasps as IK task specs (dicts like ``ik[]`` entries, ``task: "grasp"``).

    Each holds per frame ``positions`` (F, 3) of the hand site, ``orientations`` (F, 4) of the
    wrist (wxyz), ``weights`` (F,), and the finger DOFs' ``finger_index`` (K,) and
    ``finger_values`` (F, K) to set after the body solve.

    Raises
    ------
    SceneError
        A grasp that cannot be planned (the message says why), or an unknown prop.
    """
    spec = scene.spec["hands"]
    fig = scene.figure
    sk = fig.skeleton
    out = []
    if not spec["grasp"] and not spec["carry"]:
        return out
    if not finger_dofs(sk):
        raise scene.error(("hands", "grasp"), "grasping needs the fingers: set hands.enabled: true "
                          "(and dynamics off: physics runs on the plain joint table)")
    world = sk.fk(poses)
    plans = grasp_plans(scene)
    for i, g in enumerate(spec["grasp"]):
        side = g["hand"]
        t_done = g["start"] + g["blend"]
        res = plans[i]
        site = fig.effectors[f"{side}_hand"]
        off = sk.sites[site].offset
        w_idx = sk.joint_index(f"{side}_wrist")
        T = res.target
        goal = T[:3, :3] @ off + T[:3, 3]
        n = T[:3, :3] @ hand_axes(fig, side)[:, 0]  # the palm's normal, toward the object
        via = goal - APPROACH_BACK * n + np.array([0.0, 0.0, APPROACH_UP])
        end = np.inf if g["end"] is None else g["end"]
        w = _ramp(times, g["start"], t_done)
        release = _ramp(times, end - g["blend"], end) if np.isfinite(end) else np.zeros_like(w)
        start_pos = sk.site_positions(poses, [site])[:, 0]
        start_q = quat_from_matrix(world[:, w_idx, :3, :3])
        goal_q = quat_from_matrix(T[:3, :3])
        u1 = _segment(w, 0.0, _VIA)[:, None]
        u2 = _segment(w, _VIA, _ARRIVE)[:, None]
        lift = np.sqrt(u1)  # rise early, so the hanging fingers clear the table's edge
        first = start_pos + u1 * (via - start_pos)
        first[:, 2] = start_pos[:, 2] + lift[:, 0] * (via[2] - start_pos[:, 2])
        pos = np.where(w[:, None] <= _VIA, first, via + u2 * (goal - via))
        turn = _segment(w, 0.0, _TURN)
        ori = slerp(start_q, np.broadcast_to(goal_q, start_q.shape), turn)
        # fingers: base shape -> open while travelling -> the planned contacts at the end
        fidx = np.array([sk.dof_index(d) for d in finger_dofs(sk, side)])
        opened = hand_poses.hand_pose(fig, "open", side=side, pose=poses)[:, fidx]
        closed = np.broadcast_to(res.pose[fidx], opened.shape)
        # in time, eased: open while travelling to the via point, close from the arrival on
        o = _eased(times, g["start"], _ramp_time(g["start"], t_done, _VIA))[:, None]
        c = _eased(times, _ramp_time(g["start"], t_done, _ARRIVE), t_done)[:, None]
        fingers = poses[:, fidx] + o * (opened - poses[:, fidx])
        fingers = fingers + c * (closed - fingers)
        # the release (``end``): the fingers open off the object first, then relax back to the
        # scene's hand shape while the wrist goes back to the keyed motion
        r_open = r_relax = np.zeros((len(times), 1))
        if np.isfinite(end):
            r_mid = _ramp_time(end - g["blend"], end, _RELEASE_OPEN)
            r_open = _eased(times, end - g["blend"], r_mid)[:, None]
            r_relax = _eased(times, r_mid, end)[:, None]
        fingers = fingers + r_open * (opened - fingers)
        fingers = fingers + r_relax * (poses[:, fidx] - fingers)
        weight = w * (1.0 - _segment(release, _RELEASE_OPEN, 1.0))
        out.append({"task": "grasp", "effector": f"{side}_hand", "target": None, "offset": [0.0, 0.0, 0.0],
                    "start": g["start"], "end": None if not np.isfinite(end) else end, "blend": g["blend"],
                    "weight": 1.0, "method": None, "object": g["object"], "side": side,
                    "positions": pos, "orientations": ori, "weights": weight,
                    "finger_index": fidx, "finger_values": fingers, "plan": res, "wrist_index": w_idx,
                    "release": (release, start_pos, start_q, n)})
    for i, c in enumerate(spec["carry"]):
        task = next((t for t in out if t["object"] == c["object"] and t["side"] == c["hand"]), None)
        if task is None:
            raise scene.error(("hands", "carry", i, "object"), f"{c['object']!r} is not grasped by the "
                              f"{c['hand']} hand (add it to hands.grasp)")
        move = _ramp(times, c["start"], c["end"])[:, None] * np.asarray(c["offset"], float)
        task["positions"] = task["positions"] + move
        task.setdefault("carry", []).append((c["start"], c["end"]))
    for task in out:  # the release: the approach in reverse, from wherever the carries left it
        _withdraw(task)
    return out


def _withdraw(task: dict) -> None:
    """After the fingers have opened (the first :data:`_RELEASE_OPEN` of the release), the
    wrist's target backs off to a point behind the palm and above the object, then returns to
    the keyed wrist, turning back to the keyed orientation on the way (in place, on ``task``)."""
    release, keyed_pos, keyed_q, n = task["release"]
    r = _segment(release, _RELEASE_OPEN, 1.0)
    if not np.any(r > 0):
        return
    held = task["positions"]
    via = held - APPROACH_BACK * n + np.array([0.0, 0.0, APPROACH_UP])
    u1 = _segment(r, 0.0, 0.5)[:, None]
    u2 = _segment(r, 0.5, 1.0)[:, None]
    task["positions"] = np.where(r[:, None] <= 0.5, held + u1 * (via - held), via + u2 * (keyed_pos - via))
    task["orientations"] = slerp(task["orientations"], keyed_q, _segment(r, 0.3, 1.0))


def grasp_plans(scene) -> list:
    """Each ``hands.grasp`` entry planned once (:func:`figures.grasp.grasp` on the keyed pose at
    ``start + blend``, avoiding the other props), cached on the scene: the same plan whichever
    frames are evaluated.

    Raises
    ------
    SceneError
        A grasp that cannot be planned, with the reason.
    """
    cache = scene.__dict__.setdefault("_grasp_plans", {})
    out = []
    for i, g in enumerate(scene.spec["hands"]["grasp"]):
        if i not in cache:
            path = ("hands", "grasp", i)
            obj = object_mesh(scene, g["object"], path + ("object",))
            t_done = g["start"] + g["blend"]
            pose = scene.keyed_poses(np.array([t_done]))[0]
            avoid = [object_mesh(scene, n, path + ("object",)) for n in scene.props if n != g["object"]]
            res = plan_grasp(scene.figure, obj, kind=g["kind"], side=g["hand"], pose=pose, look=False,
                             avoid=avoid)
            if not res.ok:
                raise scene.error(path, f"cannot grasp {g['object']!r}: {res.reason}")
            cache[i] = res
        out.append(cache[i])
    return out


def carried_names(scene) -> set[str]:
    """Props a ``carry`` moves (drawn as moving meshes, not static props)."""
    return {c["object"] for c in scene.spec["hands"]["carry"]}


def carry_offsets(scene, name: str, times: np.ndarray) -> np.ndarray:
    """The planned displacement (F, 3), metres, of the prop ``name`` by the scene's carries: the
    carry's ``offset`` ramped in over its window (smoothstep), the path the holding wrist is
    steered along; zeros for a prop nobody carries. A target on a carried prop (a look-at, the
    face's gaze) follows the prop with it."""
    t = np.asarray(times, float)
    out = np.zeros((len(t), 3))
    for c in scene.spec["hands"]["carry"]:
        if c["object"] == name:
            out += _ramp(t, c["start"], c["end"])[:, None] * np.asarray(c["offset"], float)
    return out


def carried_tracks(scene, times: np.ndarray, world: np.ndarray) -> list[DeformTrack]:
    """Per carried prop, its vertices per frame: still until the carry starts, then moved
    rigidly with the wrist from its grasp placement (the planned wrist frame, which the hand
    holds from the end of the grasp to the start of the carry)."""
    out = []
    sk = scene.figure.skeleton
    plans = grasp_plans(scene)
    first: dict = {}  # one track per carried object (several carries move it in turn)
    for c in scene.spec["hands"]["carry"]:
        key = (c["object"], c["hand"])
        first[key] = min(first.get(key, np.inf), c["start"])
    for (name, hand), start in first.items():
        c = {"object": name, "hand": hand, "start": start}
        prop = scene.props[c["object"]]
        k = next(i for i, g in enumerate(scene.spec["hands"]["grasp"])
                 if g["object"] == c["object"] and g["hand"] == c["hand"])
        w = world[:, sk.joint_index(f"{c['hand']}_wrist")]
        M = w @ np.linalg.inv(plans[k].target)
        t = np.asarray(times, float)
        M[t < c["start"]] = np.eye(4)
        g = scene.spec["hands"]["grasp"][k]
        if g["end"] is not None:  # let go: it stays where the hand opened (put it down first)
            let_go = g["end"] - g["blend"]
            held = t <= let_go
            if held.any() and not held.all():
                last = M[np.flatnonzero(held)[-1]] if let_go >= c["start"] else np.eye(4)
                M[~held] = last
        v = np.asarray(prop.vertices, float)
        pts = np.einsum("fij,vj->fvi", M[:, :3, :3], v) + M[:, None, :3, 3]
        track = DeformTrack(prop.name, np.asarray(prop.faces), pts, prop.color)
        track.carried = True  # a prop, not a body part (exporters keep it as a prop)
        track.motion = M      # (F, 4, 4): the rigid motion of its vertices (exporters animate it)
        out.append(track)
    return out


def orientation_matrix(q) -> np.ndarray:
    """(3, 3) rotation of a wxyz quaternion (for the Frame task)."""
    return matrix_from_quat(np.asarray(q, float))
