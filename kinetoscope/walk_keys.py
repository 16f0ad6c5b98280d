"""Write a walk scene's leg and pelvis keys from the procedural gait (:mod:`figures.gait`).

``python -m kinetoscope.walk_keys data/scenes/walk.yaml`` samples :func:`figures.gait.walk_keys`
(the default :class:`figures.gait.GaitParams`) over one cycle, on top of the scene's other keys
(arms, trunk), and rewrites the gait DOFs' key blocks of the file in place (64 keys a cycle,
Catmull-Rom; angles in degrees, the pelvis's translation as offsets from the base pose, as scene
files key them). The rest of the file, comments included, is kept. The walk's first heel strike
(the right foot, ``t = 0``) is put at ``x0`` (``--x0``, m).
"""

from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

import numpy as np

from figures.gait import GAIT_DOFS, GaitParams, walk_keys
from kinematics.errors import KinetoscopeError, SceneError
from kinematics.files import atomic_path

from .scene import load_scene

__all__ = ["gait_blocks", "rewrite_walk", "main"]


def gait_blocks(scene, params: GaitParams | None = None, x0: float = -2.6) -> tuple[dict, dict]:
    """The YAML text of each gait DOF's key block, ``{dof: text}``, and the gait's info.

    Translations are offsets from the scene's base pose; ``pelvis.tx`` uses ``cycle_offset``
    extrapolation (each cycle advances two steps), the others ``cycle``.
    """
    params = GaitParams() if params is None else params
    sk = scene.figure.skeleton
    base = scene.base_pose()
    keys, info = walk_keys(scene.figure, scene.keyed_poses, params, x0=x0)
    out = {}
    for dof in GAIT_DOFS:
        if dof not in keys:
            continue
        t, v = keys[dof]
        i = sk.dof_index(dof)
        if sk.dof_is_translation[i]:
            vals, nd = v - base[i], 4
        else:
            vals, nd = np.degrees(v), 2
        ext = "cycle_offset" if dof == "pelvis.tx" else "cycle"
        body = ", ".join(f"[{round(float(a), 5):g}, {round(float(b), nd) + 0.0:g}, catmull_rom]" for a, b in zip(t, vals))
        out[dof] = f"  {dof}:\n    extrapolation: {ext}\n    keys: [{body}]\n"
    return out, info


def rewrite_walk(path, params: GaitParams | None = None, x0: float = -2.6) -> dict:
    """Rewrite the gait DOFs' key blocks of the scene file ``path`` (atomic write); a DOF the
    file does not key yet is added at the end of ``keys:``. Returns the gait's info."""
    path = Path(path)
    scene = load_scene(path)
    blocks, info = gait_blocks(scene, params, x0)
    text = path.read_text()
    if not re.search(r"^keys:\s*$", text, flags=re.MULTILINE):
        raise SceneError(f"{path}: no top-level 'keys:' block to write the gait into")
    for dof, block in blocks.items():
        # a block: the "  dof:" line and the lines indented deeper (or comments) after it
        pat = re.compile(rf"^  {re.escape(dof)}:.*\n(?:(?:    .*|\s*)\n)*?(?=^  \S|^\S|\Z)", flags=re.MULTILINE)
        if pat.search(text):
            text = pat.sub(lambda _m, block=block: block, text, count=1)
        else:
            m = re.search(r"^keys:\s*\n(?:  .*\n)*", text, flags=re.MULTILINE)
            text = text[:m.end()] + block + text[m.end():]
    with atomic_path(path, verify=False) as tmp:
        Path(tmp).write_text(text)
        load_scene(tmp)  # it still reads (before the rename: a scene that does not is not written)
    return info


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m kinetoscope.walk_keys", description=__doc__.splitlines()[0])
    ap.add_argument("scene")
    ap.add_argument("--x0", type=float, default=-2.6, help="the right ankle's x at the first heel strike, m")
    a = ap.parse_args(argv)
    try:
        info = rewrite_walk(a.scene, GaitParams(), a.x0)
    except KinetoscopeError as e:  # bad input: one line, exit 2 (as the CLI)
        print(f"walk_keys: {e}", file=sys.stderr)
        return 2
    print(f"{a.scene}: gait keys written (foot IK error {1e3 * info['ik_error_m']:.2f} mm, "
          f"stance knee at least {np.degrees(info['knee_min']):.1f} deg)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
