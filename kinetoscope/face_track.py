"""The face on the head: keyed face controls, speech and blinks, deformed per frame and mounted.

The face package builds its mesh in the face-mount frame (INTERFACES.md: chin near z = 0, eyes at
z ≈ 0.066 H, head top at z ≈ 0.130 H for H = 1.75 m). Here the face's controls are evaluated over
time, deformed for every frame at once, then carried into the world by the ``face_mount`` site's
transform scaled by ``H / 1.75``::

    world_points[f] = S(H / 1.75) applied in the mount frame, then mount_transform[f]

:func:`face_api` adapts whatever the ``face`` package exposes to the few calls used here and
raises :class:`kinetoscope.parts.MissingPartError` if it does not provide them yet.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

import numpy as np

from kinematics.errors import KinetoscopeError

from . import parts
from .animation import DeformTrack

__all__ = ["face_api", "face_track", "mount_transforms", "FaceAPI", "preset_values"]

REFERENCE_HEIGHT = 1.75


def mount_transforms(figure, poses: np.ndarray) -> np.ndarray:
    """World transforms (F, 4, 4) of the face frame: the face_mount site, scaled by H / 1.75."""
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
        """``action_units``, ``visemes``, ``emotions``, ``parameters`` name lists."""
        out = {"action_units": [], "visemes": [], "emotions": [],
               "parameters": list(self.model.param_names)}
        facs = _optional("face.facs")
        if facs is not None:
            out["action_units"] = [str(a) for a in _first_attr(facs, ("ACTION_UNITS", "AU_NUMBERS", "AUS"), ())]
            out["emotions"] = list(_first_attr(facs, ("EMOTIONS",), ()))
        for modname in ("face.speech", "face.visemes"):
            sp = _optional(modname)
            if sp is not None:
                out["visemes"] = list(_first_attr(sp, ("VISEMES", "OCULUS_VISEMES"), ()))
                break
        emo = _optional("face.emotions")
        if emo is not None and not out["emotions"]:
            out["emotions"] = list(_first_attr(emo, ("EMOTIONS",), ()))
        return out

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


def _optional(name: str):
    try:
        return importlib.import_module(name)
    except ImportError:
        return None


def _first_attr(mod, names, default):
    for n in names:
        if hasattr(mod, n):
            return getattr(mod, n)
    return default


@lru_cache(maxsize=1)
def face_api() -> FaceAPI:
    """Adapter over the ``face`` package (the default face model, built once and cached).

    Raises
    ------
    MissingPartError
        If the face package does not provide ``face.rig.default_model``.
    """
    rig = parts.require("face.rig", "default_model")
    return FaceAPI(rig.default_model())


def face_track(scene, times: np.ndarray, poses: np.ndarray, world: np.ndarray) -> DeformTrack | None:
    """The face as a :class:`DeformTrack`: (F, V, 3) world positions over the scene's frames.

    Controls are evaluated in this order, later ones overriding earlier ones for the same
    parameter: ``face.expression`` (static values), then keyed ``face.<param>`` channels.
    Values are clipped to each parameter's range by the face model.
    """
    api = face_api()
    spec = scene.spec["face"]
    n = len(times)
    static = {k: v for k, v in spec["expression"].items() if not isinstance(v, str)}
    try:
        params = api.frames(n, static)
    except KinetoscopeError as exc:
        raise scene.error(("face", "expression"), str(exc)) from None
    for name in scene.face_channel_names():
        try:
            col = api.param_index(name)
        except KinetoscopeError as exc:
            raise scene.error(("keys", name), str(exc)) from None
        params[:, col] = scene._channel(name)(times)
    local = api.deform(params)
    mount = mount_transforms(scene.figure, poses)
    pts = np.einsum("fij,fvj->fvi", mount[:, :3, :3], local) + mount[:, None, :3, 3]
    return DeformTrack("face", api.faces, pts, api.colors)


def preset_values(kind: str, name: str, intensity: float = 1.0) -> dict[str, float]:
    """Face parameter values of an expression (emotion), a FACS string or a viseme.

    Parameters
    ----------
    kind : {"expression", "au", "viseme"}
    name : str
        ``happiness`` / ``'1+2+5B+26'`` / ``aa``.
    intensity : float
        0..1 (expressions).

    Returns
    -------
    dict of str to float
        Parameter name -> value.

    Raises
    ------
    MissingPartError
        If the face package does not provide that vocabulary.
    UnknownNameError
        For an unknown name (from the face package, with the valid names).
    """
    api = face_api()
    fn = _preset_function(kind)
    out = fn(name, intensity) if kind == "expression" else fn(name)
    values = getattr(out, "values", out)
    if isinstance(values, np.ndarray):
        names = api.model.param_names
        return {n: float(v) for n, v in zip(names, values) if v != api.model.defaults[names.index(n)]}
    return {str(k): float(v) for k, v in dict(values).items()}


def _preset_function(kind: str):
    candidates = {
        "expression": [("face.emotions", "emotion_params"), ("face.emotions", "expression"),
                       ("face.facs", "emotion_params"), ("face.facs", "emotion")],
        "au": [("face.facs", "au_params"), ("face.facs", "facs_params"), ("face.facs", "parse_params")],
        "viseme": [("face.speech", "viseme_params"), ("face.visemes", "viseme_params"),
                   ("face.speech", "viseme")],
    }[kind]
    for mod_name, attr in candidates:
        mod = _optional(mod_name)
        if mod is not None and callable(getattr(mod, attr, None)):
            return getattr(mod, attr)
    raise parts.MissingPartError(f"the face package provides no {kind} presets yet")
