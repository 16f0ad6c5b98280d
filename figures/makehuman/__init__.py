"""The MakeHuman body (CC0 assets) on the engine's joint tree.

Modules, one job each:

``readers``
    Readers for MakeHuman's files: OBJ groups (``body``, helpers, ``joint-*`` cubes),
    ``.mhskel``, ``.mhw``, ``.target``, ``modeling_modifiers.json`` (errors name file and line).
``build_data``
    ``python -m figures.makehuman.build_data SOURCE`` -> ``data/makehuman/makehuman.npz``.
``data``
    The shipped archive in metres, Z up, facing +X (the one unit change).
``morph``
    Sex, age, muscle and weight blended as MakeHuman's macro modifiers do; stature.
``fit``
    Joint centres from the joint cubes, our joint tree on them, the bind (A-) pose, merged weights.
``body``
    :func:`build_body`: a morphed, fitted, skinned person (:class:`Body`).
``mass``, ``figure``
    Segment masses and inertias from the mesh volume; the :class:`figures.human.Figure`
    (``human.build(..., surface="makehuman")``).
``measure``
    Tape girths (waist, thigh, upper arm).

The face is not here (``figures`` does not import ``face``): ``kinetoscope.makehuman_face`` puts
it on the head. User guide: ``docs/makehuman.md``.
"""
