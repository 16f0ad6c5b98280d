"""Issue 22: a long run stores what the user asked for (``record_every``, a callback), not every step.

Memory is measured as the stored arrays' ``nbytes`` and the run's peak traced allocation
(``tracemalloc``, which numpy reports to), never as a time.
"""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from dynamics.inverse import inverse_dynamics
from dynamics.results import record_rows
from dynamics.simulate import (
    PASSIVE_MAX_TIMESTEP,
    Push,
    passive,
    replay,
    run_steps,
    track,
)
from kinematics.errors import LimitError, ShapeError

ROWS = ("times", "qpos", "qvel", "actuator_force", "applied", "contact_force", "in_contact")


def _stored(res) -> int:
    return sum(getattr(res, k).nbytes for k in ROWS + ("step_index",))


def _same_rows(full, part):
    """Every array of ``part`` equals ``full`` at ``part.step_index``, bit for bit."""
    assert part.step_index[0] == 0 and part.step_index[-1] == full.step_index[-1]
    for k in ROWS + ("root_wrench", "reference_poses"):
        a, b = getattr(full, k), getattr(part, k)
        if a is None:
            assert b is None
            continue
        assert np.array_equal(a[part.step_index], b), k


def test_record_rows_keeps_the_start_every_nth_and_the_last():
    assert record_rows(10, 1).tolist() == list(range(11))
    assert record_rows(10, 3).tolist() == [0, 3, 6, 9, 10]
    assert record_rows(10, 5).tolist() == [0, 5, 10]
    assert record_rows(3, 100).tolist() == [0, 3]


def test_a_10_s_passive_run_stores_one_row_per_frame_in_bounded_memory(fm):
    h = min(fm.model.opt.timestep, PASSIVE_MAX_TIMESTEP)  # the passive mode steps at most 1 ms
    n, every = int(round(10.0 / h)), int(round(0.04 / h))  # 25 rows a second (a 25 fps output)
    short_full = passive(fm, duration=0.4)
    per_row = _stored(short_full) / len(short_full.times)  # ~2.5 KB for the human figure
    tracemalloc.start()
    try:
        res = passive(fm, duration=10.0, record_every=every)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert res.n_steps == n and len(res.times) == n // every + 1 == 251
    assert np.allclose(np.diff(res.times), every * h)
    assert _stored(res) == pytest.approx(251 * per_row, rel=1e-9)
    full_bytes = (n + 1) * per_row  # what every step would keep: 25 MB
    assert _stored(res) < full_bytes / (every - 1)
    # the run itself: the stored rows plus one block of CHECK_EVERY steps, not the 10,000 steps
    assert peak < _stored(res) + 3e6
    assert res.summary()["steps"] == n


def test_decimated_rows_are_the_full_runs_rows_bit_for_bit(fm, fm_pd, clip):
    push = [Push("vertebra_5", force=(0, 300.0, 0), time=0.1, duration=0.1)]
    _same_rows(passive(fm, duration=0.9, pushes=push), passive(fm, duration=0.9, pushes=push, record_every=7))
    for root in ("assisted", "free"):
        _same_rows(track(fm_pd, clip, duration=0.5, controller="pd", root=root, pushes=push),
                   track(fm_pd, clip, duration=0.5, controller="pd", root=root, pushes=push, record_every=9))
    inv = inverse_dynamics(fm, clip, duration=0.3)
    _same_rows(replay(fm, inv), replay(fm, inv, record_every=4))


def test_the_whole_body_controller_result_is_decimated_too(fm, clip):
    full = track(fm, clip, duration=0.2)
    part = track(fm, clip, duration=0.2, record_every=8)
    _same_rows(full, part)
    assert part.controller["torque_ratio"].shape[0] == len(part.times)


def test_a_callback_sees_every_step_in_order_while_the_rows_keep_few(fm):
    full = passive(fm, duration=0.5, drop_height=0.2)
    seen = []
    peak = {"v": 0.0}

    def on_step(k, t, qpos, qvel):
        seen.append((k, t, qpos, qvel))
        peak["v"] = max(peak["v"], float(np.abs(qvel).max()))

    part = passive(fm, duration=0.5, drop_height=0.2, record_every=50, callback=on_step)
    assert [s[0] for s in seen] == list(range(len(full.times)))
    assert np.array_equal(np.array([s[1] for s in seen]), full.times)
    assert np.array_equal(np.array([s[2] for s in seen]), full.qpos)  # copies: not overwritten later
    assert np.array_equal(np.array([s[3] for s in seen]), full.qvel)
    assert peak["v"] == np.abs(full.qvel).max()  # a running maximum the rows alone would miss
    assert len(part.times) == (len(full.times) - 1) // 50 + 1  # every 50th step and the last


def test_bad_record_every_and_callback_are_refused(fm):
    fm.reset()
    for bad in (0, -3, 2.5, "4", True):
        with pytest.raises((LimitError, ShapeError), match="record_every"):
            passive(fm, duration=0.1, record_every=bad)
    with pytest.raises(ShapeError, match="callback"):
        run_steps(fm, 10, callback="print")
