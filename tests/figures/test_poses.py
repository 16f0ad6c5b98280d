"""The pose library and pose scripting."""

import numpy as np
import pytest

from figures import human, poses
from kinematics.errors import DataFileError, LimitError, ShapeError, UnknownNameError

FIG = human.build()
SK = FIG.skeleton
REQUIRED = {"anatomical", "t_pose", "a_pose", "relaxed_stand", "sit", "crouch", "reach_forward", "wave",
            "walk_contact", "walk_down", "walk_passing", "walk_up"}


def test_library_has_the_required_poses():
    assert REQUIRED <= set(poses.names())


@pytest.mark.parametrize("name", sorted(REQUIRED))
def test_every_pose_loads_validates_and_stands_on_the_floor(name):
    q = poses.load(name, FIG)
    assert q.shape == (SK.n_dofs,)
    SK.validate(q)
    poses.validate(FIG, q)
    feet = SK.site_positions(q, list(poses.FOOT_SITES))[:, 2]
    assert feet.min() == pytest.approx(0.0, abs=1e-12)
    np.testing.assert_array_equal(FIG.pose(name), q)
    doc = poses.read(name)
    assert doc["description"]
    for dof in doc["angles"]:
        assert dof in SK.dofs


def test_known_library_poses():
    t = poses.load("t_pose", FIG)
    tip = SK.site_positions(t, ["left_fingertip", "right_fingertip"])
    assert tip[0, 1] > 0.7 and tip[1, 1] < -0.7
    np.testing.assert_allclose(tip[:, 2], 0.818 * 1.75, atol=1e-9)
    palm = SK.fk(t)[SK.joint_index("left_wrist"), :3, 0]  # the palm faces local +X at rest
    np.testing.assert_allclose(palm, [0, 0, -1], atol=1e-12)  # palms down
    wave = poses.load("wave", FIG)
    assert SK.site_positions(wave, ["right_hand"])[0, 2] > SK.site_positions(wave, ["head_top"])[0, 2] - 0.2
    sit = poses.load("sit", FIG)
    knee, hip = (SK.joint_positions(sit)[SK.joint_index(n)] for n in ("left_knee", "left_thigh"))
    assert knee[2] == pytest.approx(hip[2]) and knee[0] > hip[0]
    crouch = poses.load("crouch", FIG)
    assert SK.site_positions(crouch, ["head_top"])[0, 2] < 0.7 * 1.75


def test_walk_cycle_phases():
    z = {n: SK.joint_positions(poses.load(n, FIG))[0, 2] for n in ("walk_contact", "walk_down", "walk_passing", "walk_up")}
    assert z["walk_down"] < z["walk_contact"] < z["walk_up"]
    contact = poses.load("walk_contact", FIG)
    heel = SK.site_positions(contact, ["right_heel", "left_toe_tip"])
    assert heel[0, 0] > 0.2 and heel[1, 0] < -0.2  # right heel ahead, left toes behind
    np.testing.assert_allclose(heel[:, 2], 0.0, atol=5e-3)  # both on the ground


def test_mirror_library_pose():
    wave = poses.load("wave", FIG)
    left = poses.mirror(FIG, wave)
    SK.validate(left)
    a = SK.site_positions(wave, ["right_hand"])[0]
    b = SK.site_positions(left, ["left_hand"])[0]
    np.testing.assert_allclose(b, a * [1, -1, 1], atol=1e-12)
    np.testing.assert_allclose(poses.mirror(FIG, left), wave, atol=0)


def test_set_blend_dicts():
    q = poses.set_dofs(FIG, SK.defaults, {"left_elbow.flexion": 30}, degrees=True)
    assert q[SK.dof_index("left_elbow.flexion")] == pytest.approx(np.pi / 6)
    q2 = poses.set_dofs(SK, q, {"left_elbow.flexion": 0.5})
    assert q2[SK.dof_index("left_elbow.flexion")] == 0.5 and q[SK.dof_index("left_elbow.flexion")] != 0.5
    d = poses.to_dict(SK, q, changed_only=True, degrees=True)
    assert d == pytest.approx({"left_elbow.flexion": 30.0})
    np.testing.assert_allclose(poses.from_dict(SK, d, degrees=True), q)
    np.testing.assert_allclose(poses.from_dict(SK, poses.to_dict(SK, q2)), q2)
    a, b = poses.load("walk_contact", FIG), poses.load("walk_passing", FIG)
    np.testing.assert_allclose(poses.blend([a, b], 0.0), a)
    np.testing.assert_allclose(poses.blend([a, b], 0.25), 0.75 * a + 0.25 * b)
    np.testing.assert_allclose(poses.blend([a, b, b], [2, 1, 1]), 0.5 * a + 0.5 * b)
    with pytest.raises(ShapeError):
        poses.blend([a, b, a], 0.5)
    with pytest.raises(LimitError):
        poses.blend([a, b], [1, -1])


def test_errors():
    with pytest.raises(UnknownNameError, match="did you mean 't_pose'"):
        poses.load("t_pos", FIG)
    with pytest.raises(UnknownNameError, match="left_elbow.flexion"):
        poses.set_dofs(FIG, SK.defaults, {"left_elbow.flex": 3})
    with pytest.raises(LimitError, match="left_elbow.flexion = .* outside"):
        poses.validate(FIG, poses.set_dofs(FIG, SK.defaults, {"left_elbow.flexion": 170}, degrees=True))


def test_bad_pose_file(tmp_path, monkeypatch):
    import shutil

    from kinematics import data

    for f in data.data_dir().glob("*.yaml"):
        shutil.copy(f, tmp_path / f.name)
    (tmp_path / "poses").mkdir()
    (tmp_path / "poses" / "broken.yaml").write_text("angles: {left_elbow.flexion: .nan}\n")
    (tmp_path / "poses" / "typo.yaml").write_text("angels: {}\n")
    monkeypatch.setenv("KINETOSCOPE_DATA", str(tmp_path))
    data.data_dir.cache_clear()
    poses._read_cached.cache_clear()
    try:
        with pytest.raises(DataFileError, match="broken.yaml.*not a finite"):
            poses.read("broken")
        with pytest.raises(DataFileError, match="unknown field.*angels"):
            poses.read("typo")
    finally:
        monkeypatch.delenv("KINETOSCOPE_DATA")
        data.data_dir.cache_clear()
        poses._read_cached.cache_clear()
