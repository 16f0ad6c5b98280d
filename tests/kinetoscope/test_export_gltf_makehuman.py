"""glTF export of the MakeHuman body: its own mesh skinned on the fitted skeleton.

Oracles: the Khronos validator (skin, accessors, normalised weights, inverse bind matrices) and
the glTF spec's skinning evaluated here from pygltflib's reading of the file (node TRS from the
animation keys, vertex = sum of w * world(joint) @ IBM @ position) with scipy's quaternions.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

pygltflib = pytest.importorskip("pygltflib")  # the test extra

from figures import human
from figures.export import to_gltf_frame
from kinematics.clip import Clip
from kinematics.curves import Key
from kinetoscope.export import shot_from_clips
from kinetoscope.export.gltf import write_glb
from kinetoscope.export.validator import codes, validate

_NP = {5126: np.float32, 5125: np.uint32, 5123: np.uint16, 5121: np.uint8}
_N = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def _accessor(g, index) -> np.ndarray:
    a = g.accessors[index]
    v = g.bufferViews[a.bufferView]
    n = _N[a.type]
    return np.frombuffer(g.binary_blob(), _NP[a.componentType], count=a.count * n,
                         offset=(v.byteOffset or 0) + (a.byteOffset or 0)).reshape(a.count, n)


def _node_worlds(g, key: int):
    """Node -> world matrix at animation key ``key`` (the spec's TRS from the sampler outputs)."""
    anim = g.animations[0]
    over = {(c.target.node, c.target.path): _accessor(g, anim.samplers[c.sampler].output).astype(float)
            for c in anim.channels if c.target.path in ("rotation", "translation")}
    parent = {c: i for i, n in enumerate(g.nodes) for c in (n.children or [])}
    world: dict = {}

    def world_of(i):
        if i not in world:
            n = g.nodes[i]
            t = over[(i, "translation")][key] if (i, "translation") in over else (n.translation or [0, 0, 0])
            r = over[(i, "rotation")][key] if (i, "rotation") in over else (n.rotation or [0, 0, 0, 1])
            m = np.eye(4)
            m[:3, :3] = Rotation.from_quat(r).as_matrix() * np.asarray(n.scale or [1, 1, 1])
            m[:3, 3] = t
            world[i] = m if i not in parent else world_of(parent[i]) @ m
        return world[i]

    return world_of


def _spec_skinning(g, key: int) -> np.ndarray:
    """The skinned mesh at animation key ``key``, evaluated as the glTF spec defines it."""
    world_of = _node_worlds(g, key)
    node = next(i for i, n in enumerate(g.nodes) if n.skin is not None)
    skin = g.skins[g.nodes[node].skin]
    prim = g.meshes[g.nodes[node].mesh].primitives[0]
    pos = _accessor(g, prim.attributes.POSITION).astype(float)
    joints = _accessor(g, prim.attributes.JOINTS_0).astype(int)
    weights = _accessor(g, prim.attributes.WEIGHTS_0).astype(float)
    ibm = _accessor(g, skin.inverseBindMatrices).astype(float).reshape(-1, 4, 4).transpose(0, 2, 1)
    jm = np.stack([world_of(j) for j in skin.joints]) @ ibm
    ph = np.concatenate([pos, np.ones((len(pos), 1))], axis=1)
    moved = np.einsum("vkij,vj->vki", jm[joints], ph)[..., :3]
    return np.einsum("vk,vki->vi", weights, moved)


def test_makehuman_body_exports_skinned_and_validates(tmp_path):
    fig = human.build(height=1.62, mass=60.0, build="average", sex="female", age=40)
    body = fig.surface
    sk = fig.skeleton
    # the zero pose (the engine's rest, arms down) and a wave: the file must carry both
    wave = Clip(sk, {"right_shoulder.pivot": [Key(0, 0.0), Key(1, 1.4)],
                     "left_elbow.flexion": [Key(0, 0.0), Key(1, 1.2)]}, name="wave", fps=2)
    shot = shot_from_clips(fig, [wave])
    assert shot.skin is body.skin  # the MakeHuman mesh itself, not the volume skin
    path = write_glb(shot, tmp_path / "mh.glb")
    report = validate(path)
    assert (report["issues"]["numErrors"], report["issues"]["numWarnings"]) == (0, 0), codes(report)
    assert report["info"]["hasSkins"] and report["info"]["maxInfluences"] == 4

    g = pygltflib.GLTF2().load(str(path))
    node = next(n for n in g.nodes if n.skin is not None)
    skin = g.skins[node.skin]
    prim = g.meshes[node.mesh].primitives[0]
    w = _accessor(g, prim.attributes.WEIGHTS_0)
    assert len(w) == 13380 and w.shape[1] == 4
    assert np.abs(w.sum(axis=1, dtype=np.float64) - 1).max() < 2e-7  # normalised in float32
    assert len(skin.joints) == sk.n_joints
    # the mesh is stored in its bind (A-) pose, and the inverse bind matrices undo it
    pos = _accessor(g, prim.attributes.POSITION).astype(float)
    assert np.abs(pos - to_gltf_frame(body.skin.vertices)).max() < 1e-6
    # every key, skinned as the spec says, is our linear-blend skin of that pose
    poses = shot.takes[0].poses
    assert np.ptp(poses) > 1.0
    for k in range(len(poses)):
        ours = to_gltf_frame(body.skin.deform(sk.fk(poses[k]), "lbs"))
        theirs = _spec_skinning(g, k)
        assert np.linalg.norm(theirs - ours, axis=-1).max() < 1e-4
    # at key 0 (the zero pose) the arms hang down: the hand comes in from the A-pose's spread
    # towards the thigh (the figure's left, our +Y, is glTF's -Z)
    hand = body.skin.joints[:, 0] == sk.joint_index("left_wrist")
    out_bind = -pos[hand, 2].min()  # farthest out, m
    out_rest = -_spec_skinning(g, 0)[hand, 2].min()
    assert out_rest < out_bind - 0.15 and out_rest < 0.3, (out_rest, out_bind)


SCENE = """fps: 4
duration: 0.75
figure: {representation: surface, height: 1.70}
face: {enabled: true, blinks: false}
keys:
  left_elbow.flexion: [[0, 0, linear], [0.75, 90]]
  face.blink: [[0, 0, linear], [0.25, 1], [0.5, 0]]
  face.viseme: [[0, sil, constant], [0.5, aa, constant]]
"""


def test_surface_scene_exports_the_body_and_the_face_as_drawn(tmp_path):
    """A ``representation: surface`` scene exports the MakeHuman body (not the volume figure),
    and the face node is the rig's eyes, lids, teeth and tongue where the renderer draws them on
    MakeHuman's head (not a second face): at every key, from the file, within the morph fit."""
    from face.mesh import PARTS
    from face.rig import default_model
    from kinetoscope.export.sampling import shot_from_scene
    from kinetoscope.scene import load_scene_text

    sc = load_scene_text(SCENE)
    shot = shot_from_scene(sc, 4, "facs")
    fig = sc.figure
    assert fig.surface is not None and shot.skin is fig.surface.skin
    # the FACS morphs reproduce the drawn face up to what they cannot span ("aa" is not a sum of
    # action units); the neutral and the blink exactly (keys 0 and 1 below)
    assert shot.face_residual_m < 0.003
    path = write_glb(shot, tmp_path / "surface.glb")
    report = validate(path)
    assert (report["issues"]["numErrors"], report["issues"]["numWarnings"]) == (0, 0), codes(report)
    g = pygltflib.GLTF2().load(str(path))
    fi = next(i for i, n in enumerate(g.nodes) if n.name == "face")
    prim = g.meshes[g.nodes[fi].mesh].primitives[0]
    idx = _accessor(g, prim.indices).ravel()
    skin_part = default_model().mesh.part_mask("skin")
    assert "skin" in PARTS and not np.any(skin_part[idx])  # no second face skin
    base = _accessor(g, prim.attributes.POSITION).astype(float)
    targets = np.stack([_accessor(g, t["POSITION"]).astype(float) for t in prim.targets])
    anim = g.animations[0]
    ch = next(c for c in anim.channels if c.target.path == "weights")
    n_keys = g.accessors[anim.samplers[0].input].count
    w = _accessor(g, anim.samplers[ch.sampler].output).astype(float).reshape(n_keys, -1)
    drawn = next(d for d in sc.animations(4)[0].deform if d.name == "face")
    used = np.unique(idx)
    assert n_keys == len(drawn.points) >= 3
    for k in range(n_keys):
        m = _node_worlds(g, k)(fi)
        local = base + np.einsum("k,kvc->vc", w[k], targets)
        pts = local @ m[:3, :3].T + m[:3, 3]
        err = np.linalg.norm(pts[used] - to_gltf_frame(drawn.points[k])[used], axis=-1).max()
        assert err < (1e-4 if k < 2 else 2.5 * shot.face_residual_m), (k, err)
    assert np.ptp(w) > 0.5  # the blink and the "aa" are in the weights
