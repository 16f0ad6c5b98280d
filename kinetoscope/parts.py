"""Adapters to the other packages (figures, face, kinematics.ik, dynamics).

The application composes parts written separately. Each adapter here imports its part lazily and
turns a missing or incomplete part into a clear :class:`MissingPartError`, so that the demo can
render whatever exists and the CLI can say what is missing instead of failing with an
ImportError deep in a traceback.
"""

from __future__ import annotations

import importlib
from functools import lru_cache

import numpy as np

from kinematics.errors import KinetoscopeError

from .animation import RigidPart

__all__ = ["MissingPartError", "require", "available", "build_figure", "rigid_parts",
           "stick_parts", "skin_track", "surface_for", "FIGURE_COLOR"]

FIGURE_COLOR = (0.88, 0.70, 0.55)


class MissingPartError(RuntimeError):
    """A part of Kinetoscope (module or function) that this installation does not provide.

    Not a bad-input error: the CLI reports it as an internal error (exit status 1).
    """


def require(module: str, *names: str):
    """Import ``module`` and check it has ``names``; return the module.

    Raises
    ------
    MissingPartError
        Naming the module / attribute that is missing.
    """
    try:
        mod = importlib.import_module(module)
    except ImportError as exc:
        raise MissingPartError(f"{module} is not available ({exc})") from None
    missing = [n for n in names if not hasattr(mod, n)]
    if missing:
        raise MissingPartError(f"{module} has no {', '.join(missing)}")
    return mod


def available(module: str, *names: str) -> bool:
    """Whether :func:`require` would succeed."""
    try:
        require(module, *names)
    except MissingPartError:
        return False
    except Exception:  # noqa: BLE001 - a part that fails to import is not available
        return False
    return True


@lru_cache(maxsize=8)
def build_figure(height: float = 1.75, mass: float = 70.0, build: str = "average", surface: str | None = None):
    """``figures.human.build(...)`` (cached: figures are immutable once built).

    ``surface="makehuman"`` gives the MakeHuman body (what ``representation: surface`` draws).
    """
    human = require("figures.human", "build")
    if surface is None:
        return human.build(height=height, mass=mass, build=build)
    return human.build(height=height, mass=mass, build=build, surface=surface)


def surface_for(representation: str) -> str | None:
    """The ``surface=`` a figure drawn as ``representation`` is built with."""
    return "makehuman" if representation == "surface" else None


def _segment_meshes(figure, representation: str) -> dict:
    geometry = require("figures.geometry", "volume_meshes", "stick_meshes")
    if representation == "stick":
        return geometry.stick_meshes(figure)
    return geometry.volume_meshes(figure, style="auto", detail=3)


def rigid_parts(figure, representation: str = "volume", color=FIGURE_COLOR,
                joint_color=(0.22, 0.28, 0.31)) -> list[RigidPart]:
    """The figure as meshes carried by joints (stick or volume), for the renderer.

    Parameters
    ----------
    figure : Figure
    representation : {"stick", "volume"}
    color, joint_color : RGB tuples
        Body colour; the stick figure uses ``joint_color``.

    Returns
    -------
    list of RigidPart
    """
    if representation not in ("stick", "volume"):
        raise KinetoscopeError(f"representation {representation!r} has no rigid parts; valid: "
                               "stick, volume")
    meshes = _segment_meshes(figure, representation)
    col = tuple(joint_color) if representation == "stick" else tuple(color)
    out = []
    for name, seg in meshes.items():
        out.append(RigidPart(name, int(seg.joint_index), np.asarray(seg.mesh.vertices, float),
                             np.asarray(seg.mesh.faces, np.int64), _shade(name, col)))
    return out


def stick_parts(figure, color=(0.22, 0.28, 0.31)) -> list[RigidPart]:
    """The stick figure (balls and tubes)."""
    return rigid_parts(figure, "stick", joint_color=color)


def _shade(name: str, color) -> tuple:
    # Left limbs a touch darker than right ones so that crossing limbs stay readable.
    c = np.asarray(color, float)
    if name.startswith("left_"):
        c = c * 0.88
    return tuple(float(v) for v in np.clip(c, 0, 1))


def skin_track(figure, poses: np.ndarray, color=FIGURE_COLOR):
    """The continuous skin (``figures.skin``) deformed for every pose.

    Returns
    -------
    faces : ndarray (K, 3)
    points : ndarray (F, V, 3)
    """
    body = getattr(figure, "surface", None)
    if body is not None:  # the MakeHuman body (figures.makehuman), skinned with its own method
        world = figure.skeleton.fk(np.atleast_2d(poses))
        return np.asarray(body.faces, np.int64), np.asarray(body.deform(world), float).reshape(len(world), -1, 3)
    skin = require("figures.skin")
    build = getattr(skin, "build_skin", None) or getattr(skin, "build", None) or getattr(skin, "Skin", None)
    if build is None:
        raise MissingPartError("figures.skin has no build_skin / build / Skin")
    model = build(figure)
    world = figure.skeleton.fk(np.atleast_2d(poses))
    if hasattr(model, "deform"):
        pts = model.deform(world)
    elif hasattr(skin, "deform"):
        pts = skin.deform(model, world)
    else:
        raise MissingPartError("figures.skin has no deform")
    faces = np.asarray(getattr(model, "faces", None) if getattr(model, "faces", None) is not None
                       else model.mesh.faces, np.int64)
    return faces, np.asarray(pts, float).reshape(len(world), -1, 3)
