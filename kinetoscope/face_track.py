"""The face on the head: keyed face controls, speech and blinks, deformed per frame and mounted.

The face package builds its mesh in the face-mount frame (INTERFACES.md: chin near z = 0, eyes at
z ≈ 0.066 H, head top at z ≈ 0.130 H for H = 1.75 m). Here the face's controls are evaluated over
time, deformed for every frame at once, then carried into the world by the ``face_mount`` site's
transform scaled by ``H / 1.75``::

    world_points[f] = S(H / 1.75) applied in the mount frame, then mount_transform[f]

:class:`FaceAPI` gathers the few calls of the ``face`` package used here.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

import face.channels as channels_mod
import face.speech as sp
from face import conformation, emotions, facs, mesh, rig
from face.controls import control_names
from kinematics.errors import KinetoscopeError, SceneError
from kinematics.frozen import freeze_attributes

from .animation import DeformTrack

__all__ = ["face_api", "face_track", "mount_transforms", "FaceAPI"]

REFERENCE_HEIGHT = 1.75


def mount_transforms(figure, poses: np.ndarray) -> np.ndarray:
    """World transforms (F, 4, 4) of the face frame: the face_mount site, scaled by H / 1.75."""
    if getattr(figure, "surface", None) is not None:  # the MakeHuman body: the face fitted to its head
        from .makehuman_face import mount_transforms as on_body
        return on_body(figure, poses)
    sk = figure.skeleton
    m = np.asarray(sk.site_transforms(np.atleast_2d(poses), [figure.face_mount]))[:, 0]
    s = float(figure.height) / REFERENCE_HEIGHT
    out = m.copy()
    out[:, :3, :3] *= s
    return out


class FaceAPI:
    """The calls the application needs from the ``face`` package.

    Parameters
    ----------
    model : face.rig.FaceModel
        The deformable face (``param_names``, ``defaults``, ``params``, ``deform``, ``mesh``).
    """

    def __init__(self, model):
        self.model = model

    @property
    def faces(self) -> np.ndarray:
        """Triangles (K, 3)."""
        return np.asarray(self.model.mesh.faces, np.int64)

    @property
    def colors(self) -> np.ndarray:
        """Per-vertex RGB in 0..1, shape (V, 3) (skin, lips, teeth, irises...)."""
        return np.asarray(self.model.mesh.colors, float)[:, :3] / 255.0

    def vocabulary(self) -> dict:
        """``action_units``, ``visemes``, ``emotions``, ``parameters``, ``controls`` name lists."""
        return {"action_units": [f"AU{n}" for n in facs.au_numbers()],
                "visemes": list(sp.VISEMES), "emotions": list(emotions.EMOTIONS),
                "parameters": list(self.model.param_names),
                "controls": [f"face.{c}" for c in control_names(self.model)]}

    def param_index(self, name: str) -> int:
        """Column of a face parameter (``face.`` prefix accepted); UnknownNameError otherwise."""
        return self.model.index(name)

    def frames(self, n: int, values: dict | None = None) -> np.ndarray:
        """(F, P) parameter matrix: defaults, with ``values`` (name -> number) set."""
        base = self.model.params(values or {})
        return np.broadcast_to(base, (n, len(base))).copy()

    def deform(self, params: np.ndarray) -> np.ndarray:
        """(F, P) -> (F, V, 3) positions in the face frame, metres."""
        return np.asarray(self.model.deform(params), float)

    def landmarks(self, vertices: np.ndarray, transform: np.ndarray | None = None) -> dict:
        """Landmark name -> (3,) position (world if ``transform`` is given)."""
        return self.model.landmark_positions(vertices, transform)


@lru_cache(maxsize=1)
def face_api() -> FaceAPI:
    """The default face model (:func:`face.rig.default_model`, shared and read-only)."""
    return FaceAPI(rig.default_model())


def _phonemes(scene):
    """The scene's timed phonemes (inline list or file) as ``face.speech`` Phonemes."""
    speech = scene.spec["face"]["speech"]
    off = float(speech["offset"])
    if speech["file"]:
        path = Path(speech["file"])
        path = path if path.is_absolute() else scene.base_dir / path
        try:
            items = [(p.start, p.end, p.phoneme) for p in sp.read_phonemes(path)]
        except KinetoscopeError as exc:
            raise scene.error(("face", "speech", "file"), str(exc)) from None
    else:
        items = [(float(a), float(b), str(c)) for a, b, c in speech["phonemes"]]
    if not items:
        return []
    text = "\n".join(f"{a + off:.6f} {b + off:.6f} {c}" for a, b, c in items)
    where = f"{scene.loc.file}:{scene.loc.line(('face', 'speech'))}: face.speech"
    try:
        return sp.parse_phonemes(text, source=where)
    except KinetoscopeError as exc:
        raise SceneError(str(exc)) from None


def face_track(scene, times: np.ndarray, poses: np.ndarray, world: np.ndarray) -> DeformTrack:
    """The face as a :class:`DeformTrack`: (F, V, 3) world positions over the scene's frames.

    The scene's ``face.*`` keys become channels of a :class:`face.channels.FaceTrack` (any face
    control: rig parameters -- angles such as ``jaw_rotation`` in degrees, as everywhere in scene
    files --, action units ``au12``, emotions, ARKit weights, visemes, ``blink``),
    ``face.expression`` adds constant controls, ``face.speech`` the timed phonemes (lip sync),
    ``face.blinks`` / ``face.seed`` the automatic blinks, and ``face.gaze`` a point (or prop) the
    eyes follow (its position is carried into the moving face frame every frame; key
    ``face.gaze_weight`` to fade it in and out). The face then deforms for all frames at once
    and rides on the head through :func:`mount_transforms`.
    """
    api = scene_face(scene)
    from kinematics.curves import Channel, Key

    spec = scene.spec["face"]
    t = np.asarray(times, float)
    channels = {}
    for name, value in spec["expression"].items():
        channels[f"face.{name}"] = Channel([Key(0.0, float(value) * _scale(api, name))])
    for name in scene.face_channel_names():
        channels[name] = scene._channel(name, _scale(api, name))
    mount = mount_transforms(scene.figure, poses)
    if spec["gaze"] is not None:
        target = scene.point_path(spec["gaze"], t, world, poses)           # (F, 3) world
        inv = np.linalg.inv(mount)
        local = np.einsum("fij,fj->fi", inv[:, :3, :3], target) + inv[:, :3, 3]
        if getattr(scene.figure, "surface", None) is not None:
            # on the MakeHuman head the eyes are drawn a little off the rig's: aim from there
            from .makehuman_face import face_on_body
            local = face_on_body(scene.figure, api.model).gaze_target(local)
        for k, axis in enumerate("xyz"):
            channels[f"face.gaze_target_{axis}"] = _sampled(t, local[:, k])
        channels.setdefault("face.gaze_weight", Channel([Key(0.0, 1.0)]))
    try:
        track = channels_mod.FaceTrack(channels, model=api.model, phonemes=_phonemes(scene),
                                       auto_blink=bool(spec["blinks"]), blink_seed=int(spec["seed"]))
        with np.errstate(over="ignore", invalid="ignore"):  # non-finite values raise below
            params = track.params(t)
    except SceneError:
        raise
    except KinetoscopeError as exc:
        raise scene.error(("keys",) if scene.face_channel_names() else ("face",), str(exc)) from None
    local_pts = api.deform(params)
    pts = np.einsum("fij,fvj->fvi", mount[:, :3, :3], local_pts) + mount[:, None, :3, 3]
    track_out = DeformTrack("face", api.faces, pts, api.colors)
    track_out.params = params  # kept for tests and plots
    return track_out


def _scale(api: FaceAPI, name: str) -> float:
    """Degrees in scene files: rig parameters whose unit is radians are converted."""
    key = name.removeprefix("face.")
    info = api.model.param_info.get(key, {})
    return np.pi / 180.0 if info.get("unit") == "rad" else 1.0


def scene_face(scene) -> FaceAPI:
    """The default face, or one built for the scene's ``face.conformation`` (cached)."""
    conf = scene.spec["face"]["conformation"]
    if not conf:
        return face_api()
    try:
        return _conformed(tuple(sorted((k, float(v)) for k, v in conf.items())))
    except KinetoscopeError as exc:
        raise scene.error(("face", "conformation"), str(exc)) from None


@lru_cache(maxsize=4)
def _conformed(conf: tuple) -> FaceAPI:
    values = dict(conf)
    conformation.resolve_conformation(values)  # names and ranges, with the valid choices
    return FaceAPI(freeze_attributes(rig.FaceModel(mesh.build_face(values))))  # cached: read-only


def _sampled(times: np.ndarray, values: np.ndarray):
    """A linear channel through per-frame samples (a moving gaze target)."""
    from kinematics.curves import Channel, Key
    if len(times) == 1:
        return Channel([Key(float(times[0]), float(values[0]))])
    return Channel.from_arrays(np.asarray(times, float), np.asarray(values, float), "linear")
