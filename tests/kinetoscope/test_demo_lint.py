"""Motion lint on the demo and on compare.yaml (issue 16: the figure people see).

The demo had 8 findings at the start of session 7: the right upper arm through the chest in the
counter-move (frames 13-18), the left thumb and index through the left thigh as the trunk bowed
to the cup (83-91), the right thumb through the index in the closing grasp (114), the index MCP
held on its flexion limit (113-155) and a one-frame pop of it as the fingers started to close
(105-106), plus lumbar_upper against the right thigh (94-133). The first seven are fixed at their
source (the scene's arm keys; the grasp's fingers closing eased in time, short of their end
range, never through the thumb). What is left is the one documented below: the feet-planted IK
bends the lumbar sideways to its comfortable limit (vertebrae 1-2 at -4.6 deg each) and the
waist's ellipsoid meets the top cap of the right thigh's capsule inside the pelvis (not seen in
the volume or skin render). compare.yaml's feet sank 1.3 cm between its pelvis keys and its ankles
were held on their limit; it is clean now.
"""

import numpy as np
import pytest

from figures import lint as flint
from figures.grasp import CLOSE_RANGE
from figures.hand_tree import finger_dofs
from kinematics.data import data_path
from kinetoscope import lint as klint
from kinetoscope.scene import load_scene
from kinetoscope.scene_grasp import grasp_plans

#: the one finding the demo may still have (see the module docstring)
KNOWN = {("self_penetration", "lumbar_upper", "right_thigh")}


@pytest.fixture(scope="module")
def demo():
    sc = load_scene(data_path("scenes", "demo.yaml"))
    inp = klint.scene_input(sc)
    return sc, inp, flint.lint_motion(inp.motion)


def _key(f):
    return (f.check, f.part, f.other or "")


def test_demo_lint_finds_only_the_documented_overlap(demo):
    _sc, _inp, rep = demo
    kinds = {_key(f) for f in rep.findings}
    assert kinds <= KNOWN, [str(f) for f in rep.findings if _key(f) not in KNOWN]
    assert len(rep.findings) <= 1
    # nothing of the hands: no pop, no joint held on its limit, no digit through another or the thigh
    assert not [f for f in rep.findings if f.check in ("pop", "near_limit", "joint_limit", "foot_sliding",
                                                        "feet_below_floor", "prop_penetration")]


def test_demo_fingers_close_smoothly_and_short_of_their_limits(demo):
    sc, inp, _rep = demo
    sk = sc.figure.skeleton
    q = inp.motion.poses
    idx = [sk.dof_index(d) for d in finger_dofs(sk, "right")]
    # the grasp's closing (3.4 + 1.4 s) spreads over frames: no frame-to-frame step above 15 deg,
    # and the change of speed stays small (it was a jump of 8.8 deg at frame 106)
    step = np.degrees(np.abs(np.diff(q[:, idx], axis=0)))
    assert step.max() < 15.0
    assert np.degrees(np.abs(np.diff(q[:, idx], 2, axis=0))).max() < 6.0
    # the planned grip holds every flexion within CLOSE_RANGE of its limit (lint's near_limit is 90 %)
    plan = grasp_plans(sc)[0]
    flex = [sk.dof_index(d) for d in finger_dofs(sk, "right") if d.endswith(".flexion")]
    assert np.all(plan.pose[flex] <= CLOSE_RANGE * sk.upper[flex] + 1e-9)
    assert plan.ok and plan.max_penetration <= 0.002


def test_compare_scene_is_clean():
    sc = load_scene(data_path("scenes", "compare.yaml"))
    rep = flint.lint_motion(klint.scene_input(sc).motion)
    assert rep.clean, [str(f) for f in rep.findings]
