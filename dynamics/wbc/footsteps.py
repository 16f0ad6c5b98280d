"""Where and when the swing feet of a whole-body controller run land, against the schedule.

A stepping run goes wrong first at its footsteps: a swing foot that touches down early, late,
short or wide puts the next support polygon somewhere the plan did not expect, and a stance
that begins before the foot is loaded plans forces on points that carry none.
:func:`landing_report` lists, for every swing-to-stance change of the contact schedule, the
scheduled landing (time, and the keyed sole centre there), the real touchdown (the first
sample from the swing's start at which one of the foot's bodies touches the floor), where the
sole centre was at that moment, and when the foot first carried ``load`` of body weight.
"""

from __future__ import annotations

import numpy as np

from kinematics.errors import LimitError

from .contacts import feet_of

__all__ = ["landing_report"]


def _sole_centres(figure, poses: np.ndarray, feet) -> np.ndarray:
    """World sole centres ``(N, B, 3)`` of ``feet`` at ``poses``."""
    sk = figure.skeleton
    T = sk.fk(np.asarray(poses, float))[:, [sk.joint_index(f.joint) for f in feet]]
    c = np.stack([f.centre for f in feet])
    return np.einsum("nbij,bj->nbi", T[..., :3, :3], c) + T[..., :3, 3]


def landing_report(res, load: float = 0.1) -> list[dict]:
    """The landings of a whole-body controller run (``track(..., controller="wbc")``).

    Parameters
    ----------
    res : SimulationResult
        With ``controller["schedule"]``, ``reference_poses``, ``in_contact`` and ``contact_force``.
    load : float
        Fraction of body weight that counts as the foot carrying the body.

    Returns
    -------
    list of dict
        In time order, one per scheduled landing (a foot's stance beginning after a swing):
        ``foot``; ``scheduled_s``; ``touchdown_s`` (None if the foot never touched before the
        run ended or the figure fell); ``early_s`` = scheduled - touchdown (> 0: the foot came
        down before the schedule said); ``loaded_s`` (first time the foot's bodies carry ``load``
        of the weight, or None); ``keyed_xy`` and ``landed_xy`` (sole centre, m, at the scheduled
        and the real touchdown); ``long_m`` (landing ahead of the keyed spot along the keyed
        walking direction, m; negative: short) and ``side_m`` (to the left of it, m);
        ``scuff_s``: how long the swing foot touched the floor before that touchdown, s;
        ``step_m`` and ``keyed_step_m``: the step from the previous landing (either foot) as run
        and as keyed, along the keyed direction, m (None for the first).
    """
    ctl = getattr(res, "controller", None)
    if not ctl or "schedule" not in ctl or getattr(res, "reference_poses", None) is None:
        raise LimitError("landing_report needs a whole-body controller run (track(..., controller='wbc'))")
    sched = ctl["schedule"]
    fm = res.fm
    fig = fm.figure
    by_name = {f.name: f for f in feet_of(fig)}
    feet = [by_name[n] for n in sched.feet]
    times = np.asarray(res.times, float)
    n = min(len(times), len(sched.stance), len(res.reference_poses))
    st = sched.stance[:n]
    ref_c = _sole_centres(fig, np.asarray(res.reference_poses)[:n], feet)
    sim_c = _sole_centres(fig, np.asarray(res.poses)[:n], feet)
    bodies = list(res.contact_bodies)
    weight = float(fig.mass) * 9.81
    fell = getattr(res, "fell_at", None)
    out = []
    for i, f in enumerate(feet):
        cols = [bodies.index(b) for b in (f.joint, f.toe_joint) if b in bodies]
        touch = np.asarray(res.in_contact)[:n][:, cols].any(axis=1)
        fz = np.asarray(res.contact_force)[:n][:, cols, 2].sum(axis=1) if cols else np.zeros(n)
        rise = np.flatnonzero(st[1:, i] & ~st[:-1, i]) + 1
        for k in rise:
            # the swing's start: just after the foot's last stance sample before this landing
            prev = np.flatnonzero(st[:k, i])
            a = int(prev[-1]) + 1 if len(prev) else 0
            # the real touchdown: the start of the contact the foot is in at the scheduled landing
            # (it came down early), else the first contact after it (late); contacts earlier in
            # the swing that end before are scuffs
            td = loaded = None
            if touch[k]:
                before = np.flatnonzero(~touch[a:k])
                td = a + int(before[-1]) + 1 if len(before) else a
            else:
                after = np.flatnonzero(touch[k:])
                td = k + int(after[0]) if len(after) else None
            scuff = int(touch[a:td if td is not None else n].sum()) if td is not None and td > a else 0
            if td is not None:
                heavy = np.flatnonzero(fz[td:] >= load * weight)
                loaded = td + int(heavy[0]) if len(heavy) else None
            if fell is not None:
                td = None if td is not None and times[td] > fell else td
                loaded = None if loaded is not None and times[loaded] > fell else loaded
            key = ref_c[k, i, :2]
            # the walking direction: the keyed sole centre's travel over this swing
            d = ref_c[k, i, :2] - ref_c[a, i, :2]
            u = d / np.linalg.norm(d) if np.linalg.norm(d) > 1e-6 else np.array([1.0, 0.0])
            landed = sim_c[td, i, :2] if td is not None else None
            e = (landed - key) if landed is not None else None
            out.append({
                "foot": f.name, "scheduled_s": float(times[k]),
                "touchdown_s": None if td is None else float(times[td]),
                "early_s": None if td is None else float(times[k] - times[td]),
                "loaded_s": None if loaded is None else float(times[loaded]),
                "keyed_xy": key.tolist(), "landed_xy": None if landed is None else landed.tolist(),
                "scuff_s": float(scuff * (times[1] - times[0])) if n > 1 else 0.0,
                "long_m": None if e is None else float(e @ u),
                "side_m": None if e is None else float(u[0] * e[1] - u[1] * e[0]),
            })
    out.sort(key=lambda r: r["scheduled_s"])
    # step lengths: from the previous landing (either foot) along this swing's keyed direction
    for prev, r in zip([None] + out[:-1], out):
        r["step_m"] = r["keyed_step_m"] = None
        if prev is None:
            continue
        d = np.subtract(r["keyed_xy"], prev["keyed_xy"])
        u = d / max(np.linalg.norm(d), 1e-9)
        r["keyed_step_m"] = float(d @ u)
        if r["landed_xy"] is not None and prev["landed_xy"] is not None:
            r["step_m"] = float(np.subtract(r["landed_xy"], prev["landed_xy"]) @ u)
    return out
