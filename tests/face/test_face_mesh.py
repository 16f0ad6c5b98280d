"""The procedural head: parts, topology, landmarks, conformation; a user's own mesh."""

import numpy as np
import pytest
import trimesh

import face
from face.landmarks import CLI_LANDMARKS, REQUIRED_LANDMARKS
from kinematics.errors import DataFileError, LimitError, UnknownNameError


@pytest.fixture(scope="module")
def mesh():
    return face.default_face()


def test_parts_closed_and_labelled(mesh):
    assert mesh.n_vertices >= 5000
    assert set(mesh.part_names) == set(face.PARTS)
    for name in mesh.part_names:
        tm = mesh.to_trimesh(part=name)
        assert tm.is_watertight, name
        assert tm.is_winding_consistent, name
        assert tm.volume > 0, name  # outward
        assert np.all(mesh.part[mesh.part_ranges[name]] == mesh.part_names.index(name))
    assert mesh.colors.shape == (mesh.n_vertices, 4)
    # the eyeballs show a pupil (dark), an iris and a sclera (light)
    ball = mesh.colors[mesh.part_ranges["eyeball_left"], :3].astype(int).sum(1)
    assert ball.min() < 60 and ball.max() > 600


def test_face_frame_and_landmarks(mesh):
    v = mesh.vertices
    lm = {k: v[i] for k, i in mesh.landmarks.items()}
    for k in REQUIRED_LANDMARKS + CLI_LANDMARKS:
        assert k in lm
    assert abs(lm["chin"][2]) < 0.01 and 0.07 < lm["chin"][0] < 0.11
    assert v[:, 2].max() == pytest.approx(0.2275, abs=0.004)
    assert lm["nose_tip"][0] == v[mesh.part_ranges["skin"], 0].max()
    assert lm["mouth_corner_left"][1] > 0 > lm["mouth_corner_right"][1]
    np.testing.assert_allclose(lm["mouth_corner_left"] * [1, -1, 1], lm["mouth_corner_right"], atol=1e-9)
    assert lm["brow_inner_left"][2] > lm["upper_lid_left"][2] > lm["lower_lid_left"][2] > lm["nose_tip"][2]
    assert lm["nose_tip"][2] > lm["upper_lip"][2] > lm["chin"][2]


def test_conformation_changes_positions_not_topology(mesh):
    other = face.build_face({"nose_length": 1.3, "jaw_width": 0.8, "eye_separation": 1.1,
                             "cheekbone_left": 1.0})
    assert np.array_equal(other.faces, mesh.faces)
    assert not np.allclose(other.vertices, mesh.vertices)
    lm0 = mesh.vertices[mesh.landmarks["nose_tip"]]
    lm1 = other.vertices[other.landmarks["nose_tip"]]
    assert lm1[0] > lm0[0] + 0.003


def test_resolution_setting():
    lo = face.build_face(resolution=0.6)
    assert lo.n_vertices < face.default_face().n_vertices
    assert all(lo.to_trimesh(part=p).is_watertight for p in ("skin", "upper_teeth", "eyeball_left"))


def test_conformation_validation():
    with pytest.raises(UnknownNameError, match="jaw_width"):
        face.build_face({"jaw_widht": 1.0})
    with pytest.raises(LimitError, match=r"nose_length.*\[0.8, 1.3\]"):
        face.build_face({"nose_length": 3.0})
    with pytest.raises(LimitError, match="resolution"):
        face.build_face(resolution=10)
    table = face.conformation_params()
    assert {"cheekbone_left", "cheekbone_right", "jaw_width", "eye_separation"} <= set(table)
    assert all(p.min <= p.default <= p.max for p in table.values())


def test_user_mesh_with_landmarks_gets_muscles_and_aus(tmp_path, mesh):
    # a user's mesh: the default skin exported as OBJ with a landmark YAML of vertex indices
    sk = mesh.part_ranges["skin"]
    tm = trimesh.Trimesh(mesh.vertices[sk], mesh.part_faces["skin"] - sk.start, process=False)
    obj = tmp_path / "me.obj"
    tm.export(obj)
    lm = {k: int(mesh.landmarks[k]) for k in REQUIRED_LANDMARKS if mesh.landmarks[k] < sk.stop}
    # brows and lids are separate parts on the procedural head: use the nearest skin vertices
    for k in REQUIRED_LANDMARKS:
        if k not in lm:
            lm[k] = int(np.argmin(np.linalg.norm(mesh.vertices[sk] - mesh.vertices[mesh.landmarks[k]], axis=1)))
    # a user marks points on the lips' surfaces (here the lips touch, so use their outer points)
    lm["upper_lip"] = int(mesh.landmarks["upper_lip_top"])
    lm["lower_lip"] = int(mesh.landmarks["lower_lip_bottom"])
    y = tmp_path / "me.yaml"
    y.write_text("landmarks:\n" + "".join(f"  {k}: {v}\n" for k, v in lm.items()))
    user = face.load_user_face(obj, y)
    m = face.FaceModel(user)
    r = m.landmark_positions(m.deform(m.defaults))
    a = m.landmark_positions(face.deform({"au12": 1.0}, model=m))
    assert a["mouth_corner_left"][2] > r["mouth_corner_left"][2] + 0.002
    b = m.landmark_positions(face.deform({"au26": 1.0}, model=m))
    gap0 = r["upper_lip"][2] - r["lower_lip"][2]
    assert b["upper_lip"][2] - b["lower_lip"][2] > gap0 + 0.005
    y.write_text("landmarks: {chin: 3}\n")
    with pytest.raises(DataFileError, match="missing landmarks"):
        face.load_user_face(obj, y)
    y.write_text("".join(f"{k}: {v}\n" for k, v in {**lm, "chin": 10 ** 7}.items()))
    with pytest.raises(LimitError, match="chin"):
        face.load_user_face(obj, y)


def test_colour_conformation():
    from kinematics.errors import ShapeError
    m = face.build_face(colors={"iris": (120, 80, 40), "skin": (200, 150, 120)}, resolution=0.6)
    assert tuple(m.colors[0, :3]) == (200, 150, 120)
    lid = m.colors[m.part_ranges["upper_lid_left"], :3]
    assert np.all(lid == lid[0]) and lid[0, 0] == 190
    iris = m.colors[m.part_ranges["eyeball_left"], :3]
    assert (iris == (120, 80, 40)).all(1).any()
    with pytest.raises(UnknownNameError, match="iris"):
        face.build_face(colors={"irs": (1, 2, 3)})
    with pytest.raises(ShapeError, match="0..255"):
        face.build_face(colors={"iris": (1, 2, 300)})
