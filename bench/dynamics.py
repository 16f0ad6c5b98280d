"""Benchmark: our simulation loop (recording, pushes, divergence checks) against a bare ``mj_step``
loop on the same model, same inputs, same run; and the human's real-time factor.

Three scenarios on the 59-DOF human (``figures.human.build()``), timestep 0.002 s:

* passive: a 1 m drop (servos off), 6 s;
* track-free: the 6 s demo wave clip, servo targets + inverse-dynamics feed-forward, free root;
* track-assisted: the same with the root support spring (the bare loop computes the same spring).

Each bare loop is checked to end in the same state as ours (same physics, so the same work).
Ours steps open-loop runs through MuJoCo's C ``rollout`` in blocks (recording and checking each
block); the assisted root needs feedback and is a Python loop around ``mj_step``.
Timings are process CPU time; ``REPEAT`` alternating pairs; the overhead is the median of the
per-pair ratios (robust to the load drifting on a shared machine), speeds are the best runs.
The last stdout line is one JSON object.

Run: ``python bench/dynamics.py``
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time

# This file is named like the package it measures: keep its own folder off the import path.
_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path[:] = [p for p in sys.path if os.path.abspath(p or os.curdir) != _HERE]

import mujoco
import numpy as np

from dynamics.demo import wave_clip
from dynamics.inverse import actuation, inverse_from_qpos
from dynamics.model import build_model
from dynamics.reference import sample_reference
from dynamics.simulate import _root_mass_diag, lowest_point, run_steps
from figures.human import build

REPEAT = 15
# CPU time of this process: the machine is shared, and wall time counts other people's work.
clock = time.process_time


def _initial_drop(fm):
    fm.reset()
    mujoco.mj_kinematics(fm.model, fm.data)
    fm.data.qpos[fm.pose_map.free_qadr + 2] += 1.0 - lowest_point(fm.model, fm.data)
    mujoco.mj_forward(fm.model, fm.data)
    return fm.data.qpos.copy(), fm.data.qvel.copy()


def _set(fm, q0, v0):
    mujoco.mj_resetData(fm.model, fm.data)
    fm.data.qpos[:] = q0
    fm.data.qvel[:] = v0
    mujoco.mj_forward(fm.model, fm.data)


def bare_loop(m, d, n, ctrl=None, qfrc=None, support=None, qref=None, rs=None):
    """The loop a user would write by hand: set inputs, mj_step."""
    step = mujoco.mj_step
    if support is not None:
        kp = support
        err = np.zeros(m.nv)
        for i in range(n):
            d.ctrl[:] = ctrl[i]
            mujoco.mj_differentiatePos(m, err, 1.0, d.qpos, qref[i])
            d.qfrc_applied[:] = qfrc[i]
            d.qfrc_applied[rs] += kp * err[rs]
            step(m, d)
    elif ctrl is not None:
        for i in range(n):
            d.ctrl[:] = ctrl[i]
            d.qfrc_applied[:] = qfrc[i]
            step(m, d)
    else:
        for _ in range(n):
            step(m, d)


def time_pair(fm, q0, v0, ours, bare):
    """Alternate ours / bare ``REPEAT`` times; the median of the per-pair time ratios is robust to
    the load drifting on a shared machine. Returns (best ours, best bare, median ratio, end-state
    difference)."""
    t_ours, t_bare = [], []
    end_ours = end_bare = None
    for r in range(REPEAT):
        for which in ((0, 1) if r % 2 == 0 else (1, 0)):
            _set(fm, q0, v0)
            t = clock()
            (ours if which == 0 else bare)()
            (t_ours if which == 0 else t_bare).append(clock() - t)
            if which == 0:
                end_ours = fm.data.qpos.copy()
            else:
                end_bare = fm.data.qpos.copy()
    same = float(np.abs(end_ours - end_bare).max())
    ratio = float(np.median(np.array(t_ours) / np.array(t_bare)))
    return min(t_ours), min(t_bare), ratio, same


def main() -> dict:
    fig = build()
    fm = build_model(fig)
    m, d = fm.model, fm.data
    h = m.opt.timestep
    out: dict = {"model": {"nq": int(m.nq), "nv": int(m.nv), "nu": int(m.nu), "ngeom": int(m.ngeom),
                           "timestep_s": h}}
    rows = {}

    # passive drop
    n = int(round(6.0 / h))
    q0, v0 = _initial_drop(fm)
    with actuation(m, False):
        rows["passive"] = (n, *time_pair(fm, q0, v0, lambda: run_steps(fm, n, mode="passive"),
                                         lambda: bare_loop(m, d, n)))

    # tracking: inputs precomputed once, as track() does
    t, poses = sample_reference(fm, wave_clip(fig, duration=6.0))
    qref = fm.to_qpos(poses)
    n = len(t) - 1
    ctrl = qref[:n, fm.pose_map.act_qadr]
    vref, _, ff, _ = inverse_from_qpos(fm, qref, actuators=True, ctrl=ctrl)
    qfrc = np.zeros((n, m.nv))
    qfrc[:, fm.pose_map.act_dofadr] = ff[:, fm.pose_map.act_dofadr]
    rows["track_free"] = (n, *time_pair(fm, qref[0], vref[0],
                                        lambda: run_steps(fm, n, ctrl=ctrl, qfrc=qfrc, mode="track"),
                                        lambda: bare_loop(m, d, n, ctrl=ctrl, qfrc=qfrc)))

    rs = slice(fm.pose_map.free_vadr, fm.pose_map.free_vadr + 6)
    Mdiag = _root_mass_diag(fm)
    omega = 2 * np.pi * fm.servo_frequency
    kp_s, kv_s = Mdiag * omega ** 2, 2 * Mdiag * omega
    old = m.dof_damping.copy()
    m.dof_damping[rs] = kv_s
    try:
        _, _, ffa, _ = inverse_from_qpos(fm, qref, actuators=True, ctrl=ctrl)
        qfrca = qfrc.copy()
        qfrca[:, rs] = ffa[:, rs]
        rows["track_assisted"] = (n, *time_pair(
            fm, qref[0], vref[0],
            lambda: run_steps(fm, n, ctrl=ctrl, qfrc=qfrca, support=(qref, kp_s, kv_s), mode="track"),
            lambda: bare_loop(m, d, n, ctrl=ctrl, qfrc=qfrca, support=kp_s, qref=qref, rs=rs)))
    finally:
        m.dof_damping[:] = old

    print(f"{'scenario':16s} {'steps':>6s} {'ours s':>8s} {'bare s':>8s} {'ours st/s':>10s} {'bare st/s':>10s} "
          f"{'overhead':>9s} {'RTF ours':>9s} {'same end':>9s}")
    for name, (n, to, tb, ratio, same) in rows.items():
        out[name] = {"steps": n, "ours_s": to, "bare_s": tb, "ours_steps_per_s": n / to, "bare_steps_per_s": n / tb,
                     "overhead": ratio - 1.0, "ratio_ours_over_bare": ratio,
                     "real_time_factor_ours": n * h / to, "real_time_factor_bare": n * h / tb,
                     "max_end_state_difference": same}
        print(f"{name:16s} {n:6d} {to:8.3f} {tb:8.3f} {n / to:10.0f} {n / tb:10.0f} {100 * (ratio - 1):8.1f}% "
              f"{n * h / to:9.1f} {same:9.1e}")
    worst = max(rows, key=lambda k: out[k]["overhead"])
    summary = {
        "benchmark": "dynamics_sim_loop_vs_bare_mj_step",
        "machine": platform.machine(), "mujoco": mujoco.__version__,
        "ours_steps_per_s": out["track_free"]["ours_steps_per_s"],
        "bare_mj_step_steps_per_s": out["track_free"]["bare_steps_per_s"],
        "ratio_ours_over_bare": out["track_free"]["ratio_ours_over_bare"],
        "overhead_track_free": out["track_free"]["overhead"],
        "overhead_passive": out["passive"]["overhead"],
        "overhead_track_assisted": out["track_assisted"]["overhead"],
        "worst_overhead": out[worst]["overhead"], "worst_scenario": worst,
        "real_time_factor_track": out["track_free"]["real_time_factor_ours"],
        "real_time_factor_passive": out["passive"]["real_time_factor_ours"],
        "overhead_target": 0.10,
        "meets_target": bool(out[worst]["overhead"] <= 0.10),
    }
    print(json.dumps(summary))
    return summary


if __name__ == "__main__":
    main()
