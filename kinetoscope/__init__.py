"""The application: scene files, the pyvista viewer and renderer, plots and the ``kinetoscope`` CLI.

Modules
-------
cli
    The ``kinetoscope`` command (``main(argv) -> exit status``).
scene_schema, scene
    The YAML scene format (validation with file / line / field errors) and its evaluation into
    animations (keys, pose keys, IK over time, the face, physics, camera, aids).
animation
    What the renderer draws: per-frame transforms and points.
render, camera, stills, viewer
    Off-screen rendering to PNG / GIF / MP4, camera paths, single-pose pictures, the interactive
    window and the Jupyter path.
bodies, scene_ik, face_track, physics, props
    The figure's meshes and skin, IK over time (``kinematics.ik`` / ``figures.reach``), the face
    on the head (``face``), scenes through MuJoCo (``dynamics``) and trimesh props.
plots
    Motion curves, P-curves, velocity, keyframed-vs-physics and workspace plots (matplotlib).
demo, readme_images
    ``kinetoscope demo`` and the README's pictures.
"""

from importlib.metadata import PackageNotFoundError as _NotInstalled
from importlib.metadata import version as _version

try:  # the one version string is pyproject.toml's; the installed metadata carries it
    __version__ = _version("kinetoscope")
except _NotInstalled:  # a bare checkout on sys.path, never installed
    __version__ = "unknown"
