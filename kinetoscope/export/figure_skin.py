"""The skin an export carries for a figure: the MakeHuman body's own mesh, or the volume skin.

A figure built with a MakeHuman surface (``human.build(..., sex=...)`` or ``representation:
surface``) exports that body: its 13,380 vertices in the mesh's bind (A-) pose, its merged weights
(at most four per vertex, rows summing to 1) on the fitted skeleton, and the bind transforms
``skeleton.fk(bind_pose)``, so the glTF's inverse bind matrices bring the A-pose mesh onto the
joints' rest transforms (the zero pose: arms down). Any other figure gets the marching-cubes skin
of its segment volumes (:func:`figures.skin.build_skin`).
"""

from __future__ import annotations

__all__ = ["figure_skin"]


def figure_skin(figure):
    """The :class:`figures.skin.Skin` to export for ``figure`` (see the module docstring)."""
    body = getattr(figure, "surface", None)
    skin = getattr(body, "skin", None)
    if skin is not None and skin.skeleton is not None and \
            tuple(skin.joint_names) == tuple(figure.skeleton.joint_names):
        return skin
    from figures.skin import build_skin

    return build_skin(figure)
