"""The skin (and face) an export carries for a figure: the MakeHuman body's own mesh, or the
volume skin.

A figure built with a MakeHuman surface (``human.build(..., sex=...)`` or ``representation:
surface``) exports that body: its 13,380 vertices in the mesh's bind (A-) pose, its merged weights
(at most four per vertex, rows summing to 1) on the fitted skeleton, and the bind transforms
``skeleton.fk(bind_pose)``, so the glTF's inverse bind matrices bring the A-pose mesh onto the
joints' rest transforms (the zero pose: arms down). Any other figure gets the marching-cubes skin
of its segment volumes (:func:`figures.skin.build_skin`).

The face on a MakeHuman figure (:func:`body_face`) is what the renderer draws on it
(:mod:`kinetoscope.makehuman_face`, transfer mode): the rig's eyes, lids, teeth and tongue only
(MakeHuman's own head is the skin), placed by the per-axis fit onto the head and each eye moved
onto MakeHuman's eyeball. So that the glTF node needs no non-uniform scale, the fit is baked into
the vertices: the face node sits at the head joint with the identity transform, its neutral is
the head-frame points of the parts, and each morph target is the rig's displacement scaled per
axis (the morph weights are the same).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

__all__ = ["figure_skin", "sampling_representation", "body_face"]


def sampling_representation(scene) -> str:
    """The representation a scene is sampled in for export: ``"surface"`` when it draws the
    MakeHuman body (so the exported figure is that body, with its fitted skeleton), else
    ``"stick"`` (the cheapest: the export builds its own skin)."""
    from figures.representations import representation

    rep = representation(scene.spec["figure"]["representation"], where="representation")
    return "surface" if rep == "surface" else "stick"


def figure_skin(figure):
    """The :class:`figures.skin.Skin` to export for ``figure`` (see the module docstring)."""
    body = getattr(figure, "surface", None)
    skin = getattr(body, "skin", None)
    if skin is not None and skin.skeleton is not None and \
            tuple(skin.joint_names) == tuple(figure.skeleton.joint_names):
        return skin
    from figures.skin import build_skin

    return build_skin(figure)


def body_face(face, figure, model):
    """``face`` (:class:`~.sampling.FaceMorphs`, rig frame) as drawn on ``figure``'s MakeHuman
    head, in the head joint's frame (see the module docstring); ``face`` itself for other
    figures or None."""
    from kinetoscope.makehuman_face import face_on_body

    fob = None if face is None else face_on_body(figure, model)
    if fob is None:
        return face
    sk = figure.skeleton
    body = figure.surface
    head = sk.joint_index(face.joint)
    bind = sk.fk(body.bind_pose[None])
    drawn = fob.parts_points(np.asarray(face.neutral, float)[None], bind)[0]   # world, bind pose
    r, c = bind[0, head, :3, :3], bind[0, head, :3, 3]
    neutral = (drawn - c) @ r                                                   # head frame
    return replace(face, neutral=neutral, faces=np.asarray(fob.parts_faces, np.int64),
                   targets=np.asarray(face.targets, float) * fob.vertex_scale, mount=np.eye(4))
