"""The one unit-quaternion check (issue 21: "unit quaternions are checked three different ways").

``kinematics.rotations.check_unit_quat`` is the validator; its strict form (norm within
``UNIT_TOLERANCE`` of 1) guards every function that needs a rotation and rotation-channel keys, its
lenient form (``tolerance=None``: any non-zero quaternion normalised) reads skeleton rest / site
rotations and IK rotation targets. The oracle for normalisation is scipy's ``Rotation``.
"""

import ast
import inspect
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

from kinematics import ik, validate
from kinematics.errors import ShapeError, SkeletonError
from kinematics.rotation_channel import RotationChannel
from kinematics.rotations import UNIT_TOLERANCE, check_unit_quat, quat_normalize
from kinematics.skeleton import Joint, Site, Skeleton

ROOT = Path(__file__).resolve().parents[2]

finite = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


def _scipy_unit(q):
    """scipy's normalisation of (w, x, y, z), back in (w, x, y, z), sign as given."""
    return Rotation.from_quat(np.asarray(q), scalar_first=True).as_quat(canonical=False, scalar_first=True)


# ---- strict ------------------------------------------------------------------------------------


@given(arrays(np.float64, (5, 4), elements=finite).filter(lambda a: np.all(np.linalg.norm(a, axis=1) > 1e-3)),
       st.floats(-0.99, 0.99))
@settings(max_examples=60, deadline=None)
def test_strict_accepts_within_the_tolerance_and_renormalises(q, frac):
    q = q / np.linalg.norm(q, axis=1, keepdims=True) * (1.0 + frac * UNIT_TOLERANCE)
    out = check_unit_quat(q)
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(out, _scipy_unit(q), atol=1e-12)


def test_strict_refuses_beyond_the_tolerance_naming_field_index_value_and_norm():
    q = np.array([[1.0, 0, 0, 0], [0.9, 0.1, 0.3, 0.2]])
    with pytest.raises(ShapeError, match=r"^keys: non-unit quaternion \[0\.9 0\.1 0\.3 0\.2\] at index \(1,\) "
                                         r"has norm 0\.974679;.*within 0\.001 of 1"):
        check_unit_quat(q, "keys")
    # just outside the documented tolerance is refused, just inside passes
    with pytest.raises(ShapeError):
        check_unit_quat([1.0 + 1.01 * UNIT_TOLERANCE, 0, 0, 0])
    check_unit_quat([1.0 + 0.99 * UNIT_TOLERANCE, 0, 0, 0])


def test_strict_tolerance_is_an_option():
    check_unit_quat([1.05, 0, 0, 0], tolerance=0.1)
    with pytest.raises(ShapeError, match="within 0.01 of 1"):
        check_unit_quat([1.05, 0, 0, 0], tolerance=0.01)


@pytest.mark.parametrize("tolerance", [UNIT_TOLERANCE, None])
def test_zero_nan_and_bad_shapes_are_refused_in_both_forms(tolerance):
    with pytest.raises(ShapeError, match=r"^rest: zero quaternion \[0\. 0\. 0\. 0\.\] has norm 0"):
        check_unit_quat([0.0, 0, 0, 0], "rest", tolerance=tolerance)
    with pytest.raises(ShapeError, match=r"^rest: .*finite"):
        check_unit_quat([np.nan, 0, 0, 1], "rest", tolerance=tolerance)
    with pytest.raises(ShapeError, match=r"^rest: shape \(3,\)"):
        check_unit_quat([1.0, 0, 0], "rest", tolerance=tolerance)


# ---- lenient -----------------------------------------------------------------------------------


@given(arrays(np.float64, (6, 4), elements=finite).filter(lambda a: np.all(np.linalg.norm(a, axis=1) > 1e-6)),
       st.sampled_from([1e-200, 1e-5, 1.0, 1e5, 1e200]))
@settings(max_examples=60, deadline=None)
def test_lenient_normalises_any_non_zero_quaternion_like_scipy(q, scale):
    out = check_unit_quat(q * scale, tolerance=None)
    np.testing.assert_allclose(out, _scipy_unit(q), atol=1e-12)
    np.testing.assert_array_equal(quat_normalize(q * scale), out)  # quat_normalize is this form


def test_lenient_names_the_first_zero_quaternion():
    q = np.array([[2.0, 0, 0, 0], [0, 0, 0, 0]])
    with pytest.raises(ShapeError, match=r"^target: zero quaternion \[0\. 0\. 0\. 0\.\] at index \(1,\)"):
        check_unit_quat(q, "target", tolerance=None)


# ---- the callers -------------------------------------------------------------------------------


def test_skeleton_rest_and_site_rotations_are_read_leniently():
    j = Joint("hip", None, rest_rotation=(0.9, 0.1, 0.3, 0.2))   # norm 0.975: normalised, not refused
    np.testing.assert_allclose(j.rest_rotation, _scipy_unit([0.9, 0.1, 0.3, 0.2]), atol=1e-15)
    s = Site("tip", "hip", rotation=(0.0, 0.0, 5.0, 0.0))
    np.testing.assert_array_equal(s.rotation, [0.0, 0.0, 1.0, 0.0])
    sk = Skeleton([j], [s])
    want = Rotation.from_quat([0.9, 0.1, 0.3, 0.2], scalar_first=True).as_matrix()
    np.testing.assert_allclose(sk.fk(np.zeros(0))[..., 0, :3, :3].reshape(3, 3), want, atol=1e-12)


def test_skeleton_refuses_a_zero_rest_rotation_with_its_own_error_naming_the_field():
    with pytest.raises(SkeletonError, match=r"^joint 'hip' rest_rotation: zero quaternion \[0\. 0\. 0\. 0\.\]"):
        Joint("hip", None, rest_rotation=(0, 0, 0, 0))
    with pytest.raises(SkeletonError, match=r"^site 'tip' rotation: shape \(3,\)"):
        Site("tip", "hip", rotation=(1, 0, 0))


def test_rotation_channel_keys_are_checked_strictly():
    with pytest.raises(ShapeError, match=r"^key 1: non-unit quaternion \[0\.9 0\.1 0\.3 0\.2\]"):
        RotationChannel([(0.0, (1, 0, 0, 0)), (1.0, (0.9, 0.1, 0.3, 0.2))])
    ch = RotationChannel([(0.0, (1, 0, 0, 0)), (1.0, (0.70712, 0.70712, 0, 0))])   # four-decimal typing
    np.testing.assert_allclose(np.linalg.norm(ch(1.0)), 1.0, atol=1e-14)


def test_ik_orientation_targets_are_read_leniently():
    t = ik.Orientation((0.0, 0.0, 0.0, 3.0), joint="hip")
    np.testing.assert_allclose(t.target, Rotation.from_euler("z", np.pi).as_matrix(), atol=1e-15)
    with pytest.raises(ShapeError, match=r"^Orientation.target: zero quaternion"):
        ik.Orientation((0.0, 0.0, 0.0, 0.0), joint="hip")


def test_no_other_unit_quaternion_check_in_the_tree():
    """No module but kinematics/rotations.py defines a unit-quaternion checker or its tolerance,
    and kinematics.validate.quaternions has no unit option of its own any more."""
    found = []
    for pkg in ("kinematics", "figures", "face", "dynamics", "kinetoscope"):
        for p in sorted((ROOT / pkg).rglob("*.py")):
            rel = p.relative_to(ROOT).as_posix()
            if rel == "kinematics/rotations.py":
                continue
            for node in ast.walk(ast.parse(p.read_text(encoding="utf-8"))):
                if isinstance(node, ast.FunctionDef) and "unit_quat" in node.name.lower():
                    found.append((rel, node.name))
                if isinstance(node, ast.Assign):
                    for tgt in node.targets:
                        if isinstance(tgt, ast.Name) and tgt.id.upper().lstrip("_") in ("UNIT_TOL", "UNIT_TOLERANCE"):
                            found.append((rel, tgt.id))
    assert not found, found
    assert "unit" not in inspect.signature(validate.quaternions).parameters
