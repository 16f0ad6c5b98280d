"""The documented physical ranges of build_model's options (dynamics/bounds.py) and track's
reference checks: refused with the option's name, the value and the range, before MuJoCo runs."""

import numpy as np
import pytest

from dynamics.bounds import BOUNDS, check_options, check_track
from dynamics.model import build_model
from dynamics.simulate import track
from kinematics.errors import LimitError, ShapeError


@pytest.mark.parametrize("name,bad", [("friction", 10.0), ("friction", 0.0), ("friction", -1.0),
                                      ("friction", 1000.0), ("servo_frequency", 1e300),
                                      ("servo_frequency", 0.0), ("timestep", 1.0), ("timestep", 0.0),
                                      ("armature", -1.0), ("servo_damping_ratio", 1e9)])
def test_values_outside_the_documented_range_are_refused(name, bad):
    with pytest.raises(LimitError, match=rf"{name}: .* outside the documented range"):
        check_options({name: bad})


@pytest.mark.parametrize("name", sorted(BOUNDS))
def test_the_range_ends_are_accepted(name):
    lo, hi, _ = BOUNDS[name]
    check_options({name: hi})
    if name != "servo_frequency":  # (0, 1e4]: zero is out
        check_options({name: lo})


@pytest.mark.parametrize("value", ["1", float("nan"), 1 + 1j, None, [1.0]])
def test_non_numbers_are_refused(value):
    with pytest.raises(ShapeError, match="friction"):
        check_options({"friction": value})


def test_gravity_and_gains():
    check_options({"gravity": (0, 0, -9.81), "gains": {"left_elbow.flexion": (100.0, 5.0)}})
    with pytest.raises(LimitError, match="gravity"):
        check_options({"gravity": (0, 0, -1e4)})
    with pytest.raises(ShapeError, match="gravity"):
        check_options({"gravity": (0, 0)})
    with pytest.raises(LimitError, match="gains"):
        check_options({"gains": {"left_elbow.flexion": (-1.0, 0.0)}})
    with pytest.raises(ShapeError, match="gains"):
        check_options({"gains": {"left_elbow.flexion": (1.0, float("nan"))}})


def test_build_model_checks_first(figure):
    with pytest.raises(LimitError, match="friction: 10 is outside"):
        build_model(figure, friction=10)


def test_track_refuses_empty_references_and_bad_timing(fm):
    with pytest.raises(ShapeError, match=r"reference: shape \(0, 59\) has no frames"):
        track(fm, np.zeros((0, 59)), fps=30)
    with pytest.raises(LimitError, match="fps"):
        check_track(np.zeros((3, 59)), fps=1e9)
    with pytest.raises(LimitError, match="fps"):
        check_track(np.zeros((3, 59)), fps=-30)
    with pytest.raises(ShapeError, match="times"):
        check_track(np.zeros((2, 59)), times=[0.0, 0.0])


def test_a_start_pose_inside_the_floor_is_refused_or_lifted_never_launched(figure, fm):
    import warnings

    from dynamics.bounds import check_start_pose, floor_penetration
    from dynamics.simulate import passive
    from kinematics.errors import SimulationError

    stand = figure.pose()
    assert floor_penetration(fm, stand)[0] < 1e-3
    assert np.array_equal(check_start_pose(fm, stand), stand)  # standing: untouched
    sunk = stand.copy()
    sunk[fm.dofs.index("pelvis.tz")] = -1.0
    depth, body = floor_penetration(fm, sunk)
    assert depth == pytest.approx(1.0 + stand[fm.dofs.index("pelvis.tz")], abs=0.05)
    with pytest.raises(SimulationError, match=rf"body '{body}' is 1.9\d* m inside the floor"):
        check_start_pose(fm, sunk)
    with pytest.warns(UserWarning, match="lifted out of the floor"):
        lifted = check_start_pose(fm, sunk, policy="lift")
    assert floor_penetration(fm, lifted)[0] < 5e-3
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = passive(fm, lifted, duration=0.3)
    z = res.poses[:, fm.dofs.index("pelvis.tz")]
    assert z.max() < lifted[fm.dofs.index("pelvis.tz")] + 0.02  # falls or stands; no launch
