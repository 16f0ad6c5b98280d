"""A MakeHuman person on the engine's joint tree: morphed mesh, fitted skeleton, skinned surface.

>>> from figures.makehuman import body
>>> b = body.build_body(height=1.75, sex="female", age=25, build="muscled")
>>> round(b.stature, 6), b.skin.n_vertices
(1.75, 13380)

The mesh is placed with its soles on the floor (z = 0) and the pelvis (between the hip joints)
above the origin; :attr:`Body.bind_pose` (the mesh's A-pose in our joint angles) gives the mesh
back exactly, the zero pose is the engine's rest pose (arms down).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from figures.skin import Skin

from . import data, fit, morph

__all__ = ["Body", "build_body", "SURFACE_METHOD", "place"]

#: Skinning used to draw the figure: dual quaternions keep the volume at the shoulder, elbow and
#: knee where linear blending collapses it (docs/makehuman.md shows both).
SURFACE_METHOD = "dqs"


@dataclass(frozen=True, eq=False)
class Body:
    """A fitted, skinned MakeHuman person.

    Attributes
    ----------
    skeleton : Skeleton
        The human joint tree, offsets from this body's joint cubes.
    bind_pose : ndarray (D,)
        Radians; the pose whose skin is the morphed mesh exactly (MakeHuman's A-pose).
    skin : figures.skin.Skin
        Body surface (13,380 vertices, triangulated quads) with four merged weights per vertex.
    vertices : ndarray (N, 3)
        All placed vertices of the morphed mesh in the bind pose (body first, then joint cubes
        and eye helpers), metres.
    macros : morph.Macros
    height_modifier, scale : float
        The MakeHuman height modifier used and the uniform scale that met the stature.
    offset : ndarray (3,)
        Translation that placed the morphed mesh (after the unit change and the scale).
    eye_centres : dict of str to ndarray (3,)
        ``"left"`` / ``"right"`` eyeball centres in the bind pose (world).
    """

    skeleton: object
    bind_pose: np.ndarray
    skin: Skin
    vertices: np.ndarray
    macros: morph.Macros
    height_modifier: float
    scale: float
    offset: np.ndarray
    eye_centres: dict

    @property
    def faces(self) -> np.ndarray:
        """Skin triangles (T, 3)."""
        return self.skin.faces

    @property
    def stature(self) -> float:
        """Crown-to-sole height of the body (m)."""
        z = self.skin.vertices[:, 2]
        return float(z.max() - z.min())

    def deform(self, world_transforms, method: str | None = None) -> np.ndarray:
        """Skin vertices (F, V, 3) or (V, 3) for joint world transforms (``skeleton.fk``)."""
        return self.skin.deform(world_transforms, method or SURFACE_METHOD)

    def deform_poses(self, poses, method: str | None = None) -> np.ndarray:
        """Skin vertices for poses (F, D) or (D,) in ``skeleton.dofs`` order (radians)."""
        return self.deform(self.skeleton.fk(np.asarray(poses, dtype=float)), method)


def place(assets: data.Assets, vertices: np.ndarray) -> np.ndarray:
    """Translation (3,) putting the soles on z = 0 and the pelvis above the origin."""
    c = fit.joint_centres(assets, vertices)
    return np.array([-c["pelvis"][0], -c["pelvis"][1], -vertices[:assets.n_body, 2].min()])


def _sites(assets, v, centres, joints, order, hands: bool = False) -> dict[str, tuple[str, np.ndarray]]:
    pos = assets.joint_positions(v)
    tail = dict(zip(assets.bones, assets.bone_tail))
    head = dict(zip(assets.bones, assets.bone_head))
    body = v[:assets.n_body]
    dom = joints[:, 0]
    out = {}
    order = list(order)
    for s, c in (("left", "L"), ("right", "R")):
        wrist = centres[f"{s}_wrist"]
        bases = np.mean([pos[head[f"finger{k}-1.{c}"]] for k in (2, 3, 4, 5)], axis=0)
        out[f"{s}_hand"] = (f"{s}_wrist", wrist + 0.5 * (bases - wrist))
        out[f"{s}_fingertip"] = (f"{s}_middle_dip" if hands else f"{s}_wrist", pos[tail[f"finger3-3.{c}"]])
        if hands:  # the digits' tip sites (figures.hand_tree), at the last bones' tails
            for k, d in enumerate(("thumb", "index", "middle", "ring", "little"), start=1):
                last = "ip" if d == "thumb" else "dip"
                out[f"{s}_{d}_tip"] = (f"{s}_{d}_{last}", pos[tail[f"finger{k}-3.{c}"]])
        ank, toe = centres[f"{s}_ankle"], centres[f"{s}_toe"]
        foot = body[(dom == order.index(f"{s}_ankle")) | (dom == order.index(f"{s}_toe"))]
        out[f"{s}_heel"] = (f"{s}_ankle", np.array([foot[:, 0].min(), ank[1], 0.0]))
        out[f"{s}_toe_tip"] = (f"{s}_toe", np.array([foot[:, 0].max(), toe[1], 0.0]))
        out[f"{s}_sole"] = (f"{s}_ankle", np.array([ank[0], ank[1], 0.0]))
        out[f"{s}_eye"] = ("head", v[assets.eyes[s]].mean(axis=0))
    head_pts = body[dom == order.index("head")]
    hc = centres["head"]
    out["head_top"] = ("head", np.array([hc[0], 0.0, body[:, 2].max()]))
    out["head_centre"] = ("head", np.array([head_pts[:, 0].mean(), 0.0, 0.5 * (out["left_eye"][1][2] + hc[2])
                                            + 0.25 * (body[:, 2].max() - hc[2])]))
    out["face_mount"] = ("head", hc.copy())
    out["pelvis_centre"] = ("pelvis", centres["pelvis"].copy())
    return out


@lru_cache(maxsize=16)
def _build(height: float | None, sex: float, age: float, build: str, hands: bool = False) -> Body:
    from figures.joint_tree import (
        build_skeleton,  # the template joint tree (DOFs, limits)
    )

    assets = data.load()
    m = morph.macros(sex, age, build)
    v, hmod, scale = morph.morph(assets, m, height)
    offset = place(assets, v)
    v = v + offset
    v.flags.writeable = False
    template = build_skeleton(1.75 if height is None else height, hands=hands)
    names = template.joint_names
    joints, weights = fit.merge_weights(assets, names)
    centres = fit.joint_centres(assets, v)
    sites = _sites(assets, v, centres, joints, names, hands)
    skel, bind_pose = fit.fit_skeleton(template, centres, sites)
    skel = fit.with_hand_axes(skel)
    bind = skel.fk(bind_pose)
    tris = assets.triangles()
    rest = np.ascontiguousarray(v[:assets.n_body])
    skin = Skin(vertices=rest, faces=tris, joints=joints, weights=weights, bind=bind,
                joint_names=tuple(names), skeleton=skel)
    # straightening the legs lowers the soles a few millimetres: the zero pose stands the
    # figure on the floor again (the bind pose keeps the mesh's own height, so it stays exact)
    lift = -float(skin.deform(skel.fk(skel.defaults), SURFACE_METHOD)[:, 2].min())
    if lift:
        skel = fit.with_root_height(skel, float(skel.defaults[skel.dof_index("pelvis.tz")]) + lift)
        skin = Skin(vertices=rest, faces=tris, joints=joints, weights=weights, bind=bind,
                    joint_names=tuple(names), skeleton=skel)
    eyes = {s: v[assets.eyes[s]].mean(axis=0) for s in ("left", "right")}
    return Body(skel, bind_pose, skin, v, m, hmod, scale, offset, eyes)


def build_body(height: float | None = 1.75, sex="male", age: float = 25.0, build: str = "average",
               hands: bool = False) -> Body:
    """A MakeHuman person of a stature (m), sex, age (years) and build, fitted and skinned (cached).

    ``height=None`` keeps the morphed mesh's own size (no height target, scale 1): with the
    average build that is the base mesh itself, after the unit change.

    Raises
    ------
    UnknownNameError
        Unknown sex or build.
    LimitError
        Height outside 0.3-3 m or age outside 10-90 years.
    """
    from figures.anthropometry import check_body

    h = None if height is None else check_body(height, 70.0)[0]
    m = morph.macros(sex, age, build)  # validates before the cache sees the arguments
    return _build(h, m.sex, m.age, build, bool(hands))
