"""3-D shape interpolation between two triangle meshes with different numbers of vertices and
facets, in the facet-based way of Hong, Magnenat-Thalmann & Thalmann (1988): correspondence of
facets first, then of vertices; facets without a partner appear or disappear.

0. The mesh with fewer facets is refined first (each triangle into four at its edge midpoints,
   which leaves its surface exactly as it was) while it has less than a quarter of the other's
   facets, so that a facet of one is not asked to become a facet sixty times smaller.
1. Both meshes are normalised into the unit box (centre and size per axis), so that matching
   compares shapes, not positions or sizes.
2. Facets: every facet of the mesh with more facets (``L``) takes the nearest facet of the other
   (``S``) by centroid. Of the ``L`` facets that chose the same ``S`` facet, the nearest is its
   partner; the others *disappear*: their corners go to the nearest points of the other surface,
   so they end flattened onto it. ``S`` facets that no ``L`` facet chose *appear* likewise: they
   start flattened onto the first surface, at its points nearest their corners. (Growing them
   from single points, the other choice, leaves the half-way mesh full of holes.)
3. Vertices: a facet and its partner correspond corner to corner, rotated to the cyclic order
   (orientation kept) with the least distance. In-between vertices are the distinct pairs
   (start vertex, end vertex), so facets sharing both ends of an edge stay joined.

The blend is one triangle mesh whose vertices move on straight lines: ``start`` at ``t = 0``
(every facet of the first mesh exactly once, the appearing facets collapsed to points) and
``end`` at ``t = 1`` (every facet of the second mesh exactly once). Pure numpy and scipy; the
meshes are plain arrays, so trimesh objects are passed as ``mesh.vertices, mesh.faces``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from kinematics.errors import DrawingError

__all__ = ["ShapeBlend", "shape_blend", "subdivide", "MATCHED", "DISAPPEAR", "APPEAR"]

MATCHED, DISAPPEAR, APPEAR = 0, 1, 2


def _check_mesh(v, f, which: str):
    v = np.asarray(v, dtype=np.float64)
    f = np.asarray(f)
    if v.ndim != 2 or v.shape[1] != 3 or len(v) < 3 or not np.all(np.isfinite(v)):
        raise DrawingError(f"{which} mesh: vertices of shape {v.shape}; need finite (V >= 3, 3)")
    if f.ndim != 2 or f.shape[1] != 3 or len(f) < 1 or not np.issubdtype(f.dtype, np.integer):
        raise DrawingError(f"{which} mesh: faces of shape {f.shape}; need (T >= 1, 3) vertex indices")
    if f.min() < 0 or f.max() >= len(v):
        raise DrawingError(f"{which} mesh: a face uses vertex {int(f.max())}; valid 0..{len(v) - 1}")
    return v, f.astype(np.intp)


def closest_on_triangles(p, a, b, c):
    """Closest points of triangles ``(a, b, c)`` to points ``p`` (all (N, 3)), as barycentric
    weights (N, 3) (Ericson, *Real-Time Collision Detection*, 5.1.5, vectorised)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.einsum("ni,ni->n", ab, ap), np.einsum("ni,ni->n", ac, ap)
    bp = p - b
    d3, d4 = np.einsum("ni,ni->n", ab, bp), np.einsum("ni,ni->n", ac, bp)
    cp = p - c
    d5, d6 = np.einsum("ni,ni->n", ab, cp), np.einsum("ni,ni->n", ac, cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        v_in, w_in = vb / denom, vc / denom
        v_ab = d1 / (d1 - d3)
        w_ac = d2 / (d2 - d6)
        w_bc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
    n = len(p)
    bary = np.stack([1.0 - v_in - w_in, v_in, w_in], axis=1)
    cases = [
        ((d1 <= 0) & (d2 <= 0), np.tile([1.0, 0.0, 0.0], (n, 1))),
        ((d3 >= 0) & (d4 <= d3), np.tile([0.0, 1.0, 0.0], (n, 1))),
        ((d6 >= 0) & (d5 <= d6), np.tile([0.0, 0.0, 1.0], (n, 1))),
        ((vc <= 0) & (d1 >= 0) & (d3 <= 0), np.stack([1.0 - v_ab, v_ab, 0.0 * v_ab], axis=1)),
        ((vb <= 0) & (d2 >= 0) & (d6 <= 0), np.stack([1.0 - w_ac, 0.0 * w_ac, w_ac], axis=1)),
        ((va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0), np.stack([0.0 * w_bc, 1.0 - w_bc, w_bc], axis=1)),
    ]
    done = np.zeros(n, bool)
    for mask, val in cases:  # Voronoi regions in Ericson's order; the first that applies wins
        use = mask & ~done
        bary[use] = val[use]
        done |= use
    return np.nan_to_num(bary, nan=1.0 / 3.0)


def _nearest_on_surface(q, nverts, faces, real_verts, k: int = 16):
    """Nearest points of a mesh's surface (normalised vertices ``nverts``) to ``q`` (N, 3), in the
    mesh's real coordinates (``real_verts``), through the same triangle and barycentric weights.
    The ``k`` facets with the nearest centroids are the candidates."""
    if len(q) == 0:
        return np.zeros((0, 3))
    cen = nverts[faces].mean(axis=1)
    k = min(k, len(faces))
    _, cand = cKDTree(cen).query(q, k=k)
    cand = cand.reshape(len(q), k)
    tri = faces[cand]                                             # (N, k, 3)
    qq = np.repeat(q, k, axis=0)
    A, B, C = (nverts[tri[..., i]].reshape(-1, 3) for i in range(3))
    w = closest_on_triangles(qq, A, B, C)                          # (N k, 3)
    pts = w[:, :1] * A + w[:, 1:2] * B + w[:, 2:] * C
    best = np.argmin(np.linalg.norm(pts - qq, axis=1).reshape(len(q), k), axis=1)
    rows = np.arange(len(q)) * k + best
    t = tri.reshape(-1, 3)[rows]
    return np.einsum("ni,nij->nj", w[rows], real_verts[t])


def _normalise(v: np.ndarray) -> np.ndarray:
    lo, hi = v.min(axis=0), v.max(axis=0)
    size = np.where(hi - lo > 0, hi - lo, 1.0)
    return (v - 0.5 * (lo + hi)) / size


@dataclass(frozen=True, eq=False)
class ShapeBlend:
    """An in-between mesh family from one mesh to another.

    Attributes
    ----------
    start, end : ndarray, shape (V, 3)
        Vertex positions at ``t = 0`` and ``t = 1``.
    faces : ndarray of int, shape (T, 3)
    kind : ndarray of int, shape (T,)
        :data:`MATCHED` (a facet and its partner), :data:`DISAPPEAR` (a facet of the first mesh
        without a partner: it ends flattened onto the second surface) or :data:`APPEAR` (a facet
        of the second mesh without a partner: it starts flattened onto the first).
    source_a, source_b : ndarray of int, shape (T,)
        The facet of the first / second mesh (as given) each blend facet lies in at ``t = 0`` /
        ``t = 1`` (-1 for a facet that appears / disappears there).
    """

    start: np.ndarray
    end: np.ndarray
    faces: np.ndarray
    kind: np.ndarray
    source_a: np.ndarray
    source_b: np.ndarray

    def at(self, t) -> np.ndarray:
        """Vertex positions at times ``t`` (F,) in [0, 1]: shape (F, V, 3) (or (V, 3) for a scalar)."""
        t = np.asarray(t, dtype=np.float64)
        w = t.reshape(-1, 1, 1)
        out = (1.0 - w) * self.start[None] + w * self.end[None]
        return out[0] if t.ndim == 0 else out

    @property
    def counts(self) -> dict:
        """Numbers of matched, disappearing and appearing facets."""
        return {"matched": int(np.sum(self.kind == MATCHED)), "disappear": int(np.sum(self.kind == DISAPPEAR)),
                "appear": int(np.sum(self.kind == APPEAR))}


def subdivide(vertices, faces) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split every triangle into four at its edge midpoints (the surface is unchanged).

    Returns
    -------
    vertices : ndarray, shape (V + E, 3)
    faces : ndarray of int, shape (4 T, 3)
        Triangle ``4 i + k`` lies in old triangle ``i``, oriented the same way.
    parent : ndarray of int, shape (4 T,)
    """
    v, f = np.asarray(vertices, dtype=np.float64), np.asarray(faces, dtype=np.intp)
    e = np.stack([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]], axis=1).reshape(-1, 2)   # (3T, 2)
    uniq, inv = np.unique(np.sort(e, axis=1), axis=0, return_inverse=True)
    mid = len(v) + inv.reshape(-1, 3)                                                # (T, 3): m01 m12 m20
    nv = np.concatenate([v, 0.5 * (v[uniq[:, 0]] + v[uniq[:, 1]])])
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    m01, m12, m20 = mid[:, 0], mid[:, 1], mid[:, 2]
    nf = np.stack([np.stack([a, m01, m20], 1), np.stack([m01, b, m12], 1),
                   np.stack([m20, m12, c], 1), np.stack([m01, m12, m20], 1)], axis=1).reshape(-1, 3)
    return nv, nf, np.repeat(np.arange(len(f)), 4)


def shape_blend(vertices_a, faces_a, vertices_b, faces_b, refine: bool = True) -> ShapeBlend:
    """Correspondence between two meshes and the in-between mesh (see the module notes).

    Parameters
    ----------
    vertices_a, faces_a : array_like, shapes (Va, 3), (Ta, 3)
        The first mesh (metres, triangles).
    vertices_b, faces_b : array_like, shapes (Vb, 3), (Tb, 3)
        The second mesh.
    refine : bool
        Subdivide the mesh with fewer facets (step 0 of the notes). ``source_a`` / ``source_b``
        always name facets of the meshes as given.

    Returns
    -------
    ShapeBlend
    """
    va, fa = _check_mesh(vertices_a, faces_a, "first")
    vb, fb = _check_mesh(vertices_b, faces_b, "second")
    pa, pb = np.arange(len(fa)), np.arange(len(fb))  # each working facet's facet as given
    while refine and 4 * len(fa) < len(fb):
        va, fa, par = subdivide(va, fa)
        pa = pa[par]
    while refine and 4 * len(fb) < len(fa):
        vb, fb, par = subdivide(vb, fb)
        pb = pb[par]
    swap = len(fb) > len(fa)          # work with L (more facets) -> S, then turn round if needed
    vl, fl, vs, fs = (vb, fb, va, fa) if swap else (va, fa, vb, fb)
    nl, ns = _normalise(vl), _normalise(vs)
    cl, cs = nl[fl].mean(axis=1), ns[fs].mean(axis=1)                 # (TL, 3), (TS, 3)
    dist, choice = cKDTree(cs).query(cl)                              # each L facet's nearest S facet
    # the nearest L facet of each chosen S facet is its partner; the rest of those disappear
    order = np.lexsort((dist, choice))
    first = np.ones(len(order), bool)
    first[1:] = choice[order][1:] != choice[order][:-1]
    partner = np.zeros(len(fl), bool)
    partner[order[first]] = True
    chosen = np.zeros(len(fs), bool)
    chosen[choice] = True
    emerge = np.flatnonzero(~chosen)                                  # S facets nobody chose

    # corner correspondence of partners: the cyclic rotation of the S facet nearest to the L facet
    pl = np.flatnonzero(partner)
    ps = choice[pl]
    rots = np.array([[0, 1, 2], [1, 2, 0], [2, 0, 1]])
    cand = fs[ps][:, rots]                                            # (P, 3 rotations, 3)
    d = np.linalg.norm(ns[cand] - nl[fl[pl]][:, None], axis=-1).sum(axis=-1)
    fs_rot = cand[np.arange(len(pl)), np.argmin(d, axis=1)]           # (P, 3)

    # every blend corner as (start point id, end point id): real vertices, or facet centroids
    # (offset by the vertex count) for the points facets shrink to / grow from
    gone = np.flatnonzero(~partner)
    VL, VS = len(vl), len(vs)
    # unmatched corners travel to / from the nearest point of the other surface (an extra point,
    # numbered after the real vertices, one per distinct vertex)
    gone_v = np.unique(fl[gone])
    emerge_v = np.unique(fs[emerge])
    to_s = _nearest_on_surface(nl[gone_v], ns, fs, vs)                   # (g, 3) on S, real units
    from_l = _nearest_on_surface(ns[emerge_v], nl, fl, vl)               # (e, 3) on L, real units
    map_gone = np.full(VL, -1, np.intp)
    map_gone[gone_v] = VS + np.arange(len(gone_v))
    map_emerge = np.full(VS, -1, np.intp)
    map_emerge[emerge_v] = VL + np.arange(len(emerge_v))
    start_ids = np.concatenate([fl[pl], fl[gone], map_emerge[fs[emerge]]])
    end_ids = np.concatenate([fs_rot, map_gone[fl[gone]], fs[emerge]])
    kind = np.concatenate([np.full(len(pl), MATCHED), np.full(len(gone), DISAPPEAR),
                           np.full(len(emerge), APPEAR)])
    src_l = np.concatenate([pl, gone, np.full(len(emerge), -1)])
    src_s = np.concatenate([ps, np.full(len(gone), -1), emerge])
    start_pool = np.concatenate([vl, from_l])
    end_pool = np.concatenate([vs, to_s])
    pairs = np.stack([start_ids.ravel(), end_ids.ravel()], axis=1)
    uniq, inv = np.unique(pairs, axis=0, return_inverse=True)
    faces = inv.reshape(-1, 3)
    start, end = start_pool[uniq[:, 0]], end_pool[uniq[:, 1]]
    if swap:  # the first mesh was S: run the blend the other way round
        start, end = end, start
        kind = np.where(kind == DISAPPEAR, APPEAR, np.where(kind == APPEAR, DISAPPEAR, kind))
        src_l, src_s = src_s, src_l
    src_a = np.where(src_l >= 0, pa[np.maximum(src_l, 0)], -1)
    src_b = np.where(src_s >= 0, pb[np.maximum(src_s, 0)], -1)
    return ShapeBlend(start, end, faces, kind, src_a, src_b)
