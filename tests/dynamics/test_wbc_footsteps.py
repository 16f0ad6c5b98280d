"""The landing report of a stepping run (dynamics.wbc.footsteps): touchdowns from the physics'
own contacts, landing places from MuJoCo's body poses, the schedule's landings."""

import mujoco
import numpy as np
import pytest

from dynamics import build_model
from dynamics.wbc.contacts import feet_of
from dynamics.wbc.footsteps import landing_report
from dynamics.wbc.run import track_wbc
from kinematics.data import data_path
from kinematics.errors import LimitError
from kinetoscope.scene import load_scene


@pytest.fixture(scope="module")
def walk_run():
    sc = load_scene(data_path("scenes", "walk.yaml"))
    t = sc.times()
    t = t[t <= 1.25]
    fm = build_model(sc.figure, timestep=0.002)
    return fm, track_wbc(fm, sc.keyed_poses(t), fps=sc.fps)


def test_landings_match_the_schedule_and_the_physics(walk_run):
    fm, res = walk_run
    rep = landing_report(res)
    sched = res.controller["schedule"]
    # the scheduled landings are the schedule's swing-to-stance changes (two in 1.25 s)
    rises = sorted(float(res.times[k]) for i in range(len(sched.feet))
                   for k in np.flatnonzero(sched.stance[1:, i] & ~sched.stance[:-1, i]) + 1)
    assert [r["scheduled_s"] for r in rep] == pytest.approx(rises)
    assert len(rep) == 2 and [r["foot"] for r in rep] == ["left", "right"]
    feet = {f.name: f for f in feet_of(fm.figure)}
    bodies = list(res.contact_bodies)
    m, d = fm.model, mujoco.MjData(fm.model)
    for r in rep:
        assert r["touchdown_s"] is not None and abs(r["early_s"]) < 0.1
        k = int(np.argmin(np.abs(res.times - r["touchdown_s"])))
        f = feet[r["foot"]]
        cols = [bodies.index(b) for b in (f.joint, f.toe_joint)]
        # a touchdown: the foot touches at k and did not just before
        assert res.in_contact[k, cols].any() and not res.in_contact[k - 1, cols].any()
        assert r["loaded_s"] >= r["touchdown_s"]
        # where it landed, from MuJoCo's own kinematics of the simulated state
        d.qpos[:] = res.qpos[k]
        mujoco.mj_kinematics(m, d)
        b = fm.body_ids[f.joint]
        c = d.xpos[b] + d.xmat[b].reshape(3, 3) @ f.centre
        np.testing.assert_allclose(r["landed_xy"], c[:2], atol=1e-6)
    # the second step's length, run and keyed, along the walk
    assert rep[1]["keyed_step_m"] == pytest.approx(0.86, abs=0.05)
    assert 0.3 < rep[1]["step_m"] < 1.2


def test_landing_report_needs_a_controller_run(walk_run):
    _, res = walk_run
    saved = res.controller
    try:
        res.controller = None
        with pytest.raises(LimitError, match="whole-body controller"):
            landing_report(res)
    finally:
        res.controller = saved
