"""Motion files at the command line and in scenes: ``kinetoscope convert``, ``kinetoscope info IN.bvh``,
and a scene's ``motion:`` clip.

``convert IN.bvh OUT.bvh|OUT.yaml [--retarget cmu|mixamo|kinect|MAP.yaml] [--in-place] [--fit]``

* without ``--retarget``: the BVH is read and written again (normalised: one channel layout per
  joint as in the file, ``--out-scale`` units);
* with ``--retarget``: the motion is retargeted onto the human (:mod:`figures.retarget`) and
  written as a BVH of the human's skeleton, or as a scene YAML whose ``keys`` play it
  (degrees, one key per output frame, linear in between), ready for ``kinetoscope render``.

A scene's ``motion: {file: walk.bvh, retarget: cmu}`` plays a motion file on the scene's figure
(retargeted with its height), as its base motion: per-DOF keys, IK and the face go on top.
"""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from kinematics import bvh
from kinematics.clip import LOOP_MODES
from kinematics.errors import KinetoscopeError, unknown_name
from kinematics.files import atomic_path

__all__ = ["convert", "motion_info", "motion_info_text", "scene_motion", "retargeted_keys", "OUTPUT_SUFFIXES"]

OUTPUT_SUFFIXES = (".bvh", ".yaml", ".yml")


def _read(path, scale: float):
    p = Path(path)
    if p.suffix.lower() != ".bvh":
        raise KinetoscopeError(f"{str(p)!r}: not a motion file this reads (suffix {p.suffix!r}); valid: .bvh")
    return bvh.read(p, scale=scale)


def motion_info(path, scale: float = 1.0) -> dict:
    """Joints, channel orders, frames, fps and units of a BVH file (plain data)."""
    return _read(path, scale).summary()


def motion_info_text(info: dict) -> str:
    """The human-readable form of :func:`motion_info`."""
    lines = [f"{info['file']}",
             f"  {info['joints']} joints, {info['end_sites']} end sites, {info['channels']} channels",
             (f"  {info['frames']} frames at {info['fps']:.6g} fps ({info['duration']:.3f} s, frame time "
              f"{info['frame_time']:.6g} s)"),
             (f"  units: {info['scale_m_per_unit']:g} m per file unit; rest-pose height "
              f"{info['height_m']:.4g} m"),
             "  rotation orders: " + ", ".join(f"{k} x{v}" for k, v in info["rotation_orders"].items())]
    lines.append("  joints:")
    lines += [f"    {j}: {c}" for j, c in info["joint_channels"].items()]
    return "\n".join(lines)


def retargeted_keys(out, fps: float | None = None, precision: int = 6) -> dict:
    """Scene ``keys`` (degrees; pelvis translations as offsets from the rest pose) of a retarget."""
    sk = out.figure.skeleton
    t = out.times
    q = out.poses
    if fps is not None and fps > 0 and abs(fps - out.fps) > 1e-9:
        t_new = np.arange(0.0, t[-1] + 1e-9, 1.0 / fps)
        q = out.clip.sample(times=t_new)
        t = t_new
    keys = {}
    for i, name in enumerate(sk.dofs):
        col = q[:, i] - sk.defaults[i] if sk.dof_is_translation[i] else np.degrees(q[:, i])
        if np.ptp(col) < 1e-9 and abs(col[0]) < 1e-9:
            continue  # a DOF that never moves from rest needs no channel
        keys[name] = [[round(float(a), 6), round(float(b), precision), "linear"] for a, b in zip(t, col)]
    return keys


def _write_yaml(path: Path, out, fps, src: Path, retarget: str) -> None:
    import yaml

    sk = out.figure.skeleton
    doc = {
        "name": src.stem,
        "description": f"{src.name} retargeted onto the human ({retarget} map)",
        "fps": int(round(fps or min(out.fps, 60.0))),
        "figure": {"height": round(float(out.figure.height), 4)},
        "camera": {"type": "follow", "joint": "pelvis"} if np.ptp(out.poses[:, sk.dof_index("pelvis.tx")]) > 1.0
        else {"type": "fixed"},
        "keys": retargeted_keys(out, fps or min(out.fps, 60.0)),
    }
    text = ("# written by kinetoscope convert: one key per frame, linear in between\n"
            + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None, width=1000))
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def convert(args) -> SimpleNamespace:
    """The ``convert`` command: returns ``payload`` (JSON) and ``text``."""
    src, dst = Path(args.input), Path(args.output)
    if dst.suffix.lower() not in OUTPUT_SUFFIXES:
        raise KinetoscopeError(f"output {str(dst)!r}: suffix {dst.suffix!r} is not one of "
                               + ", ".join(OUTPUT_SUFFIXES))
    motion = _read(src, args.scale)
    if args.retarget is None:
        if dst.suffix.lower() != ".bvh":
            raise KinetoscopeError("convert: a YAML scene needs --retarget (the keys drive the human)")
        bvh.write(dst, motion.skeleton, motion.poses, frame_time=motion.frame_time, scale=args.out_scale,
                  names=motion.file_names)
        payload = {"output": str(dst), "frames": motion.n_frames, "fps": motion.fps, "retarget": None}
        return SimpleNamespace(payload=payload, text=str(dst))
    from figures.retarget import retarget

    out = retarget(motion, args.retarget, fit=args.fit, height=args.height, rom=args.rom,
                   root="in_place" if args.in_place else "keep")
    if dst.suffix.lower() == ".bvh":
        bvh.write(dst, out.figure.skeleton, out.poses, fps=out.fps, scale=args.out_scale)
    else:
        _write_yaml(dst, out, args.fps, src, str(args.retarget))
    rep = out.report
    payload = {"output": str(dst), "frames": int(out.poses.shape[0]), "fps": out.fps, "retarget": str(args.retarget),
               "reference": rep["reference"], "rom_policy": rep["rom_policy"],
               "out_of_range": {k: v["frames"] for k, v in rep["rom"].items()},
               "foot_slide_m": rep["foot_slide_m"], "contacts": rep["contacts"],
               "direction_error_deg": rep["direction_error_deg"], "unmapped": rep["unmapped"]}
    worst = max(rep["direction_error_deg"].items(), key=lambda kv: kv[1], default=("-", 0.0))
    text = (f"{dst}\n  {out.poses.shape[0]} frames at {out.fps:.6g} fps; reference pose {rep['reference']}; "
            f"{len(rep['rom'])} DOFs left their range ({rep['rom_policy']}); feet held, slide "
            f"{rep['foot_slide_m'] * 1000:.1f} mm; largest bone direction error {worst[1]:.2f} deg ({worst[0]})")
    return SimpleNamespace(payload=payload, text=text)


def scene_motion(spec: dict, figure, base_dir: Path):
    """The Motion of a scene's ``motion:`` block on the scene's figure.

    ``spec``: ``file`` (relative to the scene), ``retarget`` (a map name or YAML path),
    ``scale``, ``start`` (s), ``in_place``, ``rom``, ``loop``.
    """
    from figures.retarget import retarget

    path = Path(spec["file"])
    if not path.is_absolute():
        path = Path(base_dir) / path
    m = _read(path, spec.get("scale") or 1.0)
    jm = spec.get("retarget") or "cmu"
    if isinstance(jm, str) and jm.endswith((".yaml", ".yml")) and not Path(jm).is_absolute():
        jm = str(Path(base_dir) / jm)
    out = retarget(m, jm, figure=figure, rom=spec.get("rom") or "clamp",
                   root="in_place" if spec.get("in_place") else "keep")
    clip = out.clip
    loop = spec.get("loop")
    if loop:
        if loop not in LOOP_MODES:
            raise unknown_name("loop mode", loop, LOOP_MODES, where="motion.loop")
        clip = clip.looped(loop, dofs=["pelvis.tx", "pelvis.ty"] if loop == "cycle_offset" else None)
    return clip.shifted(float(spec.get("start") or 0.0))
