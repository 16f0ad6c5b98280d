"""The Parke/Waters face on the MakeHuman body (``figures`` may not import ``face``: the scene
composes them here).

Two ways were built and compared on pictures (``docs/makehuman.md``):

``"transfer"`` (the default)
    The MakeHuman head stays; the face rig's displacements (expressions, Waters muscles, the jaw,
    visemes) are carried onto MakeHuman's face vertices. The rig's skin, in its face frame, is
    aligned to the MakeHuman head by a per-axis scale and a shift fitted on landmarks (the eyes,
    chin, nose tip, crown and the back of the head), then warped onto MakeHuman's face
    (:mod:`kinetoscope.face_warp`: a thin-plate spline through landmarks found alike on both
    faces; :attr:`FaceOnBody.fitted`), so that a morphed face (the man's stands up to 2 cm in
    front of the rig's) finds the rig close by. Each MakeHuman head vertex is tied to the
    nearest point of the warped rig skin (a triangle and barycentric weights; lower-lip and chin
    vertices only to the rig's jaw region, the rest only outside it, so the lips do not tear
    where they touch); its displacement is the rig's, interpolated there, scaled by the per-axis
    scale, faded out from 10 mm to 30 mm from the rig's skin, and
    smoothed over the body mesh (six passes of neighbour averaging, upper and lower face apart)
    so it has no cracks. The lips and the inside of the mouth take the rig's colours. The rig's eyeballs and
    eyelids (gaze, pupils, blinks), teeth and tongue are drawn in the eye sockets and the mouth;
    each eye is the rig's scaled uniformly about its centre, the cornea where MakeHuman's is, and
    MakeHuman's lids are opened onto the rig's lid margins (:attr:`FaceOnBody.lid_offsets`).
``"replace"``
    The MakeHuman head is cut off above the neck and the whole rig head drawn in its place,
    aligned the same way.

Both ride on the head joint: the face frame is the head joint's frame at the bind pose, so a
displacement computed there is turned by the head's world rotation each frame (the face vertices
are weighted to the head alone).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from face import rig
from kinematics.errors import unknown_name

from .animation import DeformTrack

__all__ = ["FaceOnBody", "face_on_body", "FACE_MODES", "EYE_PARTS"]

FACE_MODES = ("transfer", "replace")
#: rig parts drawn with the transfer mode (the rest of the head is MakeHuman's)
EYE_PARTS = ("eyeball_left", "eyeball_right", "upper_lid_left", "lower_lid_left", "upper_lid_right",
             "lower_lid_right", "upper_teeth", "lower_teeth", "tongue", "eyebrow_left", "eyebrow_right")
_FADE = (0.010, 0.030)  # m: full transfer within 10 mm of the rig's skin, none beyond 30 mm
_SMOOTH = 6  # neighbour-averaging passes over the transferred field
_LIP_BAND = 0.008  # m: half height of the coloured lips about the mouth line
_BROW_PROUD = 0.0008  # m: the brows stand this far off MakeHuman's skin
_LID_REACH = 0.025  # m: MakeHuman vertices this near an eyeball centre may be moved to open the lids
_LID_BAND = 0.5  # rad: beyond the rim, the lids' stretch fades out over this angle
_LID_MAX = 0.3  # rad: the most a lid vertex turns about the eye's centre
_LID_BINS = 36  # azimuth bins of the rims


def _mh_landmarks(body) -> dict[str, np.ndarray]:
    """Landmarks of the MakeHuman head in the head joint's bind frame (metres)."""
    sk = body.skeleton
    w = sk.fk(body.bind_pose)
    h = sk.joint_index("head")
    r, c = w[h, :3, :3], w[h, :3, 3]
    v = (body.skin.vertices - c) @ r
    head = body.skin.joints[:, 0] == h
    eyes = {s: r.T @ (body.eye_centres[s] - c) for s in ("left", "right")}
    eye_z = 0.5 * (eyes["left"][2] + eyes["right"][2])
    hv = v[head]
    mid = np.abs(hv[:, 1]) < 0.01
    nose_band = mid & (hv[:, 2] < eye_z) & (hv[:, 2] > eye_z - 0.06)
    nose = hv[nose_band][np.argmax(hv[nose_band, 0])]
    back = hv[np.abs(hv[:, 2] - eye_z) < 0.01][:, 0].min()
    crown = hv[:, 2].max()
    front = mid & (hv[:, 0] > 0.03)
    chin = hv[front][np.argmin(hv[front, 2])]  # the lowest midline point of the face
    return {"eye_left": eyes["left"], "eye_right": eyes["right"], "nose_tip": nose,
            "back": np.array([back, 0.0, eye_z]), "crown": np.array([0.0, 0.0, crown]), "chin": chin}


def _rig_landmarks(model) -> dict[str, np.ndarray]:
    mesh = model.mesh
    v = np.asarray(mesh.vertices, float)
    lm = model.landmark_rest_positions()
    skin = v[mesh.part_mask("skin")]
    eyes = {s: v[mesh.part_mask(f"eyeball_{s}")].mean(axis=0) for s in ("left", "right")}
    eye_z = 0.5 * (eyes["left"][2] + eyes["right"][2])
    back = skin[np.abs(skin[:, 2] - eye_z) < 0.01][:, 0].min()
    nose = np.asarray(lm["nose_tip"], float) if "nose_tip" in lm else skin[np.argmax(skin[:, 0])]
    chin = np.asarray(lm["chin"], float) if "chin" in lm else skin[np.argmin(skin[:, 2])]
    return {"eye_left": eyes["left"], "eye_right": eyes["right"], "nose_tip": nose,
            "back": np.array([back, 0.0, eye_z]), "crown": np.array([0.0, 0.0, skin[:, 2].max()]),
            "chin": chin}


def _closest_point_barycentric(p, a, b, c):
    """Closest points on triangles (a, b, c) to points p, all (N, 3): barycentric (N, 3)
    (Ericson, Real-Time Collision Detection, 5.1.5, vectorised)."""
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = np.sum(ab * ap, 1), np.sum(ac * ap, 1)
    bp = p - b
    d3, d4 = np.sum(ab * bp, 1), np.sum(ac * bp, 1)
    cp = p - c
    d5, d6 = np.sum(ab * cp, 1), np.sum(ac * cp, 1)
    va, vb, vc = d3 * d6 - d5 * d4, d5 * d2 - d1 * d6, d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        den = va + vb + vc
        v = np.where(den != 0, vb / den, 0.0)
        w = np.where(den != 0, vc / den, 0.0)
        out = np.stack([1 - v - w, v, w], axis=1)
        # vertex and edge regions, most specific last
        e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        t = np.clip(d1 / (d1 - d3), 0, 1)
        out[e_ab] = np.stack([1 - t, t, 0 * t], 1)[e_ab]
        e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        t = np.clip(d2 / (d2 - d6), 0, 1)
        out[e_ac] = np.stack([1 - t, 0 * t, t], 1)[e_ac]
        e_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
        t = np.clip((d4 - d3) / ((d4 - d3) + (d5 - d6)), 0, 1)
        out[e_bc] = np.stack([0 * t, 1 - t, t], 1)[e_bc]
    one = np.eye(3)
    out[(d1 <= 0) & (d2 <= 0)] = one[0]
    out[(d3 >= 0) & (d4 <= d3)] = one[1]
    out[(d6 >= 0) & (d5 <= d6)] = one[2]
    return np.nan_to_num(out)


def _closest_on_triangles(v, tris, pts, k: int = 6):
    """(triangle index, distance, barycentric) of the closest point of a mesh to each point.

    Candidates are the triangles around the ``k`` nearest mesh vertices (enough on a mesh
    whose triangles are small next to the distances that matter here)."""
    from scipy.spatial import cKDTree
    used = np.unique(tris)
    tree = cKDTree(v[used])
    _, near = tree.query(pts, k=k)
    near = used[near]
    inc = [[] for _ in range(len(v))]
    for t, (i, j, l) in enumerate(tris):
        inc[i].append(t)
        inc[j].append(t)
        inc[l].append(t)
    best_t = np.zeros(len(pts), dtype=np.int64)
    best_d = np.full(len(pts), np.inf)
    best_b = np.zeros((len(pts), 3))
    width = max(len(x) for x in inc)
    table = np.full((len(v), width), -1)
    for i, x in enumerate(inc):
        table[i, :len(x)] = x
    cand = table[near].reshape(len(pts), -1)
    for col in range(cand.shape[1]):
        t = cand[:, col]
        ok = t >= 0
        if not np.any(ok):
            continue
        tri = tris[t[ok]]
        b = _closest_point_barycentric(pts[ok], v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]])
        q = np.einsum("nk,nkc->nc", b, v[tri])
        d = np.linalg.norm(q - pts[ok], axis=1)
        idx = np.flatnonzero(ok)
        better = d < best_d[idx]
        best_d[idx[better]] = d[better]
        best_t[idx[better]] = t[ok][better]
        best_b[idx[better]] = b[better]
    return best_t, best_d, best_b


def _fit_axes(src: dict, dst: dict) -> tuple[np.ndarray, np.ndarray]:
    """Per-axis scale s and shift t with dst ~ s * src + t (least squares per axis)."""
    use = {0: ("eye_left", "eye_right", "nose_tip", "back", "chin"),
           1: ("eye_left", "eye_right"),
           2: ("eye_left", "eye_right", "nose_tip", "crown", "chin")}
    s, t = np.ones(3), np.zeros(3)
    for k, names in use.items():
        a = np.array([src[n][k] for n in names])
        b = np.array([dst[n][k] for n in names])
        if k == 1:  # symmetric: scale only
            s[k] = float(np.dot(a, b) / np.dot(a, a))
            t[k] = 0.0
            continue
        A = np.stack([a, np.ones_like(a)], axis=1)
        (s[k], t[k]), *_ = np.linalg.lstsq(A, b, rcond=None)
    return s, t


@dataclass(eq=False)
class FaceOnBody:
    """The face rig ``model`` fitted onto a MakeHuman ``body`` (see the module docstring)."""

    body: object
    model: object
    mode: str = "transfer"

    def __post_init__(self):
        if self.mode not in FACE_MODES:
            raise unknown_name("face mode", self.mode, FACE_MODES)
        mesh = self.model.mesh
        self.scale, self.shift = _fit_axes(_rig_landmarks(self.model), _mh_landmarks(self.body))
        rest = np.asarray(self.model.rest if hasattr(self.model, "rest") else mesh.vertices, float)
        self._rest = rest
        aligned = rest * self.scale + self.shift  # rig -> head bind frame
        self.aligned = aligned
        sk = self.body.skeleton
        self._head = sk.joint_index("head")
        w = sk.fk(self.body.bind_pose)
        self._bind_r = w[self._head, :3, :3]
        self._bind_c = w[self._head, :3, 3]
        part = np.zeros(len(rest), dtype=int)
        from face.mesh import PARTS
        for k, name in enumerate(PARTS):
            part[mesh.part_mask(name)] = k
        self._part_names = PARTS
        faces = np.asarray(mesh.faces, np.int64)
        colors = np.asarray(mesh.colors, float)[:, :3] / 255.0
        if self.mode == "replace":
            keep_v = np.ones(len(rest), bool)
        else:
            keep_v = np.isin(part, [PARTS.index(p) for p in EYE_PARTS])
        # every rig vertex is drawn at face_vertex * vertex_scale + shift + _part_shift (head bind
        # frame): the per-axis fit, but each eye scaled uniformly and moved (_fit_eyes)
        self.vertex_scale = np.tile(self.scale, (len(rest), 1))
        self._part_shift = np.zeros((len(rest), 3))
        self._eyes = None
        if self.mode == "transfer":
            self._eyes = self._fit_eyes(aligned, part)
            for s, (k, c_rig, c_draw) in self._eyes.items():
                for p in (f"eyeball_{s}", f"upper_lid_{s}", f"lower_lid_{s}"):
                    sel = part == PARTS.index(p)
                    self.vertex_scale[sel] = k
                    self._part_shift[sel] = c_draw - k * c_rig - self.shift
        # the MakeHuman side, in the head's bind frame
        bv = (self.body.skin.vertices - self._bind_c) @ self._bind_r
        head_w = np.where(self.body.skin.joints == self._head, self.body.skin.weights, 0).sum(axis=1)
        self.lid_vertices, self.lid_offsets = self._lids_opened(bv, head_w, part)
        if self.mode == "transfer":  # the brows sit on MakeHuman's brow (lids opened), not sunk in it
            opened = bv.copy()
            opened[self.lid_vertices] += self.lid_offsets
            self._part_shift += self._brows_on_skin(aligned, part, faces, opened, head_w)
        # the track keeps every rig vertex (so rig vertex numbers and landmarks stay valid for
        # whoever reads it); only the drawn parts' triangles reference them
        self.parts_faces = faces[np.all(keep_v[faces], axis=1)]
        self.parts_colors = colors
        self._head_w = head_w
        if self.mode == "replace":
            self._hidden = self._replace_cut(bv, aligned, part)
            self._ties = None
            self.fitted = aligned
        else:
            self._hidden = None
            # the rig's rest skin warped onto MakeHuman's face, for the ties only
            self.fitted = self._warped(aligned, part, faces, bv, head_w)
            self._ties = self._correspond(bv, self.fitted, part, mesh, head_w)

    # -- set-up ----------------------------------------------------------------------------
    def _fit_eyes(self, aligned, part):
        """side -> (k, rig eye centre (3,) in the rig's frame, drawn centre (3,) head bind frame).

        Each eye (ball and lids) is drawn as the rig's, scaled uniformly by ``k`` about its
        centre, so the eyeball stays round (the per-axis scale would squash it) and the gaze
        keeps its direction; ``k`` is MakeHuman's eye separation over the rig's, so one gaze
        target serves both eyes (:meth:`gaze_target`). The centre goes onto MakeHuman's eyeball
        centre, moved forward by the difference of the radii: the rig's cornea is where
        MakeHuman's is, at the rim of its lids (an eye sunk behind them reads as a slit)."""
        from face.mesh import PARTS
        from figures.makehuman import data as mh_data
        assets = mh_data.load()
        rig_eyes = {("left" if e.side > 0 else "right"): e for e in getattr(self.model.mesh, "eyes", ())}
        rest = self._rest
        centre, radius, mh, mh_r = {}, {}, {}, {}
        for s in ("left", "right"):
            ball = part == PARTS.index(f"eyeball_{s}")
            if s in rig_eyes:
                centre[s], radius[s] = np.asarray(rig_eyes[s].centre, float), float(rig_eyes[s].radius)
            else:  # a user's mesh: the ball's bounding box
                lo, hi = rest[ball].min(axis=0), rest[ball].max(axis=0)
                centre[s], radius[s] = 0.5 * (lo + hi), float(0.5 * np.max(hi - lo))
            mh[s] = self._bind_r.T @ (self.body.eye_centres[s] - self._bind_c)
            helper = self.body.vertices[assets.eyes[s]]
            mh_r[s] = float(np.linalg.norm(helper - self.body.eye_centres[s], axis=1).mean())
        k = float((mh["left"][1] - mh["right"][1]) / (centre["left"][1] - centre["right"][1]))
        out = {}
        for s in ("left", "right"):
            forward = np.array([max(mh_r[s] - k * radius[s], 0.0), 0.0, 0.0])
            out[s] = (k, centre[s], mh[s] + forward)
        return out

    def _brows_on_skin(self, aligned, part, faces, bv, head_w):
        """Shifts (N, 3), head bind frame, that lay each brow vertex on MakeHuman's skin: the
        closest point of the MakeHuman head, out along its (interpolated) normal by the height
        the vertex has above the rig's own skin (plus :data:`_BROW_PROUD`). A rigid shift
        would leave the brow's flat strip floating in front of a forehead that curves back
        toward the temples, or sunk in it: seen from the side either shows. ``bv`` (V, 3) are
        MakeHuman's vertices in the head's bind frame, ``head_w`` (V,) their head weights."""
        import trimesh

        from face.mesh import PARTS
        out = np.zeros_like(aligned)
        rig_skin = trimesh.Trimesh(aligned, faces[np.all(part[faces] == 0, axis=1)], process=False)
        tri = np.asarray(self.body.skin.faces)
        head = trimesh.Trimesh(bv, tri[np.all(head_w[tri] > 0.5, axis=1)], process=False)
        normals = head.vertex_normals
        for s in ("left", "right"):
            brow = part == PARTS.index(f"eyebrow_{s}")
            q = aligned[brow]
            on_rig, _, t_rig = trimesh.proximity.closest_point(rig_skin, q)
            height = np.einsum("ij,ij->i", q - on_rig, rig_skin.face_normals[t_rig])
            on_mh, _, t_mh = trimesh.proximity.closest_point(head, q)
            # the outer skin, seen from the front: where the rig's brow lies behind MakeHuman's
            # (a morphed brow ridge), its closest skin point can be an inner fold of the lids;
            # a ray from in front onto the head finds the forehead itself
            front = q + np.array([0.2, 0.0, 0.0])
            hit, ray, tri_hit = head.ray.intersects_location(front, np.tile([-1.0, 0.0, 0.0], (len(q), 1)),
                                                              multiple_hits=False)
            on_mh[ray], t_mh[ray] = hit, tri_hit
            corners = head.faces[t_mh]
            bary = trimesh.triangles.points_to_barycentric(head.vertices[corners], on_mh)
            n = np.einsum("vkc,vk->vc", normals[corners], bary)
            n *= np.where(n[:, :1] < 0, -1.0, 1.0)  # the forehead faces forward (+X)
            n /= np.linalg.norm(n, axis=1, keepdims=True)
            out[brow] = on_mh + n * (np.maximum(height, 0.0) + _BROW_PROUD)[:, None] - q
        return out

    def _warped(self, aligned, part, faces, bv, head_w):
        """The rig's vertices (N, 3), head bind frame, its skin carried onto MakeHuman's face by
        :func:`kinetoscope.face_warp.face_warp` through the landmarks both faces share; the
        other parts as ``aligned``."""
        from figures.makehuman import data as mh_data

        from . import face_warp
        assets = mh_data.load()
        eyes = {s: self._bind_r.T @ (self.body.eye_centres[s] - self._bind_c) for s in ("left", "right")}
        radius = float(np.mean([np.linalg.norm(self.body.vertices[assets.eyes[s]] - self.body.eye_centres[s],
                                               axis=1).mean() for s in ("left", "right")]))
        head = head_w > 0.5
        dst = face_warp.makehuman_face_landmarks(bv, head, np.asarray(self.body.skin.faces), eyes, radius)
        skin = part == 0
        src = face_warp.rig_face_landmarks(aligned, skin, faces, self.model)
        # the skull behind the face stays where the per-axis fit put it
        anchors = aligned[skin & (aligned[:, 0] < src["eye_left"][0] - 0.07)][::25]
        warp = face_warp.face_warp(src, dst, anchors)
        out = aligned.copy()
        out[skin] = warp(aligned[skin])
        self.landmarks = dst
        return out

    def _lids_opened(self, bv, head_w, part):
        """MakeHuman's lid skin moved onto the rig's lid margins at rest: (vertex indices (n,),
        offsets (n, 3), head bind frame). Empty in replace mode.

        MakeHuman's eye opening is narrower than the rig's (its upper lid edge sits about 4 mm
        lower): over the rig's eyeball it would show a slit with the iris half hidden. The upper
        lid is opened (weighted by the sine of the azimuth, nothing at the corners). About
        MakeHuman's eyeball centre, in spherical angles from the forward axis, each lid vertex's
        angle ``theta`` at azimuth ``phi`` is stretched so that the rim (the skin's smallest
        ``theta`` at that azimuth) lands on the rig's drawn margin (its lids' smallest
        ``theta``), the stretch fading out over :data:`_LID_BAND` radians beyond the rim; the
        distance from the centre is kept, so the lid stays on its curve."""
        from face.mesh import PARTS
        if self._eyes is None:
            return np.zeros(0, np.int64), np.zeros((0, 3))
        rest = self._rest * self.vertex_scale + self.shift + self._part_shift   # drawn, at rest
        bins = np.linspace(-np.pi, np.pi, _LID_BINS + 1)
        centres = 0.5 * (bins[1:] + bins[:-1])
        verts, offs = [], []
        for s in ("left", "right"):
            c = self._bind_r.T @ (self.body.eye_centres[s] - self._bind_c)

            def angles(p, c=c):
                q = p - c
                r = np.linalg.norm(q, axis=1)
                return r, np.arccos(np.clip(q[:, 0] / r, -1, 1)), np.arctan2(q[:, 2], q[:, 1])

            near = np.flatnonzero((head_w > 0.5) & (np.linalg.norm(bv - c, axis=1) < _LID_REACH)
                                  & (bv[:, 0] > c[0]))
            r_mh, th_mh, ph_mh = angles(bv[near])
            lids = np.isin(part, [PARTS.index(f"upper_lid_{s}"), PARTS.index(f"lower_lid_{s}")])
            _, th_rig, ph_rig = angles(rest[lids])

            def rim(th, ph):
                """Smallest theta per azimuth bin, periodic linear interpolation."""
                b = np.clip(np.digitize(ph, bins) - 1, 0, _LID_BINS - 1)
                lo = np.full(_LID_BINS, np.nan)
                np.fmin.at(lo, b, th)
                ok = np.isfinite(lo)
                return lambda x: np.interp(x, centres[ok], lo[ok], period=2 * np.pi)

            want = rim(th_rig, ph_rig)(ph_mh)
            have = rim(th_mh, ph_mh)(ph_mh)
            out = have + _LID_BAND
            inside = th_mh < out
            stretched = out - (out - th_mh) * (out - want) / np.maximum(out - have, 1e-6)
            # the upper lid only (fading to nothing at the corners): MakeHuman's lower lid is
            # already at the rig's margin, and moving it creases the skin under the eye
            upper = np.clip(np.sin(ph_mh), 0.0, 1.0)
            new = th_mh + upper * (np.where(inside, np.clip(stretched, th_mh - _LID_MAX, th_mh + _LID_MAX), th_mh) - th_mh)
            q = np.column_stack([np.cos(new), np.sin(new) * np.cos(ph_mh), np.sin(new) * np.sin(ph_mh)])
            moved = c + r_mh[:, None] * q
            keep = inside & (np.abs(new - th_mh) > 1e-6)
            verts.append(near[keep])
            offs.append(moved[keep] - bv[near[keep]])
        return np.concatenate(verts), np.concatenate(offs)

    def _replace_cut(self, bv, aligned, part):
        """MakeHuman triangles hidden under the rig head (above the rig's neck bottom)."""
        skin = aligned[part == 0]
        z_cut = skin[:, 2].min() + 0.35 * (self.shift[2] - skin[:, 2].min())  # mid-neck of the rig
        tri = np.asarray(self.body.skin.faces)
        above = bv[:, 2] > z_cut
        return np.all(above[tri], axis=1)

    def _correspond(self, bv, aligned, part, mesh, head_w):
        skin_mask = part == 0
        faces = np.asarray(mesh.faces, np.int64)
        sf = faces[np.all(skin_mask[faces], axis=1)]
        jaw = np.asarray(mesh.jaw_weight, float)
        tri_jaw = jaw[sf].mean(axis=1) > 0.5
        cand = np.flatnonzero(head_w > 0.5)
        # MakeHuman vertices that MakeHuman itself gives to the jaw (the jaw bone and every bone
        # under it: chin, lower lip, tongue) are the lower face
        from figures.makehuman import data as mh_data
        assets = mh_data.load()
        under_jaw = np.zeros(len(assets.bones), bool)
        for k in range(len(assets.bones)):
            b = k
            while b >= 0 and not under_jaw[k]:
                under_jaw[k] = assets.bones[b] == "jaw"
                b = int(assets.bone_parent[b])
        w_jaw = np.zeros(len(bv))
        sel = under_jaw[assets.weight_bone] & (assets.weight_vertex < len(bv))
        np.add.at(w_jaw, assets.weight_vertex[sel], assets.weight_value[sel])
        tot = np.zeros(len(bv))
        np.add.at(tot, assets.weight_vertex, assets.weight_value)
        lower = w_jaw / np.maximum(tot, 1e-12) > 0.5
        self.lower_face = lower
        tri_idx = np.zeros(len(cand), dtype=np.int64)
        dist = np.full(len(cand), np.inf)
        bary = np.zeros((len(cand), 3))
        for is_jaw in (False, True):
            tris = sf[tri_jaw == is_jaw]
            if not len(tris):
                continue
            sel_v = lower[cand] == is_jaw
            if not np.any(sel_v):
                continue
            t, d, b = _closest_on_triangles(aligned, tris, bv[cand[sel_v]])
            tri_idx[sel_v] = np.flatnonzero(tri_jaw == is_jaw)[t]
            dist[sel_v] = d
            bary[sel_v] = b
        fade = np.clip((_FADE[1] - dist) / (_FADE[1] - _FADE[0]), 0.0, 1.0) * np.clip(head_w[cand], 0, 1)
        keep = fade > 0
        verts = cand[keep]
        smooth = self._smoother(verts, lower[verts])
        return {"vertex": verts, "corner": sf[tri_idx[keep]], "bary": bary[keep],
                "fade": smooth @ fade[keep], "smooth": smooth}

    def _smoother(self, verts: np.ndarray, lower: np.ndarray, rounds: int = _SMOOTH):
        """Sparse (n, n) operator: ``rounds`` passes of neighbour averaging over the body mesh,
        among ``verts`` and never between the lower (jaw) and upper face, so the field has no
        cracks where the transfer fades and the lips stay apart."""
        import scipy.sparse as sp
        n = len(verts)
        local = np.full(self.body.skin.n_vertices, -1)
        local[verts] = np.arange(n)
        tri = np.asarray(self.body.skin.faces)
        e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        a, b = local[e[:, 0]], local[e[:, 1]]
        ok = (a >= 0) & (b >= 0)
        a, b = a[ok], b[ok]
        same = lower[a] == lower[b]
        a, b = a[same], b[same]
        adj = sp.coo_matrix((np.ones(2 * len(a)), (np.r_[a, b], np.r_[b, a])), shape=(n, n)).tocsr()
        adj.data[:] = 1.0
        adj = adj + sp.identity(n, format="csr")
        step = sp.diags(1.0 / np.asarray(adj.sum(axis=1)).ravel()) @ adj
        out = sp.identity(n, format="csr")
        for _ in range(rounds):
            out = step @ out
        return out.tocsr()

    def vertex_colors(self, base) -> np.ndarray:
        """Per-vertex colours (V, 3) of the body: ``base``, with the rig's colours (lips, the
        mouth's inside) where the face is transferred."""
        out = np.tile(np.asarray(base, float)[:3], (self.body.skin.n_vertices, 1))
        if self._ties is None:
            return out
        t = self._ties
        rig = np.asarray(self.model.mesh.colors, float)[:, :3] / 255.0
        col = np.einsum("vkc,vk->vc", rig[t["corner"]], t["bary"])
        skin = rig[self.model.mesh.part_mask("skin")].mean(axis=0)
        # only where the rig's colour differs from its skin tone (lips, mouth), blended by fade
        differ = np.clip(np.linalg.norm(col - skin, axis=1) / 0.25, 0, 1) * t["fade"]
        # the rig's lips are fuller than MakeHuman's: colour only a band about the mouth line
        lm = self.model.landmark_rest_positions()
        mouth = 0.5 * (lm["upper_lip_top"] + lm["lower_lip_bottom"]) * self.scale + self.shift
        half = 0.5 * abs(lm["mouth_corner_left"][1] - lm["mouth_corner_right"][1]) * self.scale[1]
        bv = (self.body.skin.vertices[t["vertex"]] - self._bind_c) @ self._bind_r
        r = np.hypot((bv[:, 1] - mouth[1]) / (half * 1.05), (bv[:, 2] - mouth[2]) / _LIP_BAND)
        differ *= np.clip((1.25 - r) / 0.25, 0, 1)
        out[t["vertex"]] = out[t["vertex"]] * (1 - differ[:, None]) + col * differ[:, None]
        return out

    # -- per frame -------------------------------------------------------------------------
    def _head_frames(self, world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return world[:, self._head, :3, :3], world[:, self._head, :3, 3]

    def skin_points(self, skin_points: np.ndarray, face_vertices: np.ndarray, world: np.ndarray) -> np.ndarray:
        """The skinned body (F, V, 3) with the face's displacements added (transfer mode)."""
        if self._ties is None:
            return skin_points
        t = self._ties
        delta = face_vertices - self._rest  # (F, N, 3), face frame
        d = np.einsum("fvkc,vk->fvc", delta[:, t["corner"]], t["bary"]) * self.scale
        sm = t["smooth"]
        d = np.stack([(sm @ d[f]) for f in range(len(d))]) * t["fade"][None, :, None]
        r, _ = self._head_frames(world)
        rel = r @ self._bind_r.T  # the head's rotation from the bind pose
        out = skin_points.copy()
        # the bind frame's axes are the head frame's: turn the displacement with the head
        out[:, t["vertex"]] += np.einsum("fij,fvj->fvi", rel @ self._bind_r, d)
        # the lids opened onto the rig's margins, at every frame
        out[:, self.lid_vertices] += np.einsum("fij,vj->fvi", rel @ self._bind_r, self.lid_offsets)
        return out

    def skin_faces(self, faces: np.ndarray) -> np.ndarray:
        """The body's triangles, less the hidden head in replace mode."""
        return faces if self._hidden is None else faces[~self._hidden]

    def parts_points(self, face_vertices: np.ndarray, world: np.ndarray) -> np.ndarray:
        """World points (F, N, 3) of every rig vertex on the body (the drawn parts' triangles are
        :attr:`parts_faces`)."""
        local = face_vertices * self.vertex_scale + self.shift + self._part_shift
        r, c = self._head_frames(world)
        rel = r @ self._bind_r.T
        # head bind frame -> world at the bind pose -> carried by the head's motion
        bind_world = local @ self._bind_r.T + self._bind_c
        return np.einsum("fij,fvj->fvi", rel, bind_world - self._bind_c) + c[:, None]

    def tracks(self, skin: DeformTrack, face_vertices: np.ndarray, world: np.ndarray) -> tuple[DeformTrack, DeformTrack]:
        """(skin track with the face on it, the rig parts' track)."""
        pts = self.skin_points(skin.points, face_vertices, world)
        color = skin.color if self._ties is None or np.ndim(skin.color) == 2 else self.vertex_colors(skin.color)
        body = DeformTrack(skin.name, self.skin_faces(np.asarray(skin.faces)), pts, color)
        parts = DeformTrack("face", self.parts_faces, self.parts_points(face_vertices, world),
                            self.parts_colors)
        return body, parts

    def gaze_target(self, local: np.ndarray) -> np.ndarray:
        """The point (..., 3) the rig's eyes must aim at, in the rig's face frame, for the drawn
        eyes to look exactly at ``local`` (..., 3): a point carried into the rig's face frame by
        :meth:`gaze_frame` (what ``face_track`` does with a scene's gaze target). The drawn eyes
        are the rig's scaled by ``k`` about moved centres (see ``_fit_eyes``), so the aim is the
        rig's eye centre plus the drawn eye's direction to the target."""
        local = np.asarray(local, float)
        if self._eyes is None:
            return local
        k, c_rig, c_draw = self._eyes["left"]
        return c_rig + (local * self.scale + self.shift - c_draw) / k

    def gaze_frame(self, world: np.ndarray) -> np.ndarray:
        """World transforms (F, 4, 4) of the rig's face frame on the body (for gaze targets)."""
        r, c = self._head_frames(world)
        rel = r @ self._bind_r.T
        out = np.zeros((len(world), 4, 4))
        out[:, :3, :3] = np.einsum("fij,jk->fik", rel @ self._bind_r, np.diag(self.scale))
        out[:, :3, 3] = c + np.einsum("fij,j->fi", rel @ self._bind_r, self.shift)
        out[:, 3, 3] = 1.0
        return out


@lru_cache(maxsize=8)
def _cached(body, model, mode: str) -> FaceOnBody:
    return FaceOnBody(body, model, mode)


def face_on_body(figure, model, mode: str = "transfer") -> FaceOnBody | None:
    """The face fitted onto ``figure``'s MakeHuman surface (None for other figures), cached."""
    body = getattr(figure, "surface", None)
    if body is None:
        return None
    return _cached(body, model, mode)


def mount_transforms(figure, poses: np.ndarray, model=None) -> np.ndarray:
    """The rig's face frame on a MakeHuman figure (F, 4, 4): the head joint's bind frame with the
    fitted per-axis scale and shift (what ``face_track.mount_transforms`` is for other figures)."""
    if model is None:
        model = rig.default_model()
    return face_on_body(figure, model).gaze_frame(figure.skeleton.fk(np.atleast_2d(poses)))


def compose(figure, skin: DeformTrack, face: DeformTrack, world: np.ndarray, model=None,
            mode: str = "transfer") -> tuple[DeformTrack, DeformTrack]:
    """Put a mounted face track (rig vertices carried by :func:`mount_transforms`) onto the body.

    Returns the body's skin track with the face's displacements (and lip colours), and the track
    of the rig parts drawn on it (eyes, lids, teeth, tongue).
    """
    if model is None:
        model = rig.default_model()
    fob = face_on_body(figure, model, mode)
    # the track was carried by mount_transforms (the default rig's frame): undo exactly that
    m = face_on_body(figure, rig.default_model()).gaze_frame(world)
    inv = np.linalg.inv(m)
    local = np.einsum("fij,fvj->fvi", inv[:, :3, :3], face.points) + inv[:, None, :3, 3]
    body, parts = fob.tracks(skin, local, world)
    if hasattr(face, "params"):
        parts.params = face.params  # the rig parameters per frame, as face_track keeps them
    return body, parts
