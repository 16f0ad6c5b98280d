"""What every exporter writes: a scene (or a figure + clips, or a face clip) sampled into a :class:`Shot`.

A :class:`Shot` holds, in Kinetoscope's own frame (Z up, metres, radians, quaternions w-first):

* the figure and its skin (:func:`figures.skin.build_skin`: rest vertices, 4 weighted joints per
  vertex, bind transforms);
* one :class:`Take` per clip: frame times, poses ``(F, D)``, their time derivatives ``(F, D)``
  (for cubic-spline tangents), which joints are keyed only with stepped keys, the face's
  morph weights ``(F, K)`` and the camera path;
* the face as morph targets (:class:`FaceMorphs`): the neutral head, one dense displacement per
  FACS action unit or per ARKit-52 blendshape, and where the face sits on the head joint;
* the props (table, cup, a floor) as static meshes, and the camera's lens.

The formats (:mod:`.gltf`, :mod:`.usd`, :mod:`.html`) only convert this; the Z-up -> Y-up change
happens in :mod:`.gltf` alone (USD keeps Z up and says so in the stage's ``upAxis``).

Face weights from a scene are *fitted*: the scene's face (AUs, visemes, blinks, gaze...) is
deformed by the rig every frame and the weights are the bounded least-squares combination of the
targets (each weight in 0..1) closest to it, vertex by vertex. A face clip given directly
(:class:`FaceClip`, weights per target name) is exported as it is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from kinematics.errors import KinetoscopeError, ShapeError, unknown_name
from kinematics.rotations import quat_continuous, quat_from_matrix
from kinematics.validate import check_finite

__all__ = ["FACE_SETS", "Take", "FaceMorphs", "FaceClip", "StaticMesh", "Lens", "Shot",
           "EmptyClipError", "local_transforms", "local_rotations", "face_morphs", "fit_face_weights",
           "shot_from_scene", "shot_from_clips", "shot_from_face_clip", "srgb_to_linear"]

#: Morph-target sets for the face: one target per FACS action unit, or per ARKit-52 blendshape.
FACE_SETS = ("facs", "arkit")

#: Time step (s) of the central differences that give pose velocities from the curves.
_DERIVATIVE_STEP = 1e-4
#: Step (in "seconds" along the pose velocity) for the local-rotation derivative (dq/dt).
_ROTATION_STEP = 1e-5
_FLOOR_COLOR = (0.85, 0.85, 0.82)


class EmptyClipError(KinetoscopeError):
    """A clip (or face clip) with no frames to export."""


@dataclass
class Take:
    """One clip, sampled at its frames.

    Attributes
    ----------
    name : str
    times : ndarray, shape (F,)
        Seconds, strictly increasing, F >= 1.
    poses : ndarray, shape (F, D), optional
        Body poses (radians / metres) in ``skeleton.dofs`` order; None for a face-only take.
    velocities : ndarray, shape (F, D), optional
        d poses / dt (rad/s, m/s), from the curves where the take has them.
    stepped : ndarray, shape (J,) bool, optional
        Joints every keyed DOF of which has only stepped (``constant``) keys: exported as STEP.
    face_weights : ndarray, shape (F, K), optional
        Morph weights of :attr:`Shot.face` per frame, 0..1.
    camera_position, camera_focal : ndarray, shape (F, 3), optional
        The camera path (world, metres).
    """

    name: str
    times: np.ndarray
    poses: np.ndarray | None = None
    velocities: np.ndarray | None = None
    stepped: np.ndarray | None = None
    face_weights: np.ndarray | None = None
    camera_position: np.ndarray | None = None
    camera_focal: np.ndarray | None = None

    @property
    def n_frames(self) -> int:
        return int(len(self.times))


@dataclass
class FaceMorphs:
    """The head mesh with one dense morph target per action unit / blendshape.

    Attributes
    ----------
    face_set : {"facs", "arkit"}
    names : tuple of str
        Target names (``"AU12"``... or ARKit's ``"jawOpen"``...), K of them.
    neutral : ndarray, shape (V, 3)
        Rest head in the face frame (metres, before :attr:`mount`'s scale).
    faces : ndarray, shape (T, 3)
    colors : ndarray, shape (V, 3)
        sRGB 0..1 per vertex (skin, lips, teeth, irises).
    targets : ndarray, shape (K, V, 3)
        Displacements from :attr:`neutral` at weight 1, face frame.
    joint : str
        The joint that carries the face (``head``).
    mount : ndarray, shape (4, 4)
        Face frame in that joint's frame, including the ``H / 1.75`` scale.
    """

    face_set: str
    names: tuple
    neutral: np.ndarray
    faces: np.ndarray
    colors: np.ndarray
    targets: np.ndarray
    joint: str
    mount: np.ndarray

    def points(self, weights) -> np.ndarray:
        """Face-frame vertices for weights (F, K) -> (F, V, 3) (the linear morph)."""
        w = np.atleast_2d(np.asarray(weights, float))
        k, v = self.targets.shape[:2]
        return self.neutral + (w @ self.targets.reshape(k, 3 * v)).reshape(len(w), v, 3)


@dataclass
class FaceClip:
    """Face morph weights over time: what a face-only export writes.

    Attributes
    ----------
    times : ndarray, shape (F,)
    weights : ndarray, shape (F, K)
        One column per name, 0..1.
    names : tuple of str
        ``AU<n>`` names (:data:`FACE_SETS` ``facs``) or ARKit blendshape names (``arkit``).
    name : str
    """

    times: np.ndarray
    weights: np.ndarray
    names: tuple
    name: str = "face"


@dataclass
class StaticMesh:
    """A prop: world vertices (V, 3), triangles (T, 3), sRGB colour; a prop a hand carries also
    has ``motion`` (F, 4, 4), per frame of the first take the rigid transform (Z-up world) that
    takes ``vertices`` to where the prop is (exporters animate its node with it)."""

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    color: tuple = (0.7, 0.7, 0.7)
    motion: np.ndarray | None = None


@dataclass
class Lens:
    """The camera's lens and its frame-0 placement: vertical fov (radians), aspect, up (3,)."""

    yfov: float
    aspect: float
    up: np.ndarray
    position: np.ndarray
    focal: np.ndarray


@dataclass
class Shot:
    """Everything an exporter writes (see the module notes)."""

    name: str
    takes: list
    figure: object = None
    skin: object = None
    figure_color: tuple = (0.88, 0.70, 0.55)
    face: FaceMorphs | None = None
    props: list = field(default_factory=list)
    lens: Lens | None = None
    face_residual_m: float | None = None

    @property
    def skeleton(self):
        return None if self.figure is None else self.figure.skeleton


def srgb_to_linear(c) -> np.ndarray:
    """sRGB components 0..1 (...,) -> linear (glTF's baseColorFactor and COLOR_0 are linear)."""
    c = np.clip(np.asarray(c, float), 0.0, 1.0)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


# ------------------------------------------------------------------------------------------
# skeleton: local transforms
# ------------------------------------------------------------------------------------------

def _rigid_inverse(m: np.ndarray) -> np.ndarray:
    out = np.zeros_like(m)
    rt = np.swapaxes(m[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, m[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def local_transforms(skeleton, poses) -> np.ndarray:
    """Each joint's transform in its parent's frame, ``W_parent^-1 W``: (F, J, 4, 4) for poses (F, D)."""
    world = np.ascontiguousarray(skeleton.fk(np.atleast_2d(np.asarray(poses, float))))
    parents = np.asarray(skeleton.parents)
    out = world.copy()
    child = parents >= 0
    out[:, child] = _rigid_inverse(world[:, parents[child]]) @ world[:, child]
    return out


def local_rotations(skeleton, poses) -> np.ndarray:
    """Local joint rotations (F, J, 4), w-first, continuous over frames (no sign flips)."""
    loc = local_transforms(skeleton, poses)
    return quat_continuous(quat_from_matrix(loc[..., :3, :3]), axis=0)


# ------------------------------------------------------------------------------------------
# the face
# ------------------------------------------------------------------------------------------

def _face_model(scene=None):
    from kinetoscope.face_track import face_api, scene_face
    return (face_api() if scene is None else scene_face(scene)).model


def face_morphs(face_set: str = "facs", figure=None, model=None) -> FaceMorphs:
    """Dense morph targets of the face rig: one per FACS AU (``AU<n>``) or ARKit-52 blendshape.

    Parameters
    ----------
    face_set : {"facs", "arkit"}
    figure : Figure, optional
        Gives the mount on the head (site ``face_mount``) and the ``H / 1.75`` scale; without one
        the face frame is the head frame, unscaled.
    model : face.rig.FaceModel, optional
        Default: the default face.

    Raises
    ------
    UnknownNameError
        An unknown face set (names the valid ones).
    """
    if face_set not in FACE_SETS:
        raise unknown_name("face set", face_set, FACE_SETS, where="--face")
    from face.controls import ARKIT_NAMES, resolve_controls
    from face.facs import au_numbers
    from kinetoscope.face_track import REFERENCE_HEIGHT

    model = _face_model() if model is None else model
    if face_set == "facs":
        controls, names = [f"au{n}" for n in au_numbers()], tuple(f"AU{n}" for n in au_numbers())
    else:
        controls, names = list(ARKIT_NAMES), tuple(ARKIT_NAMES)
    k = len(controls)
    eye = np.eye(k)
    params = resolve_controls(model, {c: eye[:, i] for i, c in enumerate(controls)}, frames=k)
    neutral = np.asarray(model.deform(model.defaults[None]), float)[0]
    targets = np.asarray(model.deform(params), float) - neutral
    mount = np.eye(4)
    joint = "head"
    if figure is not None:
        site = figure.skeleton.sites[figure.face_mount]
        joint = site.joint
        from kinematics.rotations import matrix_from_quat
        mount[:3, :3] = matrix_from_quat(site.rotation) * (float(figure.height) / REFERENCE_HEIGHT)
        mount[:3, 3] = site.offset
    colors = np.asarray(model.mesh.colors, float)[:, :3] / 255.0
    return FaceMorphs(face_set, names, neutral, np.asarray(model.mesh.faces, np.int64), colors,
                      targets, joint, mount)


def fit_face_weights(morphs: FaceMorphs, points) -> tuple[np.ndarray, float]:
    """Morph weights (F, K) in 0..1 whose linear morph is closest to face-frame points (F, V, 3).

    Bounded least squares over all vertices (scipy's ``lsq_linear`` on the K x K normal
    equations, Cholesky-factored once). Returns the weights and the largest vertex distance (m,
    face frame) between the rig's face and the morphed one.
    """
    from scipy.linalg import cho_factor, solve_triangular
    from scipy.optimize import lsq_linear

    pts = np.asarray(points, float)
    d = morphs.targets.reshape(len(morphs.names), -1).T          # (3V, K)
    r = (pts - morphs.neutral).reshape(len(pts), -1).T           # (3V, F)
    g = d.T @ d
    g[np.diag_indices_from(g)] += 1e-12 * np.trace(g) / len(g)   # keeps unused targets defined
    c, _lower = cho_factor(g, lower=True)
    lt = np.tril(c).T                                             # G = L L^T, min |L^T w - L^-1 D^T r|
    rhs = solve_triangular(np.tril(c), d.T @ r, lower=True)      # (K, F)
    # the unconstrained optimum of every frame at once; frames where it leaves 0..1 (beyond
    # round-off) are solved again with the bounds, each a K-dimensional problem
    w = solve_triangular(lt, rhs, lower=False).T                  # (F, K)
    outside = np.any((w < -1e-9) | (w > 1.0 + 1e-9), axis=1)
    for f in np.flatnonzero(outside):
        w[f] = lsq_linear(lt, rhs[:, f], bounds=(0.0, 1.0), method="bvls").x
    w = np.clip(w, 0.0, 1.0)
    resid = float(np.max(np.linalg.norm(morphs.points(w) - pts, axis=-1))) if len(pts) else 0.0
    return w, resid


# ------------------------------------------------------------------------------------------
# takes
# ------------------------------------------------------------------------------------------

def _check_times(times, where: str) -> np.ndarray:
    t = check_finite(times, f"{where}: times")
    if t.ndim != 1 or len(t) == 0:
        raise EmptyClipError(f"{where}: the clip has no frames (times shape {t.shape}); "
                             "valid: at least one frame")
    if len(t) > 1 and np.any(np.diff(t) <= 0):
        raise ShapeError(f"{where}: frame times are not strictly increasing")
    return t


def _one_sided(f, t: np.ndarray) -> np.ndarray:
    """d f / dt at times t from f evaluated at t +- h (one-sided at the first / last frame)."""
    h = _DERIVATIVE_STEP
    lo = t - h
    hi = t + h
    lo[0], hi[-1] = t[0], t[-1]
    span = hi - lo
    span[span == 0] = 1.0  # a single frame: zero velocity
    return (f(hi) - f(lo)) / span[:, None]


def _stepped_joints(skeleton, channels: dict) -> np.ndarray:
    """Joints whose keyed DOFs all have stepped keys (``constant``) only."""
    keyed = np.zeros(skeleton.n_joints, bool)
    smooth = np.zeros(skeleton.n_joints, bool)
    for name, ch in channels.items():
        j = skeleton.dof_joint[skeleton.dof_index(name)]
        keys = getattr(ch, "keys", ())
        if len(keys) < 2:
            continue  # a constant channel: neither stepped nor smooth
        keyed[j] = True
        if any(k.interpolation != "constant" for k in keys[:-1]):
            smooth[j] = True
    return keyed & ~smooth


def shot_from_scene(scene, fps: float | None = None, face_set: str | None = "facs") -> Shot:
    """Sample a scene: the skin, every take (two in ``compare`` mode), face, props, floor, camera.

    Parameters
    ----------
    scene : kinetoscope.scene.Scene
    fps : float, optional
        Frames (= keys) per second; default the scene's.
    face_set : {"facs", "arkit"} or None
        The morph-target set of the face (when the scene's face is enabled); None leaves it out.
    """
    from .figure_skin import body_face, figure_skin, sampling_representation

    if face_set is not None and face_set not in FACE_SETS:
        raise unknown_name("face set", face_set, FACE_SETS, where="--face")
    anims = scene.animations(fps, representation=sampling_representation(scene))
    fig = scene.figure
    sk = fig.skeleton
    times = _check_times(anims[0].times, f"scene {scene.spec['name'] or scene.loc.file!r}")
    mode = scene.spec["dynamics"]["mode"]
    channels = scene.body_channels()
    analytic = not scene.spec["ik"] and mode == "off"
    stepped = _stepped_joints(sk, channels)
    if scene.spec["poses"] and any((p["easing"] or p["interpolation"]) != "constant"
                                   for p in scene.spec["poses"][:-1]):
        stepped[:] = False
    if not analytic:
        stepped[:] = False  # IK or physics moves every frame: no stepped keys survive
    face = None
    residual = None
    if face_set is not None and scene.spec["face"]["enabled"]:
        model = _face_model(scene)
        face = body_face(face_morphs(face_set, fig, model), fig, model)  # on a MakeHuman head: as drawn
    takes = []
    for anim in anims:
        poses = np.asarray(anim.poses, float)
        if analytic:
            vel = _one_sided(scene.keyed_poses, times.copy())
        elif len(times) > 1:
            vel = np.gradient(poses, times, axis=0)
        else:
            vel = np.zeros_like(poses)
        weights = None
        track = next((d for d in anim.deform if d.name == "face"), None)
        if face is not None and track is not None:
            # the face's own frame (face_track.mount_transforms for the rig's mount)
            inv = np.linalg.inv(sk.fk(poses)[:, sk.joint_index(face.joint)] @ face.mount)
            local = np.einsum("fij,fvj->fvi", inv[:, :3, :3], track.points) + inv[:, None, :3, 3]
            weights, res = fit_face_weights(face, local)
            residual = res if residual is None else max(residual, res)
        cam = anim.camera
        takes.append(Take(anim.label or scene.spec["name"] or "take", times, poses, vel, stepped,
                          weights, None if cam is None else cam.position,
                          None if cam is None else cam.focal))
    if len(takes) == 1:
        takes[0].name = scene.spec["name"] or "take"
    props = [StaticMesh(p.name, np.asarray(p.vertices, float), np.asarray(p.faces, np.int64),
                        tuple(p.color)) for p in anims[0].props]
    # a prop a hand carries (kinetoscope.scene_grasp): its first frame's vertices, and its rigid
    # motion from there (the hand's, while it holds the prop)
    props += [StaticMesh(t.name, np.asarray(t.points[0], float), np.asarray(t.faces, np.int64),
                         tuple(t.color), t.motion @ np.linalg.inv(t.motion[0]))
              for t in anims[0].deform if getattr(t, "carried", False)]
    floor = anims[0].floor
    if floor.get("enabled", True):
        props.append(_floor(float(floor.get("size", 6.0)), tuple(floor.get("color", _FLOOR_COLOR))))
    lens = None
    cam = anims[0].camera
    if cam is not None:
        w, h = scene.size
        lens = Lens(float(cam.fov), float(w) / float(h), np.asarray(cam.up, float),
                    cam.position[0].copy(), cam.focal[0].copy())
    return Shot(scene.spec["name"] or "shot", takes, fig, figure_skin(fig),
                tuple(scene.spec["figure"]["color"]), face, props, lens, residual)


def _floor(size: float, color: tuple) -> StaticMesh:
    s = size / 2.0
    v = np.array([[-s, -s, 0.0], [s, -s, 0.0], [s, s, 0.0], [-s, s, 0.0]])
    return StaticMesh("floor", v, np.array([[0, 1, 2], [0, 2, 3]]), color)


def shot_from_clips(figure, clips: Sequence, fps: float | None = None, face_clip: FaceClip | None = None,
                    face_set: str = "facs", name: str = "clip") -> Shot:
    """A figure and one or more clips (any :class:`kinematics.clip.Motion`), each one take.

    Parameters
    ----------
    figure : Figure
    clips : sequence of Motion
        Sampled at ``fps`` (default each clip's own) over its frames; velocities for cubic
        tangents come from the curves (central differences of the clip itself). A clip of zero
        duration raises :class:`EmptyClipError`.
    face_clip : FaceClip, optional
        Face weights on the first take's frames (its names must be the ``face_set``'s).
    face_set : {"facs", "arkit"}
    """
    from .figure_skin import figure_skin

    if not len(clips):
        raise EmptyClipError("no clips given; valid: at least one clip")
    takes = []
    for i, clip in enumerate(clips):
        label = getattr(clip, "name", None) or f"clip_{i}"
        if not clip.duration > 0.0:  # keys at one instant at most: a still, not an animation
            raise EmptyClipError(f"clip {label!r}: the clip has no frames (duration "
                                 f"{clip.duration:g} s); valid: a clip whose keys span some time")
        t = _check_times(clip.frame_times(fps), f"clip {label!r}")
        poses = clip.sample(times=t)
        vel = _one_sided(lambda tt, c=clip: c.sample(times=tt), t.copy())
        chans = getattr(clip, "channels", {}) or {}
        takes.append(Take(label, t, poses, vel, _stepped_joints(figure.skeleton, chans)))
    face = None
    if face_clip is not None:
        face = face_morphs(face_set, figure)
        takes[0].face_weights = _face_weights_on(face_clip, face, takes[0].times)
    return Shot(name, takes, figure, figure_skin(figure), face=face)


def _face_weights_on(clip: FaceClip, face: FaceMorphs, times: np.ndarray) -> np.ndarray:
    ct = _check_times(clip.times, f"face clip {clip.name!r}")
    w = check_finite(clip.weights, f"face clip {clip.name!r}: weights")
    if w.shape != (len(ct), len(clip.names)):
        raise ShapeError(f"face clip {clip.name!r}: weights shape {w.shape} is not "
                         f"(F, K) = ({len(ct)}, {len(clip.names)})")
    index = {n: i for i, n in enumerate(face.names)}
    out = np.zeros((len(times), len(face.names)))
    for j, n in enumerate(clip.names):
        if n not in index:
            raise unknown_name(f"{face.face_set} morph target", n, face.names,
                               where=f"face clip {clip.name!r}")
        out[:, index[n]] = np.interp(times, ct, w[:, j]) if len(ct) > 1 else w[0, j]
    return out


def shot_from_face_clip(face_clip: FaceClip, face_set: str = "facs") -> Shot:
    """A face-only shot: the head with its morph targets, weights animated from ``face_clip``."""
    face = face_morphs(face_set)
    t = _check_times(face_clip.times, f"face clip {face_clip.name!r}")
    weights = _face_weights_on(face_clip, face, t)
    return Shot(face_clip.name, [Take(face_clip.name, t, face_weights=weights)], face=face)
