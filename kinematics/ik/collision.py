"""Collision avoidance: body capsules kept outside obstacles and apart from each other.

The body is a set of capsules (a sphere is a capsule of zero length) fixed on joints; obstacles
are spheres, boxes, capsules and planes. Every iteration the signed distance of each
(body, obstacle) and (body, body) pair is measured; pairs closer than ``margin`` become rows of a
top-priority level asking the pair's separation to grow by ``margin - distance`` along the contact
normal (``n·(J_a − J_b) Δq = margin − d``). The goal tasks act in the null space of those rows, so
a hand slides around a box instead of through it. Rows of pairs farther apart than ``margin`` are
left out, so the constraint is one-sided. Distances are exact for every shape pair (a segment
against a box: the best of the candidate points where the SDF along the segment can have its
minimum, see :func:`_seg_box`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import SceneError, ShapeError, unknown_name
from ..validate import check_finite

__all__ = ["Capsule", "Sphere", "Box", "CapsuleObstacle", "Plane", "CollisionModel"]


@dataclass
class Capsule:
    """A body primitive: segment ``start``-``end`` (joint frame, metres) swept by ``radius``."""

    joint: str
    start: np.ndarray
    end: np.ndarray
    radius: float
    name: str = ""


@dataclass
class Sphere:
    """Obstacle: centre (3,) and radius, metres."""

    centre: np.ndarray
    radius: float


@dataclass
class Box:
    """Obstacle: centre (3,), half extents (3,) and an optional rotation (3, 3), metres."""

    centre: np.ndarray
    half_extents: np.ndarray
    rotation: np.ndarray | None = None


@dataclass
class CapsuleObstacle:
    """Obstacle: segment ``a``-``b`` (world, metres) swept by ``radius``."""

    a: np.ndarray
    b: np.ndarray
    radius: float


@dataclass
class Plane:
    """Obstacle: the half space behind ``point`` against its unit ``normal`` (e.g. a floor)."""

    point: np.ndarray
    normal: np.ndarray


def _seg_point(a, b, p):
    """Parameter (F,) of the point of segments a-b (F, 3) nearest p (F, 3)."""
    ab = b - a
    den = np.maximum(np.sum(ab * ab, -1), 1e-300)
    return np.clip(np.sum((p - a) * ab, -1) / den, 0.0, 1.0)


def _seg_seg(p1, q1, p2, q2):
    """Closest-point parameters (s, t) of segments p1-q1 and p2-q2 (Ericson, Real-Time
    Collision Detection 5.1.9), batched; degenerate segments (points) included."""
    eps = 1e-14
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.sum(d1 * d1, -1)
    e = np.sum(d2 * d2, -1)
    f = np.sum(d2 * r, -1)
    c = np.sum(d1 * r, -1)
    b = np.sum(d1 * d2, -1)
    a_ok, e_ok = a > eps, e > eps
    safe_a = np.where(a_ok, a, 1.0)
    safe_e = np.where(e_ok, e, 1.0)
    den = a * e - b * b
    s = np.where(den > eps, np.clip((b * f - c * e) / np.where(den > eps, den, 1.0), 0, 1), 0.0)
    t = (b * s + f) / safe_e
    s = np.where(t < 0, np.clip(-c / safe_a, 0, 1), np.where(t > 1, np.clip((b - c) / safe_a, 0, 1), s))
    t = np.clip(t, 0, 1)
    # one segment (or both) a point
    s = np.where(e_ok, s, np.clip(-c / safe_a, 0, 1))
    t = np.where(e_ok, t, 0.0)
    t = np.where(a_ok, t, np.clip(f / safe_e, 0, 1))
    s = np.where(a_ok, s, 0.0)
    t = np.where(a_ok | e_ok, t, 0.0)
    return s, t


def _box_sdf(p, box):
    """Signed distance (F,) of world points to a box and the outward normal (F, 3)."""
    R = np.eye(3) if box.rotation is None else np.asarray(box.rotation, dtype=float)
    loc = (p - box.centre) @ R
    h = box.half_extents
    q = np.abs(loc) - h
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(np.max(q, -1), 0.0)
    d = outside + inside
    # normal: outside -> from the clamped point; inside -> the nearest face's axis
    cl = np.clip(loc, -h, h)
    diff = loc - cl
    nd = np.linalg.norm(diff, axis=-1, keepdims=True)
    face = np.argmax(q, -1)
    n_in = np.zeros_like(loc)
    n_in[np.arange(len(loc)), face] = np.sign(loc[np.arange(len(loc)), face]) + (loc[np.arange(len(loc)), face] == 0)
    n_loc = np.where(nd > 1e-12, diff / np.maximum(nd, 1e-300), n_in)
    return d, n_loc @ R.T


def _seg_box(a, b, box):
    """Parameter (N,), signed distance (N,) and outward normal (N, 3) of the point of each
    segment a-b (N, 3) nearest a box (the minimum of the box SDF along the segment), exact.

    In the box frame each coordinate of ``p(t) = a + t (b - a)`` is linear in ``t``. Between the
    breakpoints where some coordinate crosses 0 or ``±h_i`` the signs and the set of faces the
    point is outside of stay fixed, so the SDF is there either the root of a quadratic in ``t``
    (outside: the distance to the clamped point) or the largest of three linear functions
    (inside). The minimum over the segment is therefore at a breakpoint, at the vertex of an
    interval's quadratic, or where two of an interval's linear pieces cross: those at most 51
    candidates per segment are evaluated at once and the best kept. (A golden-section search
    on the same convex function took 60 sequential SDF calls, about four fifths of the time of
    a collision-aware IK iteration.)
    """
    R = np.eye(3) if box.rotation is None else np.asarray(box.rotation, dtype=float)
    h = np.asarray(box.half_extents, dtype=float)
    # box-frame coordinates, one (N, 1) column per axis: every array below keeps the long axis
    # (intervals, candidates) last, where numpy's loops are fast
    al = ((a - box.centre) @ R).T[:, :, None]  # (3, N, 1)
    dl = ((b - a) @ R).T[:, :, None]
    n = len(a)
    hh = h[:, None, None]
    # a coordinate that does not move has no breakpoint, an interval without an outside face no
    # vertex, two parallel pieces no crossing: the divisions give inf / nan there, replaced below
    with np.errstate(divide="ignore", invalid="ignore"):
        # t where a coordinate reaches 0, +h_i or -h_i
        tb = (np.concatenate([np.zeros_like(hh), hh, -hh], 2) - al) / dl  # (3, N, 3)
        tb = np.where(np.isfinite(tb), tb, 0.0).transpose(1, 0, 2).reshape(n, 9)
        T = np.sort(np.clip(np.concatenate([np.zeros((n, 1)), np.ones((n, 1)), tb], 1), 0.0, 1.0), 1)
        lo, hi = T[:, :-1], T[:, 1:]  # (N, 10) intervals
        mid = 0.5 * (lo + hi)
        P = al + mid * dl  # (3, N, 10)
        sg = np.where(P < 0.0, -1.0, 1.0)
        act = np.abs(P) > hh  # outside these faces on the whole interval
        # pieces s_i (a_i + t d_i) - h_i = sa + t sd
        sa, sd = sg * al - hh, sg * dl
        # outside: the vertex of the sum of squares of the active pieces
        tv = -np.sum(act * sd * sa, 0) / np.sum(act * dl * dl, 0)
        tv = np.clip(np.where(np.isfinite(tv), tv, mid), lo, hi)
        # inside: where two pieces cross
        tc = np.stack([(sa[j] - sa[i]) / (sd[i] - sd[j]) for i, j in ((0, 1), (0, 2), (1, 2))])
        tc = np.clip(np.where(np.isfinite(tc), tc, mid), lo, hi)  # (3, N, 10)
    cand = np.concatenate([T, tv, tc[0], tc[1], tc[2]], 1)  # (N, 51)
    loc = al + cand * dl  # (3, N, 51)
    q = np.abs(loc) - hh
    out = np.maximum(q, 0.0)
    vals = np.sqrt(np.sum(out * out, 0)) + np.minimum(np.max(q, 0), 0.0)
    rows = np.arange(n)
    k = np.argmin(vals, 1)
    s, d = cand[rows, k], vals[rows, k]
    # outward normal at the chosen point: toward it from its clamped point when outside, the
    # nearest face's axis when inside
    loc_k, q_k, out_k = loc[:, rows, k].T, q[:, rows, k].T, out[:, rows, k].T  # (N, 3)
    sgn = np.where(loc_k < 0.0, -1.0, 1.0)
    nout = np.sqrt(np.sum(out_k * out_k, 1))
    n_in = np.zeros((n, 3))
    n_in[rows, np.argmax(q_k, 1)] = 1.0
    n_loc = np.where((nout > 1e-12)[:, None], out_k / np.maximum(nout, 1e-300)[:, None], n_in) * sgn
    return s, d, n_loc @ R.T


def _obstacle_distance(A, B, rad, o):
    """Signed distances of capsules A-B (N, 3) with radii (N,) to one obstacle.

    Returns
    -------
    s : ndarray (N,)
        Parameter of the closest point on each capsule's segment.
    d : ndarray (N,)
        Signed distance, metres (negative: penetration depth).
    n : ndarray (N, 3)
        Unit normal from the obstacle toward the capsule.
    """
    if isinstance(o, Sphere):
        sp = _seg_point(A, B, np.broadcast_to(o.centre, A.shape))
        v = A + sp[:, None] * (B - A) - o.centre
        dist = np.linalg.norm(v, axis=-1)
        return sp, dist - o.radius - rad, v / np.maximum(dist, 1e-12)[:, None]
    if isinstance(o, CapsuleObstacle):
        OA = np.broadcast_to(o.a, A.shape)
        OB = np.broadcast_to(o.b, A.shape)
        sp, u = _seg_seg(A, B, OA, OB)
        v = A + sp[:, None] * (B - A) - (OA + u[:, None] * (OB - OA))
        dist = np.linalg.norm(v, axis=-1)
        return sp, dist - o.radius - rad, v / np.maximum(dist, 1e-12)[:, None]
    if isinstance(o, Plane):
        da = (A - o.point) @ o.normal
        db = (B - o.point) @ o.normal
        sp = np.where(da <= db, 0.0, 1.0)
        return sp, np.minimum(da, db) - rad, np.broadcast_to(o.normal, A.shape)
    sp, dbox, n = _seg_box(A, B, o)
    return sp, dbox - rad, n


class CollisionModel:
    """Body primitives and scene obstacles for :func:`kinematics.ik.solve` (``collision=``).

    Parameters
    ----------
    skeleton : Skeleton
    body : sequence of Capsule
        Body volumes on joints (``figures.reach.body_capsules(figure)`` builds them from the
        figure's segments).
    obstacles : sequence of Sphere, Box, CapsuleObstacle, Plane
    self_collision : bool
        Keep non-adjacent body capsules apart too (pairs on the same joint, on parent and child,
        or already overlapping in the start pose are skipped).
    margin : float
        Distance (m) at which a pair starts to push apart.
    tolerance : float
        Penetration (m) still counted as collision-free in ``reached``.
    """

    def __init__(self, skeleton, body, obstacles=(), self_collision=True, margin=0.01,
                 tolerance=1e-3, start_pose=None):
        names = list(skeleton.joint_names)
        self.body = list(body)
        for i, c in enumerate(self.body):
            if c.joint not in names:
                raise unknown_name("joint", c.joint, names, where=f"body[{i}]")
            c.start = check_finite(c.start, f"body[{i}].start")
            c.end = check_finite(c.end, f"body[{i}].end")
            if c.start.shape != (3,) or c.end.shape != (3,) or not c.radius >= 0:
                raise ShapeError(f"body[{i}]: start/end must be (3,) and radius >= 0")
        self.obstacles = list(obstacles)
        for i, o in enumerate(self.obstacles):
            if not isinstance(o, (Sphere, Box, CapsuleObstacle, Plane)):
                raise SceneError(f"obstacles[{i}]: {type(o).__name__} is not Sphere, Box, CapsuleObstacle or Plane")
            for f in ("centre", "half_extents", "a", "b", "point", "normal"):
                if hasattr(o, f):
                    setattr(o, f, check_finite(getattr(o, f), f"obstacles[{i}].{f}"))
            if isinstance(o, Plane):
                o.normal = o.normal / np.linalg.norm(o.normal)
        self.margin = float(margin)
        self.tolerance = float(tolerance)
        self.joint_idx = [names.index(c.joint) for c in self.body]
        self.joints = sorted(set(self.joint_idx))
        parents = np.asarray(skeleton.parents)
        self.pairs = []
        pose = skeleton.defaults if start_pose is None else np.asarray(start_pose, dtype=float)
        seg = self._world_segments(skeleton, pose) if self.body else []
        # (capsule, obstacle) pairs already in contact in the start pose are left out: feet
        # standing on a floor plane stay where their pins hold them
        self.skip = set()
        if self.body and self.obstacles:
            A = np.array([s[0] for s in seg])
            B = np.array([s[1] for s in seg])
            rad = np.array([c.radius for c in self.body])
            for oi, o in enumerate(self.obstacles):
                d = _obstacle_distance(A, B, rad, o)[1]
                self.skip |= {(i, oi) for i in np.nonzero(d < self.margin)[0].tolist()}
        if self_collision:
            for i in range(len(self.body)):
                for j in range(i + 1, len(self.body)):
                    ji, jj = self.joint_idx[i], self.joint_idx[j]
                    if ji == jj or parents[ji] == jj or parents[jj] == ji:
                        continue
                    s, t = _seg_seg(seg[i][0][None], seg[i][1][None], seg[j][0][None], seg[j][1][None])
                    pa = seg[i][0] + s[0] * (seg[i][1] - seg[i][0])
                    pb = seg[j][0] + t[0] * (seg[j][1] - seg[j][0])
                    if np.linalg.norm(pa - pb) - self.body[i].radius - self.body[j].radius < self.margin:
                        continue  # touching already in the start pose (a shoulder and the chest)
                    self.pairs.append((i, j))

    def _world_segments(self, skeleton, pose):
        W = np.asarray(skeleton.fk(pose))
        out = []
        for c, j in zip(self.body, self.joint_idx):
            out.append((W[j, :3, :3] @ c.start + W[j, :3, 3], W[j, :3, :3] @ c.end + W[j, :3, 3]))
        return out

    def distances(self, model, state):
        """Every pair's signed distance and contact data.

        Returns
        -------
        list of tuple
            ``(d (F,), n (F, 3) from b toward a, body a, local point on a (F, 3), body b or None,
            local point on b (F, 3) or None)``.
        """
        segs = []
        for c, j in zip(self.body, self.joint_idx):
            e = model.ext(j)
            R, t = state.rot[:, e], state.pos[:, e]
            segs.append((R @ c.start + t, R @ c.end + t, R, t))
        out = []
        nb = len(self.body)
        if self.obstacles and nb:
            F = state.q.shape[0]
            A = np.stack([sg[0] for sg in segs], 1).reshape(-1, 3)  # (F * nb, 3)
            B = np.stack([sg[1] for sg in segs], 1).reshape(-1, 3)
            rad = np.tile([c.radius for c in self.body], F)
            Rall = np.stack([sg[2] for sg in segs], 1).reshape(-1, 3, 3)
            tall = np.stack([sg[3] for sg in segs], 1).reshape(-1, 3)
            for oi, o in enumerate(self.obstacles):
                sp, d, n = _obstacle_distance(A, B, rad, o)
                p = A + sp[:, None] * (B - A)
                local = np.einsum("fji,fj->fi", Rall, p - tall).reshape(F, nb, 3)
                d = d.reshape(F, nb)
                n = np.asarray(n).reshape(F, nb, 3)
                for i in range(nb):
                    if (i, oi) in self.skip:
                        continue
                    out.append((d[:, i], n[:, i], i, local[:, i], None, None))
        for i, j in self.pairs:
            a1, b1, R1, t1 = segs[i]
            a2, b2, R2, t2 = segs[j]
            s, u = _seg_seg(a1, b1, a2, b2)
            p1 = a1 + s[:, None] * (b1 - a1)
            p2 = a2 + u[:, None] * (b2 - a2)
            v = p1 - p2
            dist = np.linalg.norm(v, axis=-1)
            n = v / np.maximum(dist, 1e-12)[:, None]
            d = dist - self.body[i].radius - self.body[j].radius
            out.append((d, n, i, np.einsum("fji,fj->fi", R1, p1 - t1), j,
                        np.einsum("fji,fj->fi", R2, p2 - t2)))
        return out

    def penetration(self, model, state) -> np.ndarray:
        """Deepest penetration (F,) over all pairs, metres (0 when apart)."""
        pairs = self.distances(model, state)
        if not pairs:
            return np.zeros(state.q.shape[0])
        return np.maximum(0.0, -np.min(np.stack([p[0] for p in pairs], 1), 1))

    def rows(self, model, state):
        """Top-priority rows for pairs within ``margin``: ``(e (F, r), J (F, r, k), pen (F,))``;
        ``e`` is None when no pair is near."""
        F = state.q.shape[0]
        pairs = self.distances(model, state)
        pen = np.zeros(F)
        es, Js = [], []
        for d, n, i, pl, j, ql in pairs:
            pen = np.maximum(pen, -d)
            near = d < self.margin
            if not near.any():
                continue
            Ja = model.point_jacobian(state, self.joint_idx[i], pl)[1]
            if j is not None:
                Ja = Ja - model.point_jacobian(state, self.joint_idx[j], ql)[1]
            row = np.einsum("fi,fik->fk", n, Ja) * near[:, None]
            es.append(np.where(near, self.margin - d, 0.0))
            Js.append(row)
        if not es:
            return None, None, pen
        return np.stack(es, 1), np.stack(Js, 1), np.maximum(pen, 0.0)
