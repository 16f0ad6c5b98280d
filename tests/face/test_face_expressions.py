"""Action units, emotions and contact constraints on the default face."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import face
from face.rig import default_model


@pytest.fixture(scope="module")
def model():
    return default_model()


@pytest.fixture(scope="module")
def rest(model):
    return model.landmark_positions(model.deform(model.defaults))


def lms(model, **controls):
    return model.landmark_positions(face.deform(controls, model=model))


def test_au12_raises_and_widens_mouth_corners(model, rest):
    a = lms(model, au12=1.0)
    for side, sign in (("left", 1), ("right", -1)):
        d = a[f"mouth_corner_{side}"] - rest[f"mouth_corner_{side}"]
        assert d[2] > 0.003  # up
        assert sign * d[1] > 0.002  # outward


def test_au1_raises_inner_brows_more_than_outer(model, rest):
    a = lms(model, au1=1.0)
    for side in ("left", "right"):
        inner = a[f"brow_inner_{side}"][2] - rest[f"brow_inner_{side}"][2]
        outer = a[f"brow_outer_{side}"][2] - rest[f"brow_outer_{side}"][2]
        assert inner > 0.003 and inner > 1.5 * outer


def test_au26_opens_the_lips(model, rest):
    assert rest["upper_lip"][2] - rest["lower_lip"][2] == pytest.approx(0.0, abs=1e-6)
    a = lms(model, au26=1.0)
    assert a["upper_lip"][2] - a["lower_lip"][2] > 0.01


def test_au43_closes_the_eyes(model, rest):
    a = lms(model, au43=1.0)
    for side in ("left", "right"):
        open_gap = np.linalg.norm(rest[f"upper_lid_{side}"] - rest[f"lower_lid_{side}"])
        gap = np.linalg.norm(a[f"upper_lid_{side}"] - a[f"lower_lid_{side}"])
        assert open_gap > 0.005
        assert gap < 0.01 * open_gap


def test_left_only_au_moves_only_the_left_side(model):
    v0 = model.deform(model.defaults)
    for ctl in ("au12_left", "au2_left", "au15_left", "au7_left"):
        v = face.deform({ctl: 1.0}, model=model)
        moved = np.linalg.norm(v - v0, axis=1) > 1e-12
        assert moved.any(), ctl
        assert np.all(v0[moved, 1] >= -1e-12), ctl  # nothing on the right (y < 0) moves


def test_happiness_and_sadness_move_mouth_corners_opposite(model, rest):
    h = lms(model, happiness=1.0)
    s = lms(model, sadness=1.0)
    for side in ("left", "right"):
        dh = h[f"mouth_corner_{side}"][2] - rest[f"mouth_corner_{side}"][2]
        ds = s[f"mouth_corner_{side}"][2] - rest[f"mouth_corner_{side}"][2]
        assert dh > 0.002 and ds < -0.002


def test_same_smile_on_two_conformations(model):
    other = face.FaceModel(face.build_face({"jaw_width": 1.2, "lip_width": 0.85, "nose_length": 1.25,
                                            "chin_to_mouth": 1.15}))
    assert other.mesh.n_vertices == model.mesh.n_vertices
    for m in (model, other):
        r = m.landmark_positions(m.deform(m.defaults))
        a = m.landmark_positions(face.deform({"happiness": 1.0}, model=m))
        for side in ("left", "right"):
            assert a[f"mouth_corner_{side}"][2] - r[f"mouth_corner_{side}"][2] > 0.003


def test_bit_identical_and_batched_equals_single(model):
    rng = np.random.default_rng(0)
    p = model.lower + (model.upper - model.lower) * rng.uniform(size=(5, model.n_params))
    a = model.deform(p)
    b = model.deform(p)
    assert np.array_equal(a, b)
    for i in range(5):
        np.testing.assert_allclose(model.deform(p[i]), a[i], atol=1e-15)
    assert np.isfinite(a).all()


def extreme_params(model, n=24, seed=1):
    """Random corners of the parameter box, plus named worst cases."""
    rng = np.random.default_rng(seed)
    corners = np.where(rng.uniform(size=(n, model.n_params)) < 0.5, model.lower, model.upper)
    named = [face.resolve_controls(model, c)[0] for c in (
        {"au24": 1, "au23": 1, "au26": 1, "au17": 1}, {"au27": 1, "au18": 1, "au22": 1},
        {"mouthRollLower": 1, "mouthRollUpper": 1, "mouthPressLeft": 1, "jawOpen": 1, "mouthClose": 1},
        {"anger": 1, "disgust": 1, "au43": 1, "au64": 1}, {"surprise": 1, "fear": 1, "au5": 1, "au63": 1})]
    return np.concatenate([corners, np.array(named)])


def test_extreme_expressions_no_nan_no_lip_teeth_or_lid_eyeball_penetration(model):
    p = extreme_params(model)
    v = model.deform(p)
    assert np.isfinite(v).all()
    mesh = model.mesh
    arch = mesh.teeth_arch
    # upper lip: in front of the upper teeth's front surface
    up = np.flatnonzero(mesh.lip_upper)
    q = v[:, up]
    inside = np.abs(q[..., 1]) < np.abs(arch["y"]).max()
    xf = np.interp(q[..., 1], arch["y"], arch["upper_front"])
    assert np.all(q[..., 0][inside] >= xf[inside])
    # lower lip: in front of the lower teeth, measured in the deformed lower teeth's own frame
    lo = np.flatnonzero(mesh.lip_lower)
    theta = p[:, model.index("jaw_rotation")]
    for f in range(len(p)):
        ang = np.full((len(lo), 1), -theta[f])
        jf = np.zeros((1, 3, 1))
        jf[0, 0, 0] = 0.004 * model.fu / 0.129 * p[f, model.index("jaw_forward")]
        jf[0, 1, 0] = 0.005 * model.fu / 0.129 * p[f, model.index("jaw_lateral")]
        qq = model._rotate_about_hinge(v[f, lo][:, :, None], ang) - jf
        qq = qq[:, :, 0]
        ins = np.abs(qq[:, 1]) < np.abs(arch["y"]).max()
        xf = np.interp(qq[:, 1], arch["y"], arch["lower_front"])
        assert np.all(qq[ins, 0] >= xf[ins] - 1e-9)
        # nor through the upper incisors, which reach below the contact line
        q = v[f, lo]
        band = (q[:, 2] >= arch["upper_bottom"]) & (np.abs(q[:, 1]) < np.abs(arch["y"]).max())
        assert np.all(q[band, 0] >= np.interp(q[band, 1], arch["y"], arch["upper_front"]))
    # and the teeth really are where the arch says: deformed upper-teeth front matches the table
    ut = v[:, mesh.part_ranges["upper_teeth"]]
    assert np.all(ut[..., 0] <= np.interp(ut[..., 1], arch["y"], arch["upper_front"]) + 1e-6)
    # lids never inside the eyeball
    for eye in mesh.eyes:
        for sl in (eye.upper, eye.lower):
            r = np.linalg.norm(v[:, sl] - eye.centre, axis=-1)
            assert r.min() >= eye.radius


def test_teeth_and_tongue_ride_with_the_jaw(model):
    p = model.params(jaw_rotation=0.3)
    v0 = model.deform(model.defaults)
    v = model.deform(p)
    lt = model.mesh.part_ranges["lower_teeth"]
    ut = model.mesh.part_ranges["upper_teeth"]
    assert np.array_equal(v[ut], v0[ut])
    # rigid: pairwise distances kept, and all of it rotated by the same angle about the hinge
    a, b = v0[lt], v[lt]
    d0 = np.linalg.norm(a[:50, None] - a[None, :50], axis=-1)
    d1 = np.linalg.norm(b[:50, None] - b[None, :50], axis=-1)
    np.testing.assert_allclose(d0, d1, atol=1e-12)
    from scipy.spatial.transform import Rotation
    R = Rotation.from_rotvec(model.hinge_axis * 0.3).as_matrix()
    expect = (a - model.hinge_point) @ R.T + model.hinge_point
    np.testing.assert_allclose(b, expect, atol=1e-12)
    tg = model.mesh.part_ranges["tongue"]
    np.testing.assert_allclose(v[tg], (v0[tg] - model.hinge_point) @ R.T + model.hinge_point, atol=1e-12)


def test_params_validation(model):
    from kinematics.errors import LimitError, UnknownNameError
    with pytest.raises(UnknownNameError, match="jaw_rotation"):
        model.params(jaw_rotaton=0.1)
    with pytest.raises(LimitError, match=r"jaw_rotation.*range"):
        model.params(jaw_rotation=1.0)
    from kinematics.errors import ShapeError
    with pytest.raises(ShapeError, match="non-finite"):
        model.deform(np.full(model.n_params, np.nan))
    with pytest.raises(ShapeError, match="P ="):
        model.deform(np.zeros(3))


def test_muscle_order_does_not_matter_on_the_face(model):
    shuffled = face.FaceModel(model.mesh, muscles=list(reversed(model.muscles)))
    rng = np.random.default_rng(5)
    values = {mu.name: float(rng.uniform()) for mu in model.muscles}
    values.update(jaw_rotation=0.2, mouth_expression_left=0.5)
    np.testing.assert_allclose(shuffled.deform(shuffled.params(values)), model.deform(model.params(values)),
                               atol=1e-15)


@settings(max_examples=30)
@given(st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8))
def test_random_faces_finite_and_contacts_hold(u):
    model = default_model()
    rng = np.random.default_rng(int(1e6 * u[0]))
    p = model.lower + (model.upper - model.lower) * rng.uniform(size=model.n_params)
    # push a few mouth and lid parameters to their extremes
    for name, x in zip(("jaw_rotation", "lip_roll_lower", "lip_roll_upper", "orbicularis_oris",
                        "eyelid_opening_left", "eye_pitch_left", "lips_together"), u[1:]):
        i = model.index(name)
        p[i] = model.lower[i] if x < 0.5 else model.upper[i]
    v = model.deform(p)
    assert np.isfinite(v).all()
    arch = model.mesh.teeth_arch
    q = v[model.mesh.lip_upper]
    ins = np.abs(q[:, 1]) < np.abs(arch["y"]).max()
    assert np.all(q[ins, 0] >= np.interp(q[ins, 1], arch["y"], arch["upper_front"]))
    for eye in model.mesh.eyes:
        for sl in (eye.upper, eye.lower):
            assert np.linalg.norm(v[sl] - eye.centre, axis=-1).min() >= eye.radius
