"""``kinetoscope export SCENE -o OUT.glb|.gltf|.usda|.usdc|.usdz|.html``: the command's work.

Everything the arguments can get wrong (the output extension, ``--face``, ``--interpolation``,
an output place that cannot be written) is checked before the scene is evaluated, so a bad
command fails at once and leaves no file. ``.bvh`` output is :func:`bvh_export`, kept apart for
the BVH writer (``kinematics.bvh``) to connect.
"""

from __future__ import annotations

from pathlib import Path

from kinematics.errors import unknown_name
from kinematics.files import check_writable

from . import FACE_SETS, export_shot, output_format
from .gltf import INTERPOLATIONS
from .sampling import shot_from_scene

__all__ = ["run", "bvh_export"]


def run(args) -> tuple[dict, str]:
    """Export ``args.scene`` to ``args.out``; returns (JSON payload, one line of text)."""
    from kinetoscope.scene import load_scene

    out = Path(args.out)
    kind = output_format(out)
    face = None if args.face == "none" else args.face
    if face is not None and face not in FACE_SETS:
        raise unknown_name("face set", args.face, FACE_SETS + ("none",), where="--face")
    if args.interpolation not in INTERPOLATIONS:
        raise unknown_name("interpolation", args.interpolation, tuple(INTERPOLATIONS),
                           where="--interpolation")
    check_writable(out)
    if kind == "usd":
        from .usd import require_usd
        require_usd()
    scene = load_scene(args.scene)
    if kind == "bvh":  # the body's motion only: BVH has no meshes, faces or cameras
        path = bvh_export(scene, out, args.fps)
        from kinematics import bvh
        frames = bvh.read(path, scale=BVH_METRES_PER_UNIT).n_frames  # what was written reads back
        payload = {"output": str(path), "format": kind, "frames": frames, "unit": "cm",
                   "bytes": path.stat().st_size}
        return payload, f"{path} (bvh, {frames} frames)"
    shot = shot_from_scene(scene, args.fps, face)
    export_shot(shot, out, args.interpolation, getattr(args, "three_url", None))
    frames = int(shot.takes[0].n_frames)
    payload = {"output": str(out), "format": kind, "takes": [t.name for t in shot.takes],
               "frames": frames, "face": face, "interpolation": args.interpolation,
               "bytes": out.stat().st_size}
    if shot.face_residual_m is not None:
        payload["face_fit_max_error_m"] = shot.face_residual_m
    return payload, f"{out} ({kind}, {len(shot.takes)} take(s), {frames} frames)"


def bvh_export(scene, path, fps: float | None = None) -> Path:
    """The human's motion of ``scene`` as BVH: the poses the other formats export, handed to the
    BVH writer of :mod:`kinematics.bvh` (Y-up, centimetres as motion-capture tools expect)."""
    from kinematics import bvh  # the mocap work's reader / writer
    shot = shot_from_scene(scene, fps, None)
    take = shot.takes[0]
    return bvh.write(path, shot.skeleton, take.poses, fps=float(fps or scene.fps),
                     scale=BVH_METRES_PER_UNIT)


#: BVH files are written in centimetres, the unit motion-capture tools and Blender expect.
BVH_METRES_PER_UNIT = 0.01
