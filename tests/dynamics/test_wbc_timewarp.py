"""The reference phase advanced by the capture point (dynamics.wbc.timewarp): the rate law on its
own, and the controller's phase record on a short stretch of the keyed walk."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dynamics import build_model
from dynamics.wbc.gains import WBCGains
from dynamics.wbc.run import track_wbc
from dynamics.wbc.timewarp import PhaseClock
from kinematics.data import data_path
from kinematics.errors import KinetoscopeError
from kinetoscope.scene import load_scene


def _line(n=200, h=0.01, speed=1.5):
    """A straight walk along +x at ``speed``: the capture point 0.3 s ahead of the CoM."""
    t = h * np.arange(n)
    xi = np.stack([speed * (t + 0.3), np.zeros(n)], axis=1)
    v = np.tile([speed, 0.0], (n, 1))
    return xi, v, h


@settings(max_examples=40, deadline=None)
@given(lag=st.floats(-2.0, 2.0), side=st.floats(-1.0, 1.0), tau=st.floats(0.05, 3.0))
def test_rate_is_one_plus_the_time_lag_over_tau_clipped(lag, side, tau):
    xi, v, h = _line()
    c = PhaseClock(xi, v, h, tau, s_min=0.2, s_max=1.4)
    c.phase = 50.0
    # a capture point `lag` m ahead of the plan (and `side` m beside it: no effect) along +x
    s = c.rate_for(xi[50] + [lag, side])
    assert s == pytest.approx(float(np.clip(1.0 + (lag / 1.5) / tau, 0.2, 1.4)))


def test_phase_advances_by_the_rate_and_stops_at_the_end():
    xi, v, h = _line(n=20)
    c = PhaseClock(xi, v, h, 0.5, s_min=0.0)
    k, s = c.advance(xi[0] - [0.75, 0.0], 0.02)  # half a second behind: rate 1 - 1 = 0, the clock waits
    assert (k, s, c.phase) == (0, 0.0, 0.0)
    k, s = c.advance(xi[0], 0.02)  # on the plan: one second a second (two samples)
    assert (k, s) == (0, 1.0) and c.phase == pytest.approx(2.0)
    for _ in range(30):
        c.advance(xi[c.index], 0.02)
    assert c.phase == 19.0 and c.index == 19
    # standing (no planned speed): no direction to lag along, the clock runs at 1
    still = PhaseClock(xi, np.zeros_like(v), h, 0.5)
    assert still.rate_for(xi[0] - [5.0, 0.0]) == 1.0


def test_bad_clock_parameters_are_refused():
    xi, v, h = _line()
    with pytest.raises(KinetoscopeError, match="time warp"):
        PhaseClock(xi, v, h, 0.0)
    with pytest.raises(KinetoscopeError, match="time warp"):
        PhaseClock(xi, v, h, 0.5, s_min=1.5)
    with pytest.raises(KinetoscopeError, match="time warp"):
        PhaseClock(xi[:, :1], v, h, 0.5)
    with pytest.raises(KinetoscopeError, match="time_warp"):
        WBCGains(time_warp=-1.0)


def test_controller_records_a_warped_phase_on_the_walk():
    sc = load_scene(data_path("scenes", "walk.yaml"))
    t = sc.times()
    t = t[t <= 0.8]
    fm = build_model(sc.figure, timestep=0.002)
    res = track_wbc(fm, sc.keyed_poses(t), fps=sc.fps, gains=WBCGains(time_warp=0.5))
    ph = res.controller["phase"]
    h = float(fm.model.opt.timestep)
    n_sub = int(round(1.0 / (250.0 * h)))
    assert res.fell_at is None and len(ph) == len(res.times) and ph[0] == 0.0
    rate = np.diff(ph[::n_sub]) / n_sub  # per control step, in reference samples per sample
    assert (rate >= 0.0).all() and (rate <= 1.5 + 1e-12).all()
    # it is warped: the rate is not 1 throughout (the body lags and leads its plan within a step)
    assert np.ptp(rate) > 0.05
    # the default runs on the clock
    res0 = track_wbc(fm, sc.keyed_poses(t[t <= 0.2]), fps=sc.fps)
    np.testing.assert_array_equal(res0.controller["phase"], np.arange(len(res0.times)))
