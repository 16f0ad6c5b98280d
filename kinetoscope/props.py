"""Scene props as placed triangle meshes: boxes, spheres, cylinders and mesh files (trimesh).

Boxes and cylinders stand on their ``position`` (it is the centre of the bottom face), spheres are
centred on it, mesh files are placed with their bounding box's bottom centre on it. A prop's
``top`` (centre of the top face) and ``center`` are what IK targets, look-at and cameras aim at
(``cup`` means the centre, ``cup.top`` the top).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh

from kinematics.errors import SceneError

from .animation import Prop

__all__ = ["build_prop", "prop_point"]


def _rotation(deg) -> np.ndarray:
    from scipy.spatial.transform import Rotation
    return Rotation.from_euler("XYZ", deg, degrees=True).as_matrix()


def build_prop(spec: dict, base_dir: Path, where: str) -> Prop:
    """A placed :class:`~kinetoscope.animation.Prop` from a validated ``props[i]`` entry.

    Parameters
    ----------
    spec : dict
        The normalised prop fields (see the scene schema).
    base_dir : Path
        Folder mesh files are relative to (the scene's).
    where : str
        ``"file:line: props[i]"`` for error messages.

    Raises
    ------
    SceneError
        A mesh file that cannot be read.
    """
    kind = spec["type"]
    if kind == "box":
        size = np.asarray(spec["size"], float)
        mesh = trimesh.creation.box(extents=size)
        mesh.apply_translation([0, 0, size[2] / 2])
    elif kind == "cylinder":
        mesh = trimesh.creation.cylinder(radius=spec["radius"], height=spec["height"], sections=48)
        mesh.apply_translation([0, 0, spec["height"] / 2])
    elif kind == "sphere":
        mesh = trimesh.creation.icosphere(subdivisions=3, radius=spec["radius"])
    else:
        path = Path(spec["file"])
        if not path.is_absolute():
            path = base_dir / path
        try:
            mesh = trimesh.load(path, force="mesh")
        except Exception as exc:  # noqa: BLE001 - trimesh raises many kinds
            raise SceneError(f"{where}.file: cannot read mesh {str(path)!r} ({exc})") from None
        if len(mesh.faces) == 0:
            raise SceneError(f"{where}.file: {str(path)!r} holds no triangles")
        mesh.apply_scale(spec["scale"])
        lo, hi = mesh.bounds
        mesh.apply_translation([-(lo[0] + hi[0]) / 2, -(lo[1] + hi[1]) / 2, -lo[2]])
    rot = _rotation(spec["rotation"])
    pos = np.asarray(spec["position"], float)
    verts = np.asarray(mesh.vertices, float) @ rot.T + pos
    lo, hi = verts.min(axis=0), verts.max(axis=0)
    top = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2]])
    return Prop(spec["name"] or kind, verts, np.asarray(mesh.faces, np.int64),
                tuple(spec["color"]), top)


def prop_point(props: dict, name: str) -> np.ndarray | None:
    """The point named ``name`` (``cup`` = centre, ``cup.top`` = top centre), or None."""
    base, _, which = name.partition(".")
    prop = props.get(base)
    if prop is None or which not in ("", "top", "center"):
        return None
    if which == "top":
        return prop.top.copy()
    lo, hi = prop.vertices.min(axis=0), prop.vertices.max(axis=0)
    return (lo + hi) / 2
