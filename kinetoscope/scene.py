"""Scenes: a YAML file scripting a shot, evaluated into renderable animations.

:func:`load_scene` reads and validates a scene file (:mod:`kinetoscope.scene_schema` for the
format; every error names file, line, field, bad value and valid choices), then checks the names
that need the figure (``joint.dof`` channels, poses, effectors, joints and props referred to).
:meth:`Scene.animations` evaluates it:

1. body poses (F, D): the base pose, then the pose keys (whole-body poses from the library,
   interpolated as one vector channel), then the per-DOF keys on top (degrees in the file,
   radians inside; ``pelvis.tx/ty/tz`` in metres);
2. the IK tasks over time (reach, look-at, pinned feet), solved on the keyed poses and blended in
   and out over each task's ``blend`` seconds (:mod:`kinetoscope.scene_ik`);
3. the face on the head (:mod:`kinetoscope.face_track`): its keyed controls, speech and blinks,
   deformed per frame and carried by the ``face_mount`` site, scaled by height / 1.75;
4. optionally physics (:mod:`kinetoscope.physics`): ``passive``, ``track`` or ``compare``
   (keyframed and physics side by side);
5. the camera path, props and visual aids.

Examples
--------
>>> from kinetoscope.scene import load_scene          # doctest: +SKIP
>>> scene = load_scene("data/scenes/demo.yaml")
>>> anim, = scene.animations()
>>> anim.world.shape                                   # (F, J, 4, 4)
"""

from __future__ import annotations

from functools import cached_property
from pathlib import Path

import numpy as np

from face.api import check_setting
from face.conformation import resolve_conformation
from face.controls import control_names
from face.speech import VISEMES
from figures.representations import representation as canonical_representation
from kinematics.curves import Channel, Key
from kinematics.errors import KinetoscopeError, SceneError, unknown_name
from kinematics.ik import METHODS as IK_METHODS

from . import camera as cameras
from .animation import Aids, Animation, DeformTrack, LazyFrames
from .bodies import build_figure, rigid_parts, skin_track, surface_for
from .located_yaml import Located, load_located
from .prop_ffd import build_prop_ffd
from .props import build_prop, prop_point
from .scene_schema import FAR, SCENE_SCHEMA, validate
from .schema_fields import short_repr

__all__ = ["Scene", "load_scene", "load_scene_text", "FOOT_SITES"]

FOOT_SITES = ("left_heel", "left_toe_tip", "right_heel", "right_toe_tip")
_CONTACT_HEIGHT = 0.015  # metres: a sole point this close to the floor counts as touching it
_MAX_DURATION = SCENE_SCHEMA.fields["duration"].hi  # seconds: the longest scene
_LIMIT_TOL = 1e-9        # radians: a key on a joint limit (degrees -> radians rounding) is inside


def load_scene(path: str | Path) -> Scene:
    """Read, validate and name-check a scene file.

    Raises
    ------
    SceneError
        With file, line, field, bad value and valid choices.
    """
    p = Path(path)
    if not p.is_file():
        raise SceneError(f"{p}: no such scene file")
    return Scene(load_located(p), p.parent)


def load_scene_text(text: str, name: str = "<scene>", base_dir: str | Path = ".") -> Scene:
    """Like :func:`load_scene` for YAML text (``name`` is used in messages)."""
    return Scene(load_located(name, text), Path(base_dir))


class Scene:
    """A validated scene.

    Parameters
    ----------
    loc : Located
        The loaded document with line numbers.
    base_dir : Path
        Folder that relative paths in the scene (mesh props, phoneme files) start from.

    Attributes
    ----------
    spec : dict
        The normalised scene (see :data:`kinetoscope.scene_schema.SCENE_SCHEMA`).
    fps : int
    size : (int, int)
    duration : float
        Seconds.
    """

    def __init__(self, loc: Located, base_dir: Path):
        self.loc = loc
        self.base_dir = Path(base_dir)
        self.spec = validate(loc)
        self.fps = int(self.spec["fps"])
        self.size = tuple(self.spec["size"])
        if self.spec["duration"] is None:
            for t, path in self._timed_items():
                if t > _MAX_DURATION:
                    raise self.error(path, f"time {t:g} s is beyond the longest scene "
                                     f"({_MAX_DURATION:g} s; `duration` is not given, so the last "
                                     f"time sets it); valid: key times up to {_MAX_DURATION:g} s, or set `duration`")
        self.duration = float(self.spec["duration"] or self._last_time() or 5.0)
        #: seconds: the frame a single-image output shows (the file's ``still``, else mid-shot)
        self.still_time = min(float(self.spec["still"]), self.duration) \
            if self.spec.get("still") is not None else 0.5 * self.duration
        self.props = {}
        self.prop_ffd = {}  # props deformed over time by a keyed lattice (kinetoscope.prop_ffd)
        for i, pspec in enumerate(self.spec["props"]):
            prop = build_prop(pspec, self.base_dir, f"{loc.file}:{loc.line(('props', i))}: props[{i}]")
            self.props[prop.name] = prop
            ffd = build_prop_ffd(prop, pspec["ffd"], self.fps, loc, ("props", i, "ffd"))
            if ffd is not None:
                self.prop_ffd[prop.name] = ffd
        self._check_names()
        from .operators import (
            SceneOperators,  # the `operators:` list, checked now (issue 15)
        )
        self._face_sources: dict = {}
        self.operators = SceneOperators(self, self._keyed_poses_exact)

    # -- names and errors ----------------------------------------------------------------

    def error(self, path: tuple, message: str) -> SceneError:
        """A :class:`SceneError` located at ``path`` in the file."""
        return self.loc.error(path, message)

    def _wrap(self, path: tuple, exc: KinetoscopeError) -> SceneError:
        return self.error(path, str(exc))

    def _timed_items(self) -> list[tuple[float, tuple]]:
        """(time in seconds, field path) of everything that extends the scene."""
        out = [(k["time"], ("keys", name, "keys", i, "time"))
               for name, ch in self.spec["keys"].items() for i, k in enumerate(ch["keys"])]
        out += [(p["time"], ("poses", i, "time")) for i, p in enumerate(self.spec["poses"])]
        for i, t in enumerate(self.spec["ik"]):
            out.append((t["end"], ("ik", i, "end")) if t["end"] is not None
                       else (t["start"] + 1.0, ("ik", i, "start")))
        out += [(float(ph[1]), ("face", "speech", "phonemes", i))
                for i, ph in enumerate(self.spec["face"]["speech"]["phonemes"])]
        return out

    @cached_property
    def _motion(self):
        """The ``motion:`` block's clip on the figure (None without one)."""
        spec = self.spec.get("motion") or {}
        if not spec.get("file"):
            if isinstance(self.loc.data, dict) and self.loc.data.get("motion") is not None:
                raise self.error(("motion",), "a motion block needs `file` (a .bvh path)")
            return None
        from .convert import scene_motion
        try:
            return scene_motion(spec, self.figure, self.base_dir)
        except KinetoscopeError as exc:
            raise self._wrap(("motion", "file"), exc) from None

    def motion_clip(self):
        """The motion file's clip (``motion:``), retargeted onto the scene's figure, or None."""
        return self._motion

    def _last_time(self) -> float:
        times = [t for t, _ in self._timed_items()]
        if self._motion is not None and not self._motion.loop:
            times.append(self._motion.end)
        return max(times) if times else 0.0

    @cached_property
    def figure(self):
        """The figure (``figures.human.build``) with the scene's height, mass and build."""
        f = self.spec["figure"]
        # fingers (issue 16) unless switched off; physics runs on the plain joint table
        hands = bool(self.spec["hands"]["enabled"]) and self.spec["dynamics"]["mode"] == "off"
        return build_figure(f["height"], f["mass"], f["build"], surface_for(f["representation"]), hands)

    def _check_names(self) -> None:
        sk = self.figure.skeleton
        for name in self.spec["keys"]:
            if name.startswith("face."):
                continue  # checked by the face track (it knows the face's controls)
            if name not in sk.dofs:
                raise unknown_name("DOF", name, sk.dofs,
                                   where=f"{self.loc.file}:{self.loc.line(('keys', name))}: keys")
            self._check_dof_keys(name)
        self._check_face()
        base = self.spec["figure"]["pose"]
        if base:
            self._pose_vector(base, ("figure", "pose"))
        for i, pk in enumerate(self.spec["poses"]):
            self._pose_vector(pk["pose"], ("poses", i, "pose"))
        effectors = list(self.figure.effectors)
        for i, task in enumerate(self.spec["ik"]):
            if task["effector"] and task["effector"] not in effectors:
                raise unknown_name("effector", task["effector"], effectors,
                                   where=f"{self.loc.file}:{self.loc.line(('ik', i, 'effector'))}: ik[{i}].effector")
            if task["method"] and task["method"] not in IK_METHODS:
                raise unknown_name("IK method", task["method"], IK_METHODS,
                                   where=f"{self.loc.file}:{self.loc.line(('ik', i, 'method'))}: ik[{i}].method")
            if task["task"] == "pin":
                continue  # a pin holds the effector where the keyed pose puts it
            self._check_point(task["target"], ("ik", i, "target"), allow_joints=False)
        points = self._point_names()
        for section in ("trails", "pcurves", "axes"):
            for i, name in enumerate(self.spec["aids"][section]):
                valid = sk.joint_names if section == "axes" else points
                if name not in valid:
                    raise unknown_name("joint or site" if section != "axes" else "joint", name,
                                       valid, where=f"{self.loc.file}:"
                                       f"{self.loc.line(('aids', section, i))}: aids.{section}[{i}]")
        cam = self.spec["camera"]
        if cam["joint"] not in sk.joint_names:  # only `follow` uses it, but a typo is a typo
            raise unknown_name("joint", cam["joint"], sk.joint_names,
                               where=f"{self.loc.file}:{self.loc.line(('camera', 'joint'))}: camera.joint")
        self._check_point(cam["target"], ("camera", "target"), allow_joints=True)
        if self.spec["face"]["gaze"] is not None:
            self._check_point(self.spec["face"]["gaze"], ("face", "gaze"), allow_joints=False)

    def _check_point(self, value, path: tuple, allow_joints: bool) -> None:
        """A target: a prop point (or a joint / site) name, or [x, y, z] of finite numbers."""
        if isinstance(value, str):
            self._point_name(value, path, allow_joints)
            return
        if not _is_vec3(value):
            names = "a prop" + (" or joint" if allow_joints else "")
            raise self.error(path, f"{short_repr(value)} is not [x, y, z] (metres) or {names} name; "
                             f"props: {', '.join(self.props) or 'none'}")
        for i, x in enumerate(value):
            if not np.isfinite(x):
                raise self.error(path + (i,), f"{x!r} is not a finite number")
            if abs(x) > FAR:
                raise self.error(path + (i,), f"{x!r} is out of range; valid: {-FAR:g}..{FAR:g} (metres)")

    def _check_dof_keys(self, name: str) -> None:
        """Each key of a body channel is a number inside the DOF's range of motion (angles in
        degrees; DOFs whose range is a whole turn, such as the pelvis's yaw, take any angle so
        that a figure can spin; translations have no limits)."""
        sk = self.figure.skeleton
        d = sk.dof_index(name)
        translation = bool(sk.dof_is_translation[d])
        lo, hi = float(sk.lower[d]), float(sk.upper[d])
        whole_turn = hi - lo >= 2 * np.pi - 1e-9
        for i, key in enumerate(self.spec["keys"][name]["keys"]):
            path = ("keys", name, "keys", i, "value")
            v = self._key_number(key["value"], path)
            if translation or whole_turn:
                continue
            if not lo - _LIMIT_TOL <= np.radians(v) <= hi + _LIMIT_TOL:
                raise self.error(path, f"{v:g} degrees is outside the range of motion of {name}; "
                                 f"valid: {np.degrees(lo):g}..{np.degrees(hi):g} degrees "
                                 "(`kinetoscope info` lists every DOF's limits)")

    def _key_number(self, value, path: tuple) -> float:
        """A key value as a finite float (LimitError-free: ranges are checked by the caller)."""
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.error(path, f"{short_repr(value)} is not a number")
        try:
            v = float(value)
        except OverflowError:
            raise self.error(path, f"{short_repr(value)} is too large to be a number") from None
        if not np.isfinite(v):
            raise self.error(path, f"{v!r} is not a finite number")
        return v

    def _viseme_index(self, value, path: tuple):
        """``face.viseme`` keys may name the viseme (``PP``); the control is its index."""
        if not isinstance(value, str):
            return value
        visemes = list(VISEMES)
        if value not in visemes:
            raise unknown_name("viseme", value, visemes,
                               where=f"{self.loc.file}:{self.loc.line(path)}: {path_text(path)}")
        return visemes.index(value)

    def _check_face(self) -> None:
        """Face conformation, constant expression and keyed face controls: names and ranges
        (the same ranges as ``kinetoscope face --set``; angles in degrees)."""
        spec = self.spec["face"]
        if spec["speech"]["file"]:
            path = Path(spec["speech"]["file"])
            path = path if path.is_absolute() else self.base_dir / path
            if not path.is_file():
                raise self.error(("face", "speech", "file"), f"{str(path)!r}: no such phoneme "
                                 "file (a relative path starts from the scene's folder)")
        if spec["conformation"]:
            for name, value in spec["conformation"].items():
                try:
                    resolve_conformation({name: value})
                except KinetoscopeError as exc:
                    raise self._wrap(("face", "conformation", name), exc) from None
        names = self.face_channel_names()
        if not (names or spec["expression"]):
            return
        from .face_track import face_api
        model = face_api().model
        valid = control_names(model)
        listing = [f"face.{n}" for n in valid]
        for name, value in spec["expression"].items():
            path = ("face", "expression", name)
            key = name.removeprefix("face.")
            if key not in valid:
                raise unknown_name("face control", name, valid,
                                   where=f"{self.loc.file}:{self.loc.line(path)}: {path_text(path)}")
            try:
                check_setting(model, key, value, degrees=True)
            except KinetoscopeError as exc:
                raise self._wrap(path, exc) from None
        for name in names:
            if name[5:] not in valid:
                raise unknown_name("face channel", name, listing,
                                   where=f"{self.loc.file}:{self.loc.line(('keys', name))}: keys")
            for i, key in enumerate(self.spec["keys"][name]["keys"]):
                path = ("keys", name, "keys", i, "value")
                value = key["value"]
                if name == "face.viseme":
                    value = self._viseme_index(value, path)
                value = self._key_number(value, path)
                try:
                    check_setting(model, name, value, degrees=True)
                except KinetoscopeError as exc:
                    raise self._wrap(path, exc) from None

    def _point_names(self) -> list[str]:
        sk = self.figure.skeleton
        return list(sk.joint_names) + list(sk.site_names)

    def _point_name(self, name: str, path: tuple, allow_joints: bool) -> None:
        if prop_point(self.props, name) is not None:
            return
        valid = [*self.props, *(f"{p}.top" for p in self.props)]
        if allow_joints:
            if name in self._point_names():
                return
            valid += self._point_names()
        raise unknown_name("prop" + (" or joint" if allow_joints else ""), name, valid,
                           where=f"{self.loc.file}:{self.loc.line(path)}: {path_text(path)}")

    def _pose_vector(self, name: str, path: tuple) -> np.ndarray:
        try:
            return np.asarray(self.figure.pose(name), dtype=float)
        except KinetoscopeError as exc:
            raise self._wrap(path, exc) from None

    # -- time ----------------------------------------------------------------------------

    def times(self, fps: float | None = None) -> np.ndarray:
        """Frame times in seconds, ``i / fps`` for ``i`` in ``0 .. round(duration * fps)``."""
        fps = float(fps or self.fps)
        n = max(1, int(round(self.duration * fps)))
        return np.arange(n) / fps

    # -- channels and poses ----------------------------------------------------------------

    def _channel(self, name: str, scale: float = 1.0, values=None) -> Channel:
        if values is None and name.startswith("face.") and getattr(self, "operators", None) is not None:
            driven = self.operators.face_channel(name)  # a face channel an operator drives
            if driven is not None:
                return Channel.from_arrays(driven.times, driven.values * scale, interpolation="catmull_rom")
        ch = self.spec["keys"][name]
        keys = []
        for i, k in enumerate(ch["keys"]):
            path = ("keys", name, "keys", i)
            value = k["value"] if values is None else values[i]
            if name == "face.viseme":
                value = self._viseme_index(value, path + ("value",))
            value = self._key_number(value, path + ("value",))
            interp = k["easing"] or k["interpolation"]
            kw = {"handle_type": "auto_clamped"} if interp == "bezier" else {}
            try:
                keys.append(Key(k["time"], value * scale, interp,
                                in_slope=None if k["in_slope"] is None else k["in_slope"] * scale,
                                out_slope=None if k["out_slope"] is None else k["out_slope"] * scale,
                                tension=k["tension"], continuity=k["continuity"], bias=k["bias"], **kw))
            except (KinetoscopeError, ValueError, TypeError) as exc:
                raise self.error(path, str(exc)) from None
        try:
            with np.errstate(over="ignore", invalid="ignore"):  # callers check what they sample
                return Channel(keys, extrapolation=ch["extrapolation"])
        except KinetoscopeError as exc:
            raise self._wrap(("keys", name), exc) from None

    def body_channels(self) -> dict[str, Channel]:
        """``joint.dof`` -> Channel in model units (radians; metres for translations)."""
        sk = self.figure.skeleton
        out = {}
        for name in self.spec["keys"]:
            if name.startswith("face."):
                continue
            idx = sk.dof_index(name)
            scale = 1.0 if bool(sk.dof_is_translation[idx]) else np.pi / 180.0
            out[name] = self._channel(name, scale)
        return out

    def face_channel_names(self) -> list[str]:
        """Keyed face controls (``face.*`` channel names)."""
        return [n for n in self.spec["keys"] if n.startswith("face.")]

    def base_pose(self) -> np.ndarray:
        """The pose everything starts from (figure.pose or the skeleton's defaults), shape (D,)."""
        from .scene_grasp import hand_base_pose  # the hands' shape (hands.pose)
        name = self.spec["figure"]["pose"]
        if name:
            return hand_base_pose(self, self._pose_vector(name, ("figure", "pose")))
        return hand_base_pose(self, np.asarray(self.figure.skeleton.defaults, dtype=float).copy())

    def face_source_channel(self, name: str) -> Channel:
        """A keyed face channel as the file keys it (file units), before any operator."""
        if name not in self._face_sources:
            self._face_sources[name] = self._channel(name, 1.0, [k["value"] for k in self.spec["keys"][name]["keys"]])
        return self._face_sources[name]

    def keyed_poses(self, times: np.ndarray) -> np.ndarray:
        """Body poses from pose keys and per-DOF keys, then the operators (no IK), (F, D)."""
        poses = self._keyed_poses_exact(times)
        return poses + self.operators.body_delta(np.asarray(times, float))

    def _keyed_poses_exact(self, times: np.ndarray) -> np.ndarray:
        """Body poses from pose keys and per-DOF keys (no IK), shape (F, D), radians / metres."""
        sk = self.figure.skeleton
        t = np.asarray(times, float)
        poses = np.broadcast_to(self.base_pose(), (len(t), sk.n_dofs)).copy()
        pk = self.spec["poses"]
        if pk:
            keys = []
            for i, k in enumerate(pk):
                vec = self._pose_vector(k["pose"], ("poses", i, "pose"))
                interp = k["easing"] or k["interpolation"]
                kw = {"handle_type": "auto_clamped"} if interp == "bezier" else {}
                try:
                    keys.append(Key(k["time"], vec, interp, **kw))
                except KinetoscopeError as exc:
                    raise self._wrap(("poses", i), exc) from None
            poses[:] = Channel(keys)(t)
        motion = self.motion_clip()
        if motion is not None:
            poses[:] = motion.sample(times=t)  # the motion file is the base; keys go on top
        base = self.base_pose() if motion is None else poses
        for name, ch in self.body_channels().items():
            i = sk.dof_index(name)
            # translations (pelvis.tx/ty/tz) are keyed as offsets from the base pose, so a
            # scene works for any stature; rotations are absolute angles
            with np.errstate(over="ignore", invalid="ignore"):
                poses[:, i] = ch(t) + (base[..., i] if sk.dof_is_translation[i] else 0.0)
            bad = ~np.isfinite(poses[:, i])
            if bad.any():
                raise self.error(("keys", name), f"the curve is not finite at t = "
                                 f"{t[np.argmax(bad)]:g} s (are its values or slopes too large?)")
        return poses

    def poses(self, times: np.ndarray) -> tuple[np.ndarray, dict]:
        """Final body poses (keys, then IK) and the IK report.

        Returns
        -------
        poses : ndarray, shape (F, D)
        ik : dict
            ``targets`` (F, T, 3), ``active`` (F, T) bool, ``residual_m`` (F, T) (empty arrays
            without IK tasks).
        """
        poses = self.keyed_poses(times)
        if not self.spec["ik"] and not self.spec["hands"]["grasp"] and not self.spec["hands"]["carry"]:
            n = len(times)
            return poses, {"targets": np.zeros((n, 0, 3)), "active": np.zeros((n, 0), bool),
                           "residual_m": np.zeros((n, 0))}
        from .scene_ik import apply_ik
        return apply_ik(self, np.asarray(times, float), poses)

    # -- points ---------------------------------------------------------------------------

    def point_path(self, target, times: np.ndarray, world: np.ndarray, poses: np.ndarray) -> np.ndarray:
        """A target as a per-frame path (F, 3): [x, y, z], a prop point, or a joint / site."""
        n = len(times)
        if not isinstance(target, str):
            return np.broadcast_to(np.asarray(target, float), (n, 3)).copy()
        p = prop_point(self.props, target)  # a prop's centre, or its top
        if p is not None:  # a carried prop's point moves with the carry (hands.carry)
            from .scene_grasp import carry_offsets
            return p + carry_offsets(self, target.partition(".")[0], times)
        sk = self.figure.skeleton
        if target in sk.joint_names:
            return world[:, sk.joint_index(target), :3, 3].copy()
        return sk.site_positions(poses, [target])[:, 0]

    # -- evaluation -----------------------------------------------------------------------

    def _camera(self, times, world, poses):
        c = self.spec["camera"]
        n = len(times)
        if c.get("preset"):  # a named camera framed on the figure (kinetoscope.camera_presets)
            from .camera_presets import preset
            w, h = self.size
            props = [p.vertices for p in self.props.values()] if c["preset"] != "face" else None
            return preset(c["preset"], self.figure, world, poses, np.radians(c["fov"]), w / h,
                          None if not props else np.concatenate(props))
        target = self.point_path(c["target"], times, world, poses)
        if c["type"] == "orbit":
            return cameras.orbit(times, target, c["radius"], c["height"], c["period"],
                                 start_position=c["position"], up=c["up"], fov=np.radians(c["fov"]))
        if c["type"] == "follow":
            sk = self.figure.skeleton
            followed = world[:, sk.joint_index(c["joint"]), :3, 3]
            return cameras.follow(times, followed, c["offset"], c["stiffness"], c["damping"],
                                  up=c["up"], fov=np.radians(c["fov"]))
        return cameras.fixed(n, c["position"], target, c["up"], np.radians(c["fov"]))

    def _aids(self, times, world, poses, ik) -> Aids:
        a = self.spec["aids"]
        sk = self.figure.skeleton
        path = lambda name: self.point_path(name, times, world, poses)
        contacts = contact_on = None
        if a["contacts"]:
            names = [s for s in FOOT_SITES if s in sk.site_names]
            if names:
                contacts = sk.site_positions(poses, names).reshape(len(times), len(names), 3)
                contact_on = contacts[..., 2] < _CONTACT_HEIGHT
        targets = active = None
        if a["ik_targets"] and ik["targets"].shape[1]:
            targets, active = ik["targets"], ik["active"]
        return Aids(trails={n: path(n) for n in a["trails"]},
                    pcurves={n: path(n) for n in a["pcurves"]}, pcurve_step=a["pcurve_step"],
                    onion=a["onion"], onion_step=a["onion_step"],
                    axes=[sk.joint_index(j) for j in a["axes"]],
                    ik_targets=targets, ik_active=active, contacts=contacts,
                    contact_on=contact_on, time=a["time"])

    def animation_from_poses(self, times: np.ndarray, poses: np.ndarray, ik: dict | None = None,
                             representation: str | None = None, label: str = "",
                             with_face: bool = True) -> Animation:
        """Build an :class:`Animation` for given body poses (F, D) (the scene's look and aids)."""
        f = self.spec["figure"]
        rep = representation or f["representation"]
        rep = canonical_representation(rep, where="representation")   # "skin" is "surface"
        fig = self.figure
        world = fig.skeleton.fk(poses)
        n = len(times)
        ik = ik or {"targets": np.zeros((n, 0, 3)), "active": np.zeros((n, 0), bool)}
        deform = []
        rigid = []
        if rep == "surface":
            # the MakeHuman body and its face are composed whole (not streamed)
            stream = getattr(fig, "surface", None) is None
            faces, pts = (_streamed_skin if stream else skin_track)(fig, poses, f["color"])
            deform.append(DeformTrack("skin", faces, pts, f["color"]))
        else:
            rigid = rigid_parts(fig, rep, f["color"], f["joint_color"])
        extra = {"figure": fig}
        if with_face and self.spec["face"]["enabled"]:
            from .face_track import face_track
            track = (_streamed_face if getattr(fig, "surface", None) is None else face_track)(
                self, times, poses, world)
            if track is not None and deform and getattr(fig, "surface", None) is not None:
                from .makehuman_face import (
                    compose,  # the face carried onto the MakeHuman head
                )
                deform[0], track = compose(fig, deform[0], track, world, _scene_face_model(self))
            if track is not None:
                deform.append(track)
                # the face mesh is a whole head: it replaces the volume figure's head
                rigid = [r for r in rigid if r.name != "head"]
        floor = dict(self.spec["floor"])
        deform += [ffd.track(times) for ffd in self.prop_ffd.values()]
        from .scene_grasp import carried_names, carried_tracks  # props a hand carries
        deform += carried_tracks(self, np.asarray(times, float), world)
        if self.operators.prop_squash:  # `{op: squash, prop: ...}`: moving props squash and stretch
            from .prop_squash import squash_tracks
            deform = squash_tracks(self, times, deform, self.operators.prop_squash)
        carried = carried_names(self)
        return Animation(np.asarray(times, float), world, rigid, deform,
                         [p for n, p in self.props.items() if n not in self.prop_ffd and n not in carried],
                         self._camera(times, world, poses),
                         self._aids(times, world, poses, ik), floor,
                         tuple(self.spec["background"]), label, poses, extra,
                         [dict(light) for light in self.spec["lights"]])

    def animations(self, fps: float | None = None, representation: str | None = None,
                   frames: tuple | None = None) -> list[Animation]:
        """Evaluate the scene: one animation, or two (keyframed, physics) in ``compare`` mode.

        Parameters
        ----------
        fps : float, optional
            Sample rate (default: the scene's).
        representation : {"stick", "volume", "surface"}, optional
            Overrides ``figure.representation``.
        frames : (int, int), optional
            Evaluate only frames ``A .. B - 1`` of the scene (``--frames A:B``); the animation's
            ``first_frame`` is then A. Physics is still simulated from t = 0 (its state at A
            depends on what came before); trails and a ``follow`` camera start at A.
        """
        if representation in ("stick", "volume", "surface") and \
                representation != self.spec["figure"]["representation"]:
            # the figure follows what is drawn ("surface" is the MakeHuman body, with its skeleton)
            self.spec["figure"]["representation"] = representation
            self.__dict__.pop("figure", None)
            self.__dict__.pop("_grasp_plans", None)  # planned on the old figure
        times = self.times(fps)
        lo, hi = frame_range(len(times), frames)
        first = lo
        mode = self.spec["dynamics"]["mode"]
        end = hi
        if mode != "off":
            lo = 0  # physics runs from the start; the frames before A are dropped after it
            hi = max(hi, min(2, len(times)))  # and tracks at least two frames (one still: frame 0)
        times = times[lo:hi]
        poses, ik = self.poses(times)
        if mode == "off":
            return [_first_frame(self.animation_from_poses(times, poses, ik, representation), first)]
        from .physics import (
            simulate_poses,  # imports MuJoCo: only scenes with physics pay for it
        )
        sim = simulate_poses(self, times, poses, mode="track" if mode == "compare" else mode)
        keep = slice(first, end)  # the frames asked for, once the simulation has run through
        times, poses = times[keep], poses[keep]
        ik = {k: (v[keep] if isinstance(v, np.ndarray) and v.ndim and len(v) == hi - lo else v)
              for k, v in ik.items()}
        sim_poses = sim.poses[keep]
        if mode == "compare":
            return [_first_frame(self.animation_from_poses(times, poses, ik, representation, "keyframed"), first),
                    _first_frame(self.animation_from_poses(times, sim_poses, None, representation, "physics"),
                                 first)]
        return [_first_frame(self.animation_from_poses(times, sim_poses, None, representation, mode), first)]

    def summary(self) -> dict:
        """What ``kinetoscope validate --json`` prints."""
        return {"file": self.loc.file, "fps": self.fps, "duration_s": self.duration,
                "frames": len(self.times()), "size": list(self.size),
                "channels": list(self.spec["keys"]), "pose_keys": len(self.spec["poses"]),
                "ik_tasks": [t["task"] for t in self.spec["ik"]], "props": list(self.props),
                "dynamics": self.spec["dynamics"]["mode"],
                "representation": self.spec["figure"]["representation"],
                "face": bool(self.spec["face"]["enabled"])}


def _is_vec3(v) -> bool:
    return (isinstance(v, list) and len(v) == 3
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v))


def path_text(path: tuple) -> str:
    from .located_yaml import path_str
    return path_str(path)


def _scene_face_model(scene):
    """The scene's face rig (its conformation), for fitting it onto a MakeHuman head."""
    from .face_track import scene_face
    return scene_face(scene).model


# -- evaluation of only what is asked, and streaming (issue 22) --------------------------------


def frame_range(n: int, frames: tuple | None) -> tuple[int, int]:
    """``(A, B)`` of ``--frames A:B`` resolved against ``n`` frames (None ends are the ends).

    Raises
    ------
    KinetoscopeError
        A start past the last frame, or a range that selects no frame.
    """
    lo, hi = frames if frames is not None else (None, None)
    lo = 0 if lo is None else int(lo)
    hi = n if hi is None else min(int(hi), n)
    if lo >= n:
        raise KinetoscopeError(f"--frames: start {lo} is past the last frame ({n - 1})")
    if hi <= lo:
        raise KinetoscopeError(f"--frames: {lo}:{hi} selects no frame; need A < B")
    return lo, hi


def _first_frame(anim: Animation, first: int) -> Animation:
    anim.first_frame = int(first)
    return anim


def _streamed_skin(fig, poses: np.ndarray, color):
    """The skin's triangles and per-frame vertices; beyond a few dozen frames the vertices are
    deformed a chunk at a time as the renderer reaches them (flat memory for long scenes)."""
    n = len(poses)
    if n <= _EAGER_FRAMES:
        return skin_track(fig, poses, color)
    faces, _ = skin_track(fig, poses[:1], color)
    return faces, LazyFrames(n, lambda a, b: skin_track(fig, poses[a:b], color)[1], _CHUNK)


def _streamed_face(scene, times, poses, world):
    """:func:`face_track`, evaluated a chunk of frames at a time for long scenes (the face's
    controls, blinks and gaze are functions of time, so a chunk equals that part of the whole)."""
    from .face_track import face_track

    n = len(times)
    if n <= _EAGER_FRAMES:
        return face_track(scene, times, poses, world)
    cache: dict = {}

    def chunk(a, b):
        if (a, b) not in cache:
            if len(cache) >= 2:
                cache.pop(next(iter(cache)))
            cache[(a, b)] = face_track(scene, times[a:b], poses[a:b], world[a:b])
        return cache[(a, b)]

    first = chunk(0, min(_CHUNK, n))
    track = DeformTrack(first.name, first.faces, LazyFrames(n, lambda a, b: chunk(a, b).points, _CHUNK),
                        first.color)
    track.params = LazyFrames(n, lambda a, b: chunk(a, b).params, _CHUNK)
    return track


#: Animations up to this many frames are evaluated at once; longer ones stream (see LazyFrames).
_EAGER_FRAMES = 64
_CHUNK = 32
