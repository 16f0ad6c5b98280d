"""The work behind the CLI's ``pose``, ``reach``, ``face``, ``simulate``, ``compare`` and ``curves``.

Each function takes the parsed arguments and returns a :class:`Result`: the ``--json`` payload
and the human-readable text. Bad input raises :class:`kinematics.errors.KinetoscopeError`
(exit status 2); anything else is an internal error (exit status 1).
"""

from __future__ import annotations

import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from face.api import face_from_settings
from face.speech import VISEMES
from figures.representations import representation
from kinematics.errors import KinetoscopeError, OutputError, unknown_name

from .bodies import build_figure, surface_for
from .scene_schema import BUILDS

__all__ = ["Result", "pose", "reach", "face", "simulate", "compare", "curves", "figure_from_args",
           "face_from_args", "LANDMARKS"]

#: Landmarks ``face --json`` always reports (more if the face provides them).
LANDMARKS = ("mouth_corner_left", "mouth_corner_right", "upper_lip", "lower_lip", "brow_inner_left",
             "brow_inner_right", "brow_outer_left", "brow_outer_right", "upper_lid_left",
             "lower_lid_left", "upper_lid_right", "lower_lid_right", "nose_tip", "chin")


@dataclass
class Result:
    """A command's outcome: ``payload`` for ``--json``, ``text`` for people."""

    payload: dict
    text: str


def _xyz(v) -> list[float]:
    return [round(float(x), 6) for x in v]


def _check_output(path) -> None:
    """A bad ``-o`` (extension, a file in the way) is reported before the work, not after it."""
    if path:
        from .render import check_output
        check_output(path)


def figure_from_args(args):
    """The figure for ``--height --mass --build`` (validated, with valid choices in errors)."""
    if args.build not in BUILDS:
        raise unknown_name("build", args.build, BUILDS, where="--build")
    args.representation = representation(args.representation, where="--representation")
    for name, value, lo, hi in (("--height", args.height, 1.0, 2.5), ("--mass", args.mass, 20.0, 250.0)):
        if not (np.isfinite(value) and lo <= value <= hi):
            raise KinetoscopeError(f"{name}: {value!r} is out of range; valid: {lo:g}..{hi:g}")
    return build_figure(float(args.height), float(args.mass), args.build,
                        surface_for(args.representation))


def _apply_sets(figure, pose: np.ndarray, sets) -> np.ndarray:
    sk = figure.skeleton
    out = pose.copy()
    for name, value in sets:
        if name not in sk.dofs:
            raise unknown_name("DOF", name, sk.dofs, where="--set")
        i = sk.dof_index(name)
        out[i] = value if sk.dof_is_translation[i] else np.radians(value)
    return out


def _violations(sk, pose: np.ndarray) -> list[dict]:
    out = []
    for v in sk.violations(pose[None]):
        tr = bool(sk.dof_is_translation[sk.dof_index(v.dof)])
        conv = (lambda x: float(x)) if tr else (lambda x: float(np.degrees(x)))
        out.append({"dof": v.dof, "value": conv(v.value), "lower": conv(v.lower),
                    "upper": conv(v.upper), "unit": "m" if tr else "deg"})
    return out


def pose(args) -> Result:
    """``kinetoscope pose``: joint and site positions, limit violations, optionally a picture."""
    _check_output(args.out)
    fig = figure_from_args(args)
    sk = fig.skeleton
    base = fig.pose(args.pose) if args.pose else sk.defaults.copy()
    p = _apply_sets(fig, np.asarray(base, float), args.set)
    joints = sk.joint_positions(p)
    sites = sk.site_positions(p)
    payload = {"joints": {n: _xyz(x) for n, x in zip(sk.joint_names, joints)},
               "sites": {n: _xyz(x) for n, x in zip(sk.site_names, sites)},
               "violations": _violations(sk, p)}
    lines = [f"{len(sk.joint_names)} joints posed"
             + (f"; {len(payload['violations'])} limit violation(s): "
                + ", ".join(f"{v['dof']}={v['value']:.1f} outside [{v['lower']:.1f}, {v['upper']:.1f}]"
                            for v in payload["violations"]) if payload["violations"] else "")]
    if args.out:
        from .stills import pose_animation, render_pose
        anim = pose_animation(fig, p, args.representation)
        _still_camera(anim, fig, args)
        path = render_pose(anim, args.out, args.size)
        payload["image"] = str(path)
        lines.append(str(path))
    return Result(payload, "\n".join(lines))


def _still_camera(anim, fig, args) -> None:
    """``--camera``: a preset or an eye and aim point replaces the still's framing."""
    if getattr(args, "camera", None) is None:
        return
    from .camera_presets import apply_to_still, parse_camera
    value = parse_camera(args.camera)  # checked before anything is rendered
    apply_to_still(anim, fig, value, aspect=args.size[0] / args.size[1])


def reach(args) -> Result:
    """``kinetoscope reach``: whole-body IK to a target; JSON of the issue; optionally a picture."""
    from .scene_ik import reach as solve_reach
    _check_output(args.out)
    fig = figure_from_args(args)
    start = fig.pose(args.pose) if args.pose else None
    rep = solve_reach(fig, args.effector, args.target, keep_feet=args.keep_feet, look=args.look,
                      method=args.method, start_pose=start)
    payload = {k: rep[k] for k in ("reached", "residual_m", "effector", "iterations", "method",
                                   "feet_drift_m", "pose")}
    text = (f"{'reached' if rep['reached'] else 'NOT reached'}: residual {rep['residual_m'] * 1000:.2f} mm "
            f"after {rep['iterations']} iterations ({rep['method']}); feet drift "
            f"{rep['feet_drift_m'] * 1000:.2f} mm")
    if args.out:
        from .stills import pose_animation, render_pose
        anim = pose_animation(fig, rep.pose, args.representation, targets=[args.target],
                              extra_points=[args.target])
        payload["image"] = str(render_pose(anim, args.out, args.size))
        text += "\n" + payload["image"]
    return Result(payload, text)


def face_from_args(args):
    """(model, vertices (V, 3) face frame, params (P,)) for the ``face`` command's options.

    ``--set`` takes conformation parameters (the head is rebuilt), Parke parameters and muscle
    contractions (degrees for angles, e.g. ``jaw_rotation=12``) and any face control (``au12``,
    ``happiness``, ARKit weights, ``viseme_PP``...); ``--viseme NAME`` sets ``viseme_NAME=1``.
    """
    settings = [f"{k}={v!r}" for k, v in args.set]
    if args.viseme:
        if args.viseme not in VISEMES:
            raise unknown_name("viseme", args.viseme, VISEMES, where="--viseme")
        settings.append(f"viseme_{args.viseme}=1.0")
    return face_from_settings(expression=args.expression, au=args.au, settings=settings,
                              intensity=args.intensity, degrees=True)


def face(args) -> Result:
    """``kinetoscope face``: landmarks in the world (the face on the default figure's head, at
    rest) and optionally a close-up picture."""
    from .face_track import mount_transforms
    from .stills import face_animation, render_face
    _check_output(args.out)
    model, verts, _params = face_from_args(args)
    fig = build_figure()
    mount = mount_transforms(fig, fig.skeleton.defaults[None])[0]
    lms = model.landmark_positions(verts, mount)
    missing = [n for n in LANDMARKS if n not in lms]
    if missing:
        raise RuntimeError(f"the face has no landmark(s) {', '.join(missing)}")  # exit status 1
    payload = {"landmarks": {n: _xyz(v) for n, v in lms.items()}}
    text = f"{len(lms)} landmarks"
    if args.out:
        anim = face_animation(fig, model=model, vertices=verts)
        _still_camera(anim, fig, args)
        payload["image"] = str(render_face(anim, args.out, args.size))
        text += "\n" + payload["image"]
    return Result(payload, text)


def _scene_motion(path):
    from .scene import load_scene
    scene = load_scene(path)
    times = scene.times()
    poses, ik = scene.poses(times)
    return scene, times, poses, ik


def simulate(args) -> Result:
    """``kinetoscope simulate``: MuJoCo passive / track run of a scene; metrics JSON; optional video."""
    from .physics import metrics, simulate_poses
    _check_output(args.out)
    from .physics import parse_push
    pushes = [parse_push(t) for t in getattr(args, "push", None) or []]
    scene, times, poses, _ik = _scene_motion(args.scene)
    run = simulate_poses(scene, times, poses, mode=args.mode, root=getattr(args, "root", None),
                         controller=getattr(args, "controller", None), pushes=pushes,
                         record_every=getattr(args, "record_every", 1))
    payload = metrics(run)
    if run.mode == "track" and payload["root"] == "free" and payload["controller"] == "pd":
        payload["note"] = "PD servos cannot balance a free root; use --controller wbc"
    text = (f"{payload['mode']} ({payload['root']} root, {payload['controller']}): "
            f"{payload['duration_s']:.2f} s, RMS joint error "
            f"{payload['rms_joint_error_deg']:.2f} deg, floor penetration "
            f"{payload['max_floor_penetration_m'] * 1000:.1f} mm, "
            f"{'fell at {:.2f} s'.format(payload['fell_at_s']) if payload['fell'] else 'stayed up'}, "
            f"{payload['realtime_factor']:.2f}x real time")
    if args.out:
        from .render import write_animation
        anim = scene.animation_from_poses(times, run.poses, None, label=args.mode)
        res = write_animation(anim, args.out, fps=scene.fps, size=args.size or scene.size)
        payload["output"] = str(res.path)
        text += "\n" + str(res.path)
    return Result(payload, text)


def compare(args) -> Result:
    """``kinetoscope compare``: DIR/metrics.json, DIR/compare.png, DIR/compare.mp4 (side by side)."""
    from kinematics.files import atomic_path, make_folder

    from .physics import metrics, simulate_poses
    from .render import write_animation
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise OutputError(f"-o {str(out)!r}: it is a file; compare writes a folder "
                          "(metrics.json, compare.png, compare.mp4)")
    scene, times, poses, ik = _scene_motion(args.scene)
    progress = sys.stderr.isatty()  # the steps on a terminal: the simulation alone takes 15-35 s
    stage = _Stages(progress, "compare", total=3)
    stage(f"simulating {len(times)} frames ({times[-1] - times[0]:.1f} s of motion)")
    run = simulate_poses(scene, times, poses, mode="track", root=getattr(args, "root", None),
                         controller=getattr(args, "controller", None))
    stage("metrics and plots")
    make_folder(out)
    report = {"simulate": metrics(run)}
    cheat = getattr(run.result, "cheat", None)
    if cheat is not None:  # what the keyframed motion needs from outside the body, per frame
        report["cheat"] = {**cheat.summary(), "per_frame": {
            "times_s": cheat.times, "wrench_force_N": cheat.wrench[:, :3], "wrench_torque_Nm": cheat.wrench[:, 3:],
            "pull": cheat.pull, "slip": cheat.slip, "over_strength": cheat.over_strength,
            "max_torque_ratio": cheat.torque_ratio.max(axis=1)}}
    try:
        from dynamics.compare import compare as dyn_compare
        report["dynamics"] = dyn_compare(run.result).report
    except ImportError:
        pass
    metrics_path = out / "metrics.json"
    with atomic_path(metrics_path) as tmp:
        tmp.write_text(json.dumps(report, indent=2, default=_json_default), encoding="utf-8")
    from . import plots
    plot_path = plots.plot_compare(times, list(scene.figure.skeleton.dofs), poses, run.poses,
                                   out / "compare.png", top=3, extra=_cheat_series(run, times))
    stage("side-by-side video")
    w, h = args.size or scene.size
    anims = [scene.animation_from_poses(times, poses, ik, label="keyframed"),
             scene.animation_from_poses(times, run.poses, None,
                                        label=f"physics ({run.root} root, {run.controller})")]
    video = write_animation(anims, out / "compare.mp4", fps=scene.fps,
                            size=(w * 2, h) if args.size is None else (w, h), progress=progress).path
    stage.done()
    payload = {"metrics": str(metrics_path), "plot": str(plot_path), "video": str(video),
               **report["simulate"]}
    return Result(payload, "\n".join([str(metrics_path), str(plot_path), str(video)]))


class _Stages:
    """Numbered steps of a long command, one line each on stderr, with the time since the start."""

    def __init__(self, enabled: bool, label: str, total: int):
        self.enabled, self.label, self.total, self.n = enabled, label, total, 0
        self.t0 = time.perf_counter()

    def _line(self, text: str) -> None:
        if self.enabled:
            sys.stderr.write(f"{self.label} {text} [{time.perf_counter() - self.t0:.1f} s]\n")
            sys.stderr.flush()

    def __call__(self, what: str) -> None:
        self.n += 1
        self._line(f"{self.n}/{self.total}: {what}")

    def done(self) -> None:
        self._line("done")


def _cheat_series(run, times) -> dict:
    """compare.png's lower panels: the hand-of-god wrench the keys need, torque over strength
    (keys' need and the simulation's), and the assisted root's support force when there is one."""
    res, t = run.result, np.asarray(times, float) - float(times[0])
    out = {}
    cheat = getattr(res, "cheat", None)
    if cheat is not None:
        f = np.column_stack([np.interp(t, cheat.times, cheat.wrench[:, i]) for i in range(3)])
        out["hand of god: slack force the keyed motion needs (N)"] = {
            "labels": ["|F|", "Fx", "Fy", "Fz"], "values": np.column_stack([np.linalg.norm(f, axis=1), f])}
        ratio = {"keyframed needs": np.interp(t, cheat.times, cheat.torque_ratio.max(axis=1))}
        ctl = getattr(res, "controller", None)
        if ctl is not None:
            ratio["physics (controller)"] = np.interp(t, res.times - res.times[0],
                                                      ctl["torque_ratio"].max(axis=1))
        out["largest torque / strength over the joints (1 = isometric strength)"] = {
            "labels": list(ratio), "values": np.column_stack(list(ratio.values())), "hline": 1.0}
    if getattr(res, "root_wrench", None) is not None:
        w = res.root_wrench[:, :3]
        out["assisted root: support force on the pelvis (N)"] = {
            "labels": ["|F|", "Fz"], "values": np.column_stack([np.interp(t, res.times - res.times[0], np.linalg.norm(w, axis=1)),
                                                                np.interp(t, res.times - res.times[0], w[:, 2])])}
    return out


def _json_default(o):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer, np.bool_)):
        return o.item()
    return str(o)


def curves(args) -> Result:
    """``kinetoscope curves``: every keyed channel of a scene against time, keys marked."""
    from . import plots
    from .scene import load_scene
    plots.check_plot_path(args.out)  # before the work
    scene = load_scene(args.scene)
    chans = dict(scene.body_channels())
    for name in scene.face_channel_names():
        chans[name] = scene._channel(name)
    if not chans:
        raise KinetoscopeError(f"{args.scene}: the scene keys no channels (its `keys` section is empty)")
    t = np.linspace(0.0, scene.duration, max(200, int(scene.duration * 60)))
    path = plots.plot_curves(chans, args.out, times=t, title=scene.spec["name"] or str(args.scene))
    return Result({"output": str(path), "channels": list(chans)}, str(path))
