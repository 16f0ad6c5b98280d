"""glTF 2.0 (``.glb``, or ``.gltf`` + ``.bin``) of a :class:`~.sampling.Shot`.

What is written (one buffer, one scene):

* the skeleton as nodes, one per joint, with the rest transforms as TRS;
* the skin as a skinned mesh: POSITION (with min / max), NORMAL, JOINTS_0 / WEIGHTS_0 (the skin's
  at most 4 influences; weights renormalised *after* the float32 cast so each row sums to 1 in
  the file), the inverse bind matrices (column-major, as glTF stores every matrix), a material;
* every take as an animation: one rotation channel per joint (unit quaternions, x y z w), the
  root's translation, the face's morph weights, the camera's path. ``LINEAR`` by default;
  ``CUBICSPLINE`` with in / out tangents equal to the curves' time derivatives (glTF's
  evaluator multiplies them by the key interval ``t[k+1] - t[k]``, so they are stored per
  second); ``STEP`` everywhere when asked, and for joints keyed only with stepped keys;
* the face as a mesh on the head joint with one dense morph target per action unit / blendshape
  (names in ``mesh.extras.targetNames``);
* props and the floor as static meshes (a prop a hand carries: its node animated with the hand),
  and the scene's camera as a glTF perspective camera.

Axes: Kinetoscope is Z-up, glTF Y-up. Everything crosses over here and only here: points by
:func:`figures.export.to_gltf_frame` ``(x, y, z) -> (x, z, -y)``, transforms by conjugation with
the same rotation ``C M C^T``. Quaternions go w-first -> x-y-z-w through
:func:`kinematics.rotations.to_xyzw`.
"""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path

import numpy as np

from figures.export import ZUP_TO_YUP, to_gltf_frame
from kinematics.errors import OutputError, unknown_name
from kinematics.rotations import (
    quat_continuous,
    quat_from_matrix,
    quat_normalize,
    to_xyzw,
)

from .sampling import Shot, local_transforms, srgb_to_linear

__all__ = ["INTERPOLATIONS", "build_gltf", "glb_bytes", "read_glb", "check_glb", "write_glb",
           "write_gltf", "write_bytes_atomic", "GLB_MAGIC"]

#: ``--interpolation`` values -> glTF sampler interpolation.
INTERPOLATIONS = {"linear": "LINEAR", "cubic": "CUBICSPLINE", "step": "STEP"}

GLB_MAGIC = 0x46546C67  # "glTF"
_JSON, _BIN = 0x4E4F534A, 0x004E4942
_FLOAT, _UINT, _USHORT, _UBYTE = 5126, 5125, 5123, 5121
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_NCOMP = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
_DTYPE = {_FLOAT: np.float32, _UINT: np.uint32, _USHORT: np.uint16, _UBYTE: np.uint8}

_C3 = ZUP_TO_YUP[:3, :3]


# ------------------------------------------------------------------------------------------
# the Z-up -> Y-up boundary
# ------------------------------------------------------------------------------------------

def _yup_matrices(m: np.ndarray) -> np.ndarray:
    """Transforms (..., 4, 4) Z-up -> Y-up: ``C M C^T``."""
    return ZUP_TO_YUP @ m @ ZUP_TO_YUP.T


def _yup_vectors(v: np.ndarray) -> np.ndarray:
    return to_gltf_frame(v)


def _xyzw(q_wxyz: np.ndarray) -> np.ndarray:
    return to_xyzw(q_wxyz)


# ------------------------------------------------------------------------------------------
# buffer and accessors
# ------------------------------------------------------------------------------------------

class _Builder:
    """Collects buffer views and accessors into one binary buffer."""

    def __init__(self):
        self.doc: dict = {"asset": {"version": "2.0", "generator": _generator()},
                          "buffers": [], "bufferViews": [], "accessors": []}
        self._chunks: list[bytes] = []
        self._length = 0

    def view(self, data: bytes, target: int | None = None) -> int:
        pad = (-self._length) % 4
        if pad:
            self._chunks.append(b"\0" * pad)
            self._length += pad
        view = {"buffer": 0, "byteOffset": self._length, "byteLength": len(data)}
        if target is not None:
            view["target"] = target
        self._chunks.append(data)
        self._length += len(data)
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array, component: int, kind: str, target: int | None = None,
                 bounds: bool = False) -> int:
        a = np.ascontiguousarray(np.asarray(array).astype(_DTYPE[component], copy=False))
        n = _NCOMP[kind]
        count = a.size // n
        acc = {"bufferView": self.view(a.tobytes(), target), "componentType": component,
               "count": int(count), "type": kind}
        if bounds:
            flat = a.reshape(count, n)
            lo, hi = flat.min(axis=0), flat.max(axis=0)
            cast = float if component == _FLOAT else int
            acc["min"] = [cast(x) for x in lo]
            acc["max"] = [cast(x) for x in hi]
        self.doc["accessors"].append(acc)
        return len(self.doc["accessors"]) - 1

    def add(self, key: str, item: dict) -> int:
        self.doc.setdefault(key, []).append(item)
        return len(self.doc[key]) - 1

    def binary(self) -> bytes:
        data = b"".join(self._chunks)
        data += b"\0" * ((-len(data)) % 4)
        return data


def _generator() -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return f"Kinetoscope {version('kinetoscope')}"
    except PackageNotFoundError:
        return "Kinetoscope"


def _unit_rows(v: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length in float32 (zero rows become +Y)."""
    v = np.asarray(v, np.float64)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    out = np.where(n > 1e-12, v / np.where(n > 1e-12, n, 1.0), [0.0, 1.0, 0.0])
    return out.astype(np.float32)


def _gltf_quats(q_wxyz: np.ndarray) -> np.ndarray:
    """Quaternions (..., 4) (w, x, y, z) as glTF's unit (x, y, z, w) float32 (normalised in float64
    first, so that the cast is the only rounding)."""
    return _xyzw(quat_normalize(q_wxyz)).astype(np.float32)


def _float32_weights(w: np.ndarray) -> np.ndarray:
    """Weights (V, 4) as float32 rows that sum to 1 *in float32 arithmetic and exactly in float64*
    as closely as float32 allows (the residual of the cast goes to the largest weight)."""
    w32 = np.asarray(w, np.float64).astype(np.float32)
    w32 /= w32.sum(axis=1, dtype=np.float32, keepdims=True)
    big = np.argmax(w32, axis=1)
    rows = np.arange(len(w32))
    for _ in range(3):  # each pass removes the residual of the float32 rounding
        resid = 1.0 - w32.astype(np.float64).sum(axis=1)
        w32[rows, big] = (w32[rows, big].astype(np.float64) + resid).astype(np.float32)
    return w32


def _material(b: _Builder, name: str, srgb, vertex_colors: bool = False) -> int:
    color = [1.0, 1.0, 1.0] if vertex_colors else [float(x) for x in srgb_to_linear(srgb)]
    return b.add("materials", {"name": name, "pbrMetallicRoughness": {
        "baseColorFactor": color + [1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}})


def _triangles(b: _Builder, faces: np.ndarray, n_vertices: int) -> int:
    comp = _USHORT if n_vertices < 65535 else _UINT
    return b.accessor(np.asarray(faces).reshape(-1), comp, "SCALAR", _ELEMENT_ARRAY_BUFFER)


def _normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    import trimesh
    return np.asarray(trimesh.Trimesh(vertices, faces, process=False).vertex_normals, float)


def _trs(m: np.ndarray) -> dict:
    """Node TRS of a (4, 4) Y-up transform with a uniform scale: translation, rotation (xyzw), scale."""
    s = float(np.linalg.norm(m[:3, 0]))
    out = {}
    t = m[:3, 3]
    if np.any(t != 0.0):
        out["translation"] = [float(x) for x in t]
    q = quat_from_matrix(m[:3, :3] / s)
    if not np.allclose(q, (1.0, 0.0, 0.0, 0.0), atol=0.0):
        out["rotation"] = [float(x) for x in _gltf_quats(q)]
    if abs(s - 1.0) > 1e-12:
        out["scale"] = [s, s, s]
    return out


# ------------------------------------------------------------------------------------------
# the document
# ------------------------------------------------------------------------------------------

def build_gltf(shot: Shot, interpolation: str = "linear", bin_uri: str | None = None) -> tuple[dict, bytes]:
    """The glTF JSON and its one binary buffer for a shot.

    Parameters
    ----------
    shot : Shot
    interpolation : {"linear", "cubic", "step"}
    bin_uri : str, optional
        The buffer's ``uri`` (``.gltf`` + ``.bin``); None for a GLB's embedded buffer.

    Returns
    -------
    doc : dict
        The JSON document.
    binary : bytes
        The buffer (length a multiple of 4).
    """
    if interpolation not in INTERPOLATIONS:
        raise unknown_name("interpolation", interpolation, tuple(INTERPOLATIONS), where="--interpolation")
    b = _Builder()
    roots: list[int] = []
    joint_nodes: list[int] = []
    sk = shot.skeleton
    if sk is not None:
        joint_nodes = _skeleton_nodes(b, sk)
        roots.append(joint_nodes[int(np.flatnonzero(np.asarray(sk.parents) < 0)[0])])
        if shot.skin is not None:
            roots.append(_skin_node(b, shot, joint_nodes))
    face_node = None
    if shot.face is not None:
        face_node = _face_node(b, shot)
        if sk is not None:
            parent = b.doc["nodes"][joint_nodes[sk.joint_index(shot.face.joint)]]
            parent.setdefault("children", []).append(face_node)
        else:
            roots.append(face_node)
    moving = []  # (node, (F, 4, 4) Z-up motion): the props a hand carries
    for prop in shot.props:
        roots.append(_prop_node(b, prop))
        if getattr(prop, "motion", None) is not None:
            moving.append((roots[-1], np.asarray(prop.motion, float)))
    cam_node = None
    if shot.lens is not None:
        cam_node = _camera_node(b, shot)
        roots.append(cam_node)
    for take in shot.takes:
        _animation(b, shot, take, INTERPOLATIONS[interpolation], joint_nodes, face_node, cam_node)
        _prop_channels(b, b.doc["animations"][-1] if b.doc.get("animations") else None, take,
                       INTERPOLATIONS[interpolation], moving)
    b.doc["scenes"] = [{"name": shot.name, "nodes": roots}]
    b.doc["scene"] = 0
    binary = b.binary()
    buf = {"byteLength": len(binary)}
    if bin_uri is not None:
        buf["uri"] = bin_uri
    b.doc["buffers"] = [buf]
    if not b.doc.get("animations"):
        b.doc.pop("animations", None)
    return b.doc, binary


def _skeleton_nodes(b: _Builder, sk) -> list[int]:
    rest = _yup_matrices(local_transforms(sk, sk.defaults)[0])
    nodes = []
    for j, name in enumerate(sk.joint_names):
        nodes.append(b.add("nodes", {"name": name, **_trs(rest[j])}))
    for j, p in enumerate(np.asarray(sk.parents)):
        if p >= 0:
            b.doc["nodes"][nodes[p]].setdefault("children", []).append(nodes[j])
    return nodes


def _skin_node(b: _Builder, shot: Shot, joint_nodes: list[int]) -> int:
    skin = shot.skin
    v = _yup_vectors(np.asarray(skin.vertices, float))
    faces = np.asarray(skin.faces, np.int64)
    prim = {"attributes": {
        "POSITION": b.accessor(v, _FLOAT, "VEC3", _ARRAY_BUFFER, bounds=True),
        "NORMAL": b.accessor(_unit_rows(_yup_vectors(_normals(skin.vertices, faces))), _FLOAT, "VEC3",
                             _ARRAY_BUFFER),
        "JOINTS_0": b.accessor(np.where(np.asarray(skin.weights) > 0, skin.joints, 0),
                               _UBYTE if len(joint_nodes) < 256 else _USHORT, "VEC4", _ARRAY_BUFFER),
        "WEIGHTS_0": b.accessor(_float32_weights(skin.weights), _FLOAT, "VEC4", _ARRAY_BUFFER)},
        "indices": _triangles(b, faces, len(v)),
        "material": _material(b, "skin", shot.figure_color)}
    mesh = b.add("meshes", {"name": "skin", "primitives": [prim]})
    ibm = np.linalg.inv(_yup_matrices(np.asarray(skin.bind, float)))
    ibm[:, 3, :] = (0.0, 0.0, 0.0, 1.0)  # exact bottom row (the validator checks it)
    sk = shot.skeleton
    root = joint_nodes[int(np.flatnonzero(np.asarray(sk.parents) < 0)[0])]
    skin_index = b.add("skins", {"name": "figure", "skeleton": root, "joints": list(joint_nodes),
                                 # column-major: element (r, c) at 4 c + r
                                 "inverseBindMatrices": b.accessor(np.transpose(ibm, (0, 2, 1)),
                                                                   _FLOAT, "MAT4")})
    return b.add("nodes", {"name": "skin", "mesh": mesh, "skin": skin_index})


def _face_node(b: _Builder, shot: Shot) -> int:
    face = shot.face
    v = _yup_vectors(face.neutral)
    targets = [{"POSITION": b.accessor(_yup_vectors(t), _FLOAT, "VEC3", _ARRAY_BUFFER, bounds=True)}
               for t in face.targets]
    prim = {"attributes": {
        "POSITION": b.accessor(v, _FLOAT, "VEC3", _ARRAY_BUFFER, bounds=True),
        "NORMAL": b.accessor(_unit_rows(_yup_vectors(_normals(face.neutral, face.faces))), _FLOAT,
                             "VEC3", _ARRAY_BUFFER),
        "COLOR_0": b.accessor(srgb_to_linear(face.colors), _FLOAT, "VEC3", _ARRAY_BUFFER)},
        "indices": _triangles(b, face.faces, len(v)),
        "material": _material(b, "face", None, vertex_colors=True),
        "targets": targets}
    mesh = b.add("meshes", {"name": "face", "primitives": [prim], "weights": [0.0] * len(face.names),
                            "extras": {"targetNames": list(face.names), "faceSet": face.face_set}})
    node = {"name": "face", "mesh": mesh}
    if shot.skeleton is not None:
        node.update(_trs(_yup_matrices(face.mount)))
    return b.add("nodes", node)


def _prop_node(b: _Builder, prop) -> int:
    # flat shading: three vertices of its own per triangle, the triangle's normal on each
    tri = np.asarray(prop.vertices, float)[np.asarray(prop.faces)]          # (T, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    keep = np.linalg.norm(n, axis=1) > 1e-14
    tri, n = tri[keep], n[keep]
    v = _yup_vectors(tri.reshape(-1, 3))
    normals = _unit_rows(_yup_vectors(np.repeat(n, 3, axis=0)))
    prim = {"attributes": {"POSITION": b.accessor(v, _FLOAT, "VEC3", _ARRAY_BUFFER, bounds=True),
                           "NORMAL": b.accessor(normals, _FLOAT, "VEC3", _ARRAY_BUFFER)},
            "material": _material(b, prop.name, prop.color)}
    mesh = b.add("meshes", {"name": prop.name, "primitives": [prim]})
    return b.add("nodes", {"name": prop.name, "mesh": mesh})


def camera_matrices(position: np.ndarray, focal: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Z-up camera frames (F, 4, 4): glTF cameras look down their local -Z with +Y up."""
    f = focal - position
    f = f / np.linalg.norm(f, axis=-1, keepdims=True)
    r = np.cross(f, up)
    r = r / np.linalg.norm(r, axis=-1, keepdims=True)
    u = np.cross(r, f)
    m = np.zeros(position.shape[:-1] + (4, 4))
    m[..., :3, 0], m[..., :3, 1], m[..., :3, 2], m[..., :3, 3] = r, u, -f, position
    m[..., 3, 3] = 1.0
    return m


def _yup_camera(m: np.ndarray) -> np.ndarray:
    """A camera frame's *world* side to Y-up: ``C M`` (its local axes already follow glTF's
    camera convention, so they are not conjugated)."""
    return ZUP_TO_YUP @ m


def _camera_node(b: _Builder, shot: Shot) -> int:
    lens = shot.lens
    cam = b.add("cameras", {"name": "camera", "type": "perspective", "perspective": {
        "yfov": float(lens.yfov), "aspectRatio": float(lens.aspect), "znear": 0.05, "zfar": 200.0}})
    m = _yup_camera(camera_matrices(lens.position[None], lens.focal[None], lens.up)[0])
    return b.add("nodes", {"name": "camera", "camera": cam, **_trs(m)})


# ------------------------------------------------------------------------------------------
# animations
# ------------------------------------------------------------------------------------------

def _rotations_and_translations(sk, poses: np.ndarray):
    loc = _yup_matrices(local_transforms(sk, poses))
    return quat_continuous(quat_from_matrix(loc[..., :3, :3]), axis=0), loc[..., :3, 3]


def _align(q: np.ndarray, ref: np.ndarray) -> np.ndarray:
    return np.where((np.sum(q * ref, axis=-1) < 0)[..., None], -q, q)


def _sampler(b: _Builder, anim: dict, time_acc: int, values: np.ndarray, tangents, mode: str,
             kind: str) -> int:
    """A sampler; values (F, n) (or (F, K) weights); CUBICSPLINE stores [in, value, out] per key."""
    if mode == "CUBICSPLINE":
        out = np.stack([tangents, values, tangents], axis=1)  # (F, 3, n)
    else:
        out = values
    acc = b.accessor(out.astype(np.float32), _FLOAT, kind)
    anim["samplers"].append({"input": time_acc, "output": acc, "interpolation": mode})
    return len(anim["samplers"]) - 1


def _animation(b: _Builder, shot: Shot, take, mode: str, joint_nodes, face_node, cam_node) -> None:
    t = np.asarray(take.times, float) - float(take.times[0])
    anim = {"name": take.name, "channels": [], "samplers": []}
    time_acc = b.accessor(t.astype(np.float32), _FLOAT, "SCALAR", bounds=True)
    sk = shot.skeleton
    cubic = mode == "CUBICSPLINE"
    if take.poses is not None and sk is not None:
        poses = np.asarray(take.poses, float)
        q, tr = _rotations_and_translations(sk, poses)
        dq = dt = None
        if cubic:
            vel = np.asarray(take.velocities if take.velocities is not None else np.zeros_like(poses))
            h = 1e-5
            qp, tp = _rotations_and_translations(sk, poses + h * vel)
            qm, tm = _rotations_and_translations(sk, poses - h * vel)
            dq = (_align(qp, q) - _align(qm, q)) / (2 * h)
            dt = (tp - tm) / (2 * h)
        stepped = take.stepped if take.stepped is not None else np.zeros(len(joint_nodes), bool)
        moving = np.asarray(sk.dof_joint)[np.asarray(sk.dof_is_translation)]
        qx = _gltf_quats(q)
        for j, node in enumerate(joint_nodes):
            m = "STEP" if stepped[j] and mode != "STEP" else mode
            s = _sampler(b, anim, time_acc, qx[:, j], None if m != "CUBICSPLINE" else _xyzw(dq[:, j]),
                         m, "VEC4")
            anim["channels"].append({"sampler": s, "target": {"node": node, "path": "rotation"}})
            if j in moving:
                s = _sampler(b, anim, time_acc, tr[:, j], None if m != "CUBICSPLINE" else dt[:, j],
                             m, "VEC3")
                anim["channels"].append({"sampler": s, "target": {"node": node, "path": "translation"}})
    if take.face_weights is not None and face_node is not None:
        # morph weights are sampled every frame: LINEAR (STEP when asked), never cubic
        m = "STEP" if mode == "STEP" else "LINEAR"
        s = _sampler(b, anim, time_acc, np.asarray(take.face_weights, float), None, m, "SCALAR")
        anim["channels"].append({"sampler": s, "target": {"node": face_node, "path": "weights"}})
    if take.camera_position is not None and cam_node is not None and shot.lens is not None:
        cams = _yup_camera(camera_matrices(np.asarray(take.camera_position, float),
                                              np.asarray(take.camera_focal, float), shot.lens.up))
        if np.ptp(cams, axis=0).max() > 1e-9:  # a moving camera gets its own channels
            m = "STEP" if mode == "STEP" else "LINEAR"
            cq = _gltf_quats(quat_continuous(quat_from_matrix(cams[:, :3, :3]), axis=0))
            s = _sampler(b, anim, time_acc, cams[:, :3, 3], None, m, "VEC3")
            anim["channels"].append({"sampler": s, "target": {"node": cam_node, "path": "translation"}})
            s = _sampler(b, anim, time_acc, cq, None, m, "VEC4")
            anim["channels"].append({"sampler": s, "target": {"node": cam_node, "path": "rotation"}})
    if anim["channels"]:
        b.add("animations", anim)


def _prop_channels(b: _Builder, anim: dict | None, take, mode: str, moving) -> None:
    """Translation and rotation channels of the carried props' nodes (``moving``: node and its
    (F, 4, 4) Z-up motion per frame of the take), in the take's animation (``anim``; a new one
    when the take had no channels). Rigid motions are sampled every frame: LINEAR (STEP when
    asked)."""
    t = np.asarray(take.times, float)
    moving = [(node, m) for node, m in moving if len(m) == len(t) and np.ptp(m, axis=0).max() > 1e-12]
    if not moving:
        return
    if anim is None or anim.get("name") != take.name:
        anim = {"name": take.name, "channels": [], "samplers": []}
        b.add("animations", anim)
    time_acc = b.accessor((t - t[0]).astype(np.float32), _FLOAT, "SCALAR", bounds=True)
    m = "STEP" if mode == "STEP" else "LINEAR"
    for node, motion in moving:
        y = _yup_matrices(motion)
        q = _gltf_quats(quat_continuous(quat_from_matrix(y[:, :3, :3]), axis=0))
        s = _sampler(b, anim, time_acc, y[:, :3, 3], None, m, "VEC3")
        anim["channels"].append({"sampler": s, "target": {"node": node, "path": "translation"}})
        s = _sampler(b, anim, time_acc, q, None, m, "VEC4")
        anim["channels"].append({"sampler": s, "target": {"node": node, "path": "rotation"}})


# ------------------------------------------------------------------------------------------
# files
# ------------------------------------------------------------------------------------------

def _json_bytes(doc: dict) -> bytes:
    return json.dumps(doc, separators=(",", ":"), allow_nan=False).encode("utf-8")


def glb_bytes(doc: dict, binary: bytes) -> bytes:
    """A GLB container: header, JSON chunk (space-padded), BIN chunk (zero-padded)."""
    js = _json_bytes(doc)
    js += b" " * ((-len(js)) % 4)
    binary = binary + b"\0" * ((-len(binary)) % 4)
    total = 12 + 8 + len(js) + (8 + len(binary) if binary else 0)
    out = [struct.pack("<III", GLB_MAGIC, 2, total), struct.pack("<II", len(js), _JSON), js]
    if binary:
        out += [struct.pack("<II", len(binary), _BIN), binary]
    return b"".join(out)


def read_glb(data: bytes) -> tuple[dict, bytes]:
    """Split a GLB into its JSON document and BIN chunk; :class:`OutputError` if it is malformed."""
    if len(data) < 20:
        raise OutputError(f"GLB: {len(data)} bytes is shorter than a GLB header")
    magic, version, total = struct.unpack_from("<III", data, 0)
    if magic != GLB_MAGIC or version != 2:
        raise OutputError(f"GLB: magic {magic:#x} / version {version}; expected glTF version 2")
    if total != len(data):
        raise OutputError(f"GLB: header says {total} bytes, the data holds {len(data)}")
    jlen, jtype = struct.unpack_from("<II", data, 12)
    if jtype != _JSON or 20 + jlen > total:
        raise OutputError("GLB: the first chunk is not a complete JSON chunk")
    doc = json.loads(data[20:20 + jlen].decode("utf-8"))
    binary = b""
    off = 20 + jlen
    if off < total:
        blen, btype = struct.unpack_from("<II", data, off)
        if btype != _BIN or off + 8 + blen > total:
            raise OutputError("GLB: the second chunk is not a complete BIN chunk")
        binary = data[off + 8:off + 8 + blen]
    return doc, binary


def check_glb(data: bytes) -> dict:
    """Completeness check of a GLB before it is renamed into place: header, chunks, and every
    buffer view inside the buffer. Returns the JSON document."""
    doc, binary = read_glb(data)
    need = doc["buffers"][0]["byteLength"] if doc.get("buffers") else 0
    if need > len(binary):
        raise OutputError(f"GLB: the buffer declares {need} bytes, the BIN chunk holds {len(binary)}")
    for i, v in enumerate(doc.get("bufferViews", [])):
        if v.get("byteOffset", 0) + v["byteLength"] > need:
            raise OutputError(f"GLB: bufferViews[{i}] runs past the end of the buffer")
    return doc


def publish_mode(tmp: Path) -> None:
    """Temporary files are created 0600; a published file gets the usual 0666 & ~umask."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(tmp, 0o666 & ~mask)


def write_bytes_atomic(path, data: bytes, check=None) -> Path:
    """Write ``data`` to ``path`` through a temporary file; ``check(bytes)`` runs on what was
    written before the rename (it raises to keep the old file)."""
    from kinematics.files import atomic_path
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)
        if check is not None:
            check(tmp.read_bytes())
        publish_mode(tmp)
    return path


def write_glb(shot: Shot, path, interpolation: str = "linear") -> Path:
    """Write ``shot`` as a binary glTF, atomically (checked complete before the rename)."""
    path = Path(path)
    doc, binary = build_gltf(shot, interpolation)
    write_bytes_atomic(path, glb_bytes(doc, binary), check_glb)
    return path


def write_gltf(shot: Shot, path, interpolation: str = "linear") -> Path:
    """Write ``shot`` as ``NAME.gltf`` (JSON) + ``NAME.bin`` (its buffer) beside it, atomically.

    The ``.bin`` is renamed into place first, then the ``.gltf`` that refers to it.
    """
    from kinematics.files import atomic_path
    path = Path(path)
    bin_path = path.with_suffix(".bin")
    doc, binary = build_gltf(shot, interpolation, bin_uri=bin_path.name)
    js = json.dumps(doc, indent=1, allow_nan=False).encode("utf-8")
    # the inner block (the .bin) is renamed into place first
    with atomic_path(path) as tmp_js, atomic_path(bin_path) as tmp_bin:
        tmp_bin.write_bytes(binary)
        tmp_js.write_bytes(js)
        if len(tmp_bin.read_bytes()) != doc["buffers"][0]["byteLength"]:
            raise OutputError(f"{str(bin_path)!r}: incomplete write")
        json.loads(tmp_js.read_text("utf-8"))
        publish_mode(tmp_bin)
        publish_mode(tmp_js)
    return path
