"""Foot contacts: detected on the source, held on the figure by inverse kinematics of the legs.

A foot touches the floor at its heel (the figure's ``<side>_sole`` site, under the ankle) or at
the ball of the foot (the ``<side>_toe`` joint). On the source, a point is in contact while it is
near its lowest height and nearly still (thresholds relative to the body height, runs shorter
than 60 ms dropped, gaps shorter than 40 ms filled). On the figure, the pelvis is first moved up
or down so the heels stand on the floor (their median height in contact is 0); then during each
contact the contact point is held at one place on the floor (the mean of where the retargeted
figure put it) by solving the leg's thigh, knee and ankle DOFs, easing in and out over a few
frames on either side so that nothing pops. Nothing else moves, so the retarget adds no sliding.
"""

from __future__ import annotations

import numpy as np

from kinematics import ik

__all__ = ["detect_contacts", "hold_feet", "contact_runs", "RAMP_SECONDS"]

#: Time over which a hold eases in before a contact and out after it (s).
RAMP_SECONDS = 0.1


def contact_runs(mask) -> list[tuple[int, int]]:
    """``[(start, stop), ...]`` of the True runs of a (F,) mask (stop exclusive)."""
    m = np.asarray(mask, dtype=bool).astype(np.int8)
    d = np.diff(np.concatenate([[0], m, [0]]))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist()))


def _clean(mask: np.ndarray, min_run: int, max_gap: int) -> np.ndarray:
    m = mask.copy()
    runs = contact_runs(m)
    for (a, b), (c, _) in zip(runs, runs[1:]):
        if c - b <= max_gap:
            m[b:c] = True
    for a, b in contact_runs(m):
        if b - a < min_run:
            m[a:b] = False
    return m


def detect_contacts(points: dict, fps: float, height: float, height_tol: float = 0.02,
                    speed_tol: float = 0.12) -> dict:
    """Heel and ball contacts of both feet from source landmark positions.

    Parameters
    ----------
    points : dict of str to ndarray (F, 3)
        Source landmarks in the figure's world (metres, floor at z = 0): ``left_ankle``,
        ``left_toe`` (or ``left_toe_tip``), and the right ones.
    fps : float
    height : float
        Body height (m) the tolerances are relative to.
    height_tol : float
        A point is low when within ``height_tol * height`` of its lowest height (5th percentile).
    speed_tol : float
        A point is still when slower than ``speed_tol * height`` per second.

    Returns
    -------
    dict
        ``"<side>_heel"`` / ``"<side>_ball"`` -> ``{"mask": (F,) bool, "site" or "joint": name}``
        for the points found.
    """
    out = {}
    min_run = max(2, int(round(0.06 * fps)))
    max_gap = max(1, int(round(0.04 * fps)))
    for side in ("left", "right"):
        for key, src, fig in ((f"{side}_heel", f"{side}_ankle", ("site", f"{side}_sole")),
                              (f"{side}_ball", f"{side}_toe", ("joint", f"{side}_toe"))):
            p = points.get(src)
            if p is None and key.endswith("ball"):
                p = points.get(f"{side}_toe_tip")
            if p is None or p.shape[0] < 3:
                continue
            z = p[:, 2]
            low = z - np.percentile(z, 5) < height_tol * height
            v = np.linalg.norm(np.gradient(p, axis=0), axis=1) * fps
            v = np.convolve(v, np.ones(3) / 3, mode="same")
            still = v < speed_tol * height
            mask = _clean(low & still, min_run, max_gap)
            out[key] = {"mask": mask, fig[0]: fig[1]}
    return out


def _smooth(u):
    u = np.clip(u, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def _figure_point(sk, Q, spec) -> np.ndarray:
    if "site" in spec:
        return sk.site_positions(Q, [spec["site"]])[:, 0]
    return sk.joint_positions(Q)[:, sk.joint_index(spec["joint"])]


def hold_feet(sk, Q: np.ndarray, contacts: dict, fps: float | None = None) -> tuple[np.ndarray, float]:
    """Put the feet on the floor and hold them during their contacts.

    Parameters
    ----------
    sk : Skeleton
        The human's skeleton.
    Q : ndarray, shape (F, D)
    contacts : dict
        From :func:`detect_contacts`.
    fps : float, optional
        Frame rate for the ease in / out (default: 3 frames each side).

    Returns
    -------
    poses : ndarray, shape (F, D)
    slide : float
        The largest distance (m) a held point moves from its mean place during one contact.
    """
    Q = Q.copy()
    F = Q.shape[0]
    if not contacts or F == 0:
        return Q, 0.0
    tz = sk.dof_index("pelvis.tz")
    heel = [(c["mask"], c) for k, c in contacts.items() if k.endswith("heel") and c["mask"].any()]
    if heel:
        z = np.concatenate([_figure_point(sk, Q, c)[m, 2] for m, c in heel])
        Q[:, tz] -= float(np.median(z))
    ramp = max(2, int(round(RAMP_SECONDS * fps))) if fps else 3
    rest = sk.defaults[None]
    slide = 0.0
    holds = {}
    for side in ("left", "right"):
        keys = [k for k in (f"{side}_heel", f"{side}_ball") if k in contacts]
        if not keys:
            continue
        # per frame: which point is held (heel first) and how strongly
        kind = np.full(F, -1)
        for ki in reversed(range(len(keys))):
            kind[contacts[keys[ki]]["mask"]] = ki
        weight = np.zeros(F)
        target = np.zeros((F, 3))
        cur = [_figure_point(sk, Q, contacts[k]) for k in keys]
        floor_z = [float(_figure_point(sk, rest, contacts[k])[0, 2]) for k in keys]
        runs = []
        for ki in range(len(keys)):
            for a, b in contact_runs(kind == ki):
                held = cur[ki][a:b].mean(axis=0)
                held[2] = floor_z[ki] if floor_z[ki] > 0 else 0.0
                runs.append((ki, a, b, held))
        for ki, a, b, held in runs:
            weight[a:b] = 1.0
            target[a:b] = held
        owner = kind.copy()
        for ki, a, b, held in runs:  # ease in before and out after, where no other hold is
            for f in list(range(max(0, a - ramp), a)) + list(range(b, min(F, b + ramp))):
                if kind[f] >= 0:
                    continue
                w = _smooth(1.0 - (a - f) / (ramp + 1)) if f < a else _smooth(1.0 - (f - b + 1) / (ramp + 1))
                if w > weight[f]:
                    weight[f] = w
                    owner[f] = ki
                    target[f] = cur[ki][f] + w * (held - cur[ki][f])
        holds[side] = (keys, owner, weight, target)
    Q = _lower_pelvis_to_reach(sk, Q, contacts, holds, fps)
    for side, (keys, owner, weight, target) in holds.items():
        legs = [f"{side}_thigh.pivot", f"{side}_thigh.flexion", f"{side}_thigh.twist", f"{side}_knee.flexion",
                f"{side}_ankle.flexion"]
        for ki in range(len(keys)):
            frames = np.flatnonzero((owner == ki) & (weight > 0))
            if frames.size == 0:
                continue
            spec = contacts[keys[ki]]
            task = (ik.Position(target[frames], site=spec["site"], tolerance=1e-5) if "site" in spec
                    else ik.Position(target[frames], joint=spec["joint"], tolerance=1e-5))
            res = ik.solve(sk, [task], pose=Q[frames], dofs=legs, start="pose", restarts=0, max_iterations=100)
            Q[frames] = res.pose
    for side, (keys, owner, weight, target) in holds.items():
        for ki in range(len(keys)):
            for a, b in contact_runs((owner == ki) & (weight >= 1.0)):
                p = _figure_point(sk, Q[a:b], contacts[keys[ki]])
                slide = max(slide, float(np.linalg.norm(p - p.mean(axis=0), axis=1).max()))
    return Q, slide


def _lower_pelvis_to_reach(sk, Q, contacts, holds, fps) -> np.ndarray:
    """Lower the pelvis (smoothly) where a held foot point lies beyond the straight leg's reach."""
    from scipy.ndimage import gaussian_filter1d, maximum_filter1d

    F = Q.shape[0]
    rest = sk.defaults[None]
    drop = np.zeros(F)
    for side, (keys, owner, weight, target) in holds.items():
        hip = sk.joint_positions(Q)[:, sk.joint_index(f"{side}_thigh")]
        for ki, key in enumerate(keys):
            frames = np.flatnonzero((owner == ki) & (weight > 0))
            if frames.size == 0:
                continue
            # the straight leg's reach: thigh + shank + the ankle-to-point distance (the ankle can
            # line the foot up with the shank on push-off), less a little so the knee keeps a bend
            ankle = sk.joint_positions(rest)[0, sk.joint_index(f"{side}_ankle")]
            reach = 0.99 * float(np.linalg.norm(sk.joint(f"{side}_knee").offset)
                                 + np.linalg.norm(sk.joint(f"{side}_ankle").offset)
                                 + np.linalg.norm(_figure_point(sk, rest, contacts[key])[0] - ankle))
            d = target[frames] - hip[frames]
            horiz2 = d[:, 0] ** 2 + d[:, 1] ** 2
            # lower the hip by dz so that |d + dz e_z| = reach (d_z < 0: the foot is below the hip)
            need = np.where(horiz2 < reach ** 2, -d[:, 2] - np.sqrt(np.maximum(reach ** 2 - horiz2, 0.0)), 0.0)
            drop[frames] = np.maximum(drop[frames], np.maximum(need, 0.0))
    if not drop.any():
        return Q
    win = max(3, int(round(0.2 * (fps or 30.0))))
    smooth = gaussian_filter1d(maximum_filter1d(drop, size=win), sigma=win / 4.0)
    Q = Q.copy()
    Q[:, sk.dof_index("pelvis.tz")] -= np.maximum(smooth, drop)
    return Q
