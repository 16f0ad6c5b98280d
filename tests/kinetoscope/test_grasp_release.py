"""A grasp that ends lets go: the fingers open off the object, then relax to the scene's hand
shape, and the object stays where it was put down; exporters move a carried prop with the hand
(glTF, checked by the Khronos validator, so the web player too; USD)."""

import json

import numpy as np
import pytest
import trimesh

from figures import geometry, hand_poses
from figures.grasp import CONTACT_TOLERANCE
from figures.hand_tree import DIGITS, finger_dofs
from kinetoscope.scene import load_scene_text
from kinetoscope.scene_grasp import carried_tracks

# pick the cup up 6 cm, put it back down, let go (fingers open 2.2-2.55 s, relaxed by 3.2 s)
SCENE = """
name: release
fps: 10
duration: 3.6
size: 160x120
figure: {representation: volume}
face: {enabled: false}
props:
  - {name: table, type: box, position: [0.58, -0.40, 0.0], size: [0.45, 0.55, 0.80], avoid: false}
  - {name: cup, type: cylinder, position: [0.42, -0.30, 0.80], radius: 0.04, height: 0.10, avoid: false}
ik:
  - {task: pin, effector: left_foot}
  - {task: pin, effector: right_foot}
hands:
  pose: relaxed
  grasp:
    - {object: cup, hand: right, kind: power, start: 0.2, blend: 1.0, end: 3.2}
  carry:
    - {object: cup, hand: right, start: 1.3, end: 1.7, offset: [0.0, 0.0, 0.06]}
    - {object: cup, hand: right, start: 1.7, end: 2.1, offset: [0.0, 0.0, -0.06]}
"""
LET_GO, OPEN, END = 2.2, 2.55, 3.2


@pytest.fixture(scope="module")
def released():
    sc = load_scene_text(SCENE, "release.yaml")
    times = sc.times()
    poses, report = sc.poses(times)
    return sc, times, poses, report


def test_the_fingers_open_then_relax_when_the_grasp_ends(released):
    sc, times, poses, report = released
    sk = sc.figure.skeleton
    fidx = sk.dof_indices(finger_dofs(sk, "right"))
    relaxed = hand_poses.hand_pose(sc.figure, "relaxed", side="right", pose=poses)[:, fidx]
    opened = hand_poses.hand_pose(sc.figure, "open", side="right", pose=poses)[:, fidx]
    held = (times > 1.25) & (times < LET_GO - 1e-9)
    closed = poses[held][0, fidx]
    assert np.allclose(poses[held][:, fidx], closed)                  # held closed until the release
    assert np.abs(closed - relaxed[held][0]).max() > np.radians(15)  # (and closed is not relaxed)
    opening = np.abs(poses[:, fidx] - opened).max(axis=1)
    near_open = np.argmin(np.abs(times - OPEN))
    assert opening[near_open - 1: near_open + 2].min() < np.radians(1.0)   # fully open at 35 %
    after = times >= END - 1e-9
    assert np.allclose(poses[after][:, fidx], relaxed[after], atol=1e-9)   # the relaxed hand
    # blended, no pop: no frame makes more than half of a finger DOF's whole change (closed ->
    # open -> relaxed; a smoothstep over 3.5 frames peaks at 43 %)
    rel = (times >= LET_GO - 0.1) & (times <= END + 0.1)
    step = np.abs(np.diff(poses[rel][:, fidx], axis=0)).max(axis=0)
    whole = np.abs(closed - opened[0]) + np.abs(opened[0] - relaxed[0])
    moving = whole > np.radians(5)
    assert np.all(step[moving] < 0.5 * np.maximum(np.abs(closed - opened[0]), np.abs(opened[0] - relaxed[0]))[moving])
    # while the fingers open the wrist still holds its grasp frame; then it lets the task go
    res = report["residual_m"][:, -1]
    opening_frames = (times >= LET_GO) & (times <= OPEN)
    assert np.nanmax(res[opening_frames]) < 1e-3
    assert np.all(np.isnan(res[after]))


def test_no_finger_enters_the_cup_while_letting_go_and_the_cup_stays(released):
    sc, times, poses, _ = released
    world = sc.figure.skeleton.fk(poses)
    track = carried_tracks(sc, times, world)[0]
    cup0 = np.asarray(sc.props["cup"].vertices)
    # lifted, put back on the table, then left there
    assert track.points[:, :, 2].min(axis=1).max() == pytest.approx(0.86, abs=0.002)
    assert len(carried_tracks(sc, times, world)) == 1                  # one cup, two carries
    gone = times >= LET_GO
    assert np.allclose(track.points[gone], cup0[None], atol=1e-4)      # back where it stood
    assert np.ptp(track.points[gone], axis=0).max() < 1e-12           # and left there
    meshes = {k: m for k, m in geometry.volume_meshes(sc.figure, detail=1).items()
              if k.startswith("right_") and k.split("_")[1] in ("hand",) + DIGITS}
    cup = trimesh.Trimesh(cup0, np.asarray(sc.props["cup"].faces))
    v, _ = geometry.posed_vertices(meshes, world[gone])
    flat = v.reshape(-1, 3)
    lo, hi = cup.bounds
    near = np.all((flat >= lo - 0.005) & (flat <= hi + 0.005), axis=1)
    if near.any():
        assert trimesh.proximity.signed_distance(cup, flat[near]).max() <= CONTACT_TOLERANCE + 0.0005


def _gltf_node_path(doc, binary, node, path):
    """(times, values) of a node's animated ``path`` read back from the buffer."""
    anim = doc["animations"][0]
    ch = next(c for c in anim["channels"] if c["target"] == {"node": node, "path": path})
    smp = anim["samplers"][ch["sampler"]]

    def read(i):
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc["type"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        return np.frombuffer(binary, np.float32, acc["count"] * width, start).reshape(acc["count"], -1)

    return read(smp["input"])[:, 0], read(smp["output"])


def test_gltf_animates_the_carried_prop_with_the_hand(released, tmp_path):
    from figures.export import to_gltf_frame
    from kinetoscope.export.gltf import build_gltf, write_glb
    from kinetoscope.export.sampling import shot_from_scene
    from kinetoscope.export.validator import codes, validate
    sc, times, poses, _ = released
    shot = shot_from_scene(sc, face_set=None)
    doc, binary = build_gltf(shot)
    node = next(i for i, n in enumerate(doc["nodes"]) if n["name"] == "cup")
    t, tr = _gltf_node_path(doc, binary, node, "translation")
    _, rot = _gltf_node_path(doc, binary, node, "rotation")
    assert np.allclose(t, times - times[0], atol=1e-5)
    # the oracle: the cup's drawn track (its vertices moved with the wrist), Y-up
    track = carried_tracks(sc, times, sc.figure.skeleton.fk(poses))[0]
    mesh = doc["meshes"][doc["nodes"][node]["mesh"]]
    acc = doc["accessors"][mesh["primitives"][0]["attributes"]["POSITION"]]
    centre0 = 0.5 * (np.asarray(acc["min"]) + np.asarray(acc["max"]))         # the node's mesh
    centre = to_gltf_frame(0.5 * (track.points.min(axis=1) + track.points.max(axis=1)))
    from scipy.spatial.transform import Rotation
    moved = Rotation.from_quat(rot).apply(centre0) + tr                          # node TRS applied
    assert np.abs(moved - centre).max() < 1e-4
    assert np.ptp(tr[:, 1]) == pytest.approx(0.06, abs=0.002)                   # up 6 cm and back
    wrist = to_gltf_frame(sc.figure.skeleton.fk(poses)[:, sc.figure.skeleton.joint_index("right_wrist"), :3, 3])
    carry = (times > 1.3) & (times < 2.1)
    step_cup, step_wrist = np.diff(moved[carry], axis=0), np.diff(wrist[carry], axis=0)
    assert np.abs(step_cup - step_wrist).max() < 0.01                          # with the hand
    report = validate(write_glb(shot, tmp_path / "release.glb"))
    assert (report["issues"]["numErrors"], report["issues"]["numWarnings"]) == (0, 0), codes(report)
    assert report["info"]["animationCount"] == 1
    assert json.dumps(doc)  # the document is plain JSON


def test_usd_moves_the_carried_prop(released, tmp_path):
    pxr = pytest.importorskip("pxr")  # the optional extra `usd`
    from kinetoscope.export.sampling import shot_from_scene
    from kinetoscope.export.usd import validate_usd, write_usd
    sc, times, poses, _ = released
    shot = shot_from_scene(sc, face_set=None)
    path = write_usd(shot, tmp_path / "release.usda")
    assert validate_usd(path) == []
    stage = pxr.Usd.Stage.Open(str(path))
    prim = stage.GetPrimAtPath("/Root/Props/cup")
    xf = pxr.UsdGeom.Xformable(prim)
    track = carried_tracks(sc, times, sc.figure.skeleton.fk(poses))[0]
    pts = np.asarray(pxr.UsdGeom.Mesh(prim).GetPointsAttr().Get(), float)
    for f in (0, int(np.argmin(np.abs(times - 1.7))), len(times) - 1):
        m = np.asarray(xf.ComputeLocalToWorldTransform(float(f)), float)   # row vectors
        world = pts @ m[:3, :3] + m[3, :3]
        assert np.abs(world - track.points[f]).max() < 1e-4, f
