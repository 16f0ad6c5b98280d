"""The face rig: Parke's expression parameters and Waters' muscles turned into vertex positions.

:class:`FaceModel` holds a :class:`~face.mesh.FaceMesh` and a parameter vector layout: the Parke
expression parameters of ``data/face/expression.yaml`` followed by one contraction per muscle
(``data/face/muscles.yaml``). ``deform(params)`` maps ``(F, P)`` parameters to ``(F, N, 3)``
positions in four steps, all vectorised over frames and vertices:

1. **linear fields** (muscles, region interpolation, scaling, offsets): every such parameter is a
   fixed displacement field evaluated once from the rest shape and stored as one sparse column;
   a frame is ``rest + params @ fields`` (one sparse product for all frames);
2. **jaw** (Parke's rotation): the lower face turns about the hinge axis through the two jaw-hinge
   landmarks by ``jaw_weight * jaw_rotation`` (Rodrigues, per vertex); lower teeth and tongue take
   the full angle;
3. **procedural eyes**: eyeballs turn to the gaze and their pupil ring scales; each lid's margin
   elevation comes from its opening, blink and the gaze pitch (the upper lid follows the eye);
4. **contact constraints**: lip vertices are projected in front of the teeth (the lower lip in the
   jaw's frame), lid vertices outside the eyeball sphere.

Steps 1-3 read only the rest shape and the parameters, so the result is independent of any order
and bit-identical for the same parameters.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from kinematics.errors import LimitError, ShapeError, check_finite, unknown_name

from ._data import face_yaml
from .mesh import FaceMesh, default_face, lid_positions
from .muscles import _side_mask, default_muscles, face_unit

__all__ = ["FaceModel", "expression_table", "default_model"]

_LIP_MARGIN = 0.0008  # lips stay this far in front of the teeth's front surface, metres
_LID_MARGIN = 0.0004  # lids stay this far outside the eyeball, metres


@lru_cache(maxsize=1)
def expression_table() -> dict:
    """The Parke expression parameter table (``data/face/expression.yaml``), name -> entry dict."""
    return dict(face_yaml("expression.yaml"))


def _gauss(p, c, r):
    q = (p - np.asarray(c)) / np.asarray(r)
    return np.exp(-np.einsum("ij,ij->i", q, q))


class FaceModel:
    """A deformable face: mesh, muscles, parameter layout and the deformation.

    Parameters
    ----------
    mesh : FaceMesh, optional
        The default procedural head if omitted (or a user's mesh from :func:`face.landmarks.load_user_face`).
    muscles : sequence, optional
        Muscles to use; by default :func:`face.muscles.default_muscles` placed from the landmarks.

    Attributes
    ----------
    param_names : tuple of str
        Parameter names in vector order (expression parameters, then muscle contractions).
    defaults, lower, upper : (P,) float
        Rest values and ranges.
    """

    def __init__(self, mesh: FaceMesh | None = None, muscles=None):
        self.mesh = mesh if mesh is not None else default_face()
        m = self.mesh
        self.rest = np.ascontiguousarray(m.vertices, dtype=np.float64)
        lm = self.landmark_rest_positions()
        self.muscles = list(muscles) if muscles is not None else default_muscles(lm)
        table = expression_table()
        names = list(table)
        meta = {k: dict(v) for k, v in table.items()}
        for mu in self.muscles:
            names.append(mu.name)
            meta[mu.name] = {"default": 0.0, "min": 0.0, "max": 1.0, "unit": "1", "op": "muscle",
                             "region": _muscle_region(mu.name),
                             "doc": f"contraction of {mu.name} ({type(mu).__name__})"}
        self.param_names = tuple(names)
        self.param_info = meta
        self._index = {n: i for i, n in enumerate(names)}
        self.defaults = np.array([float(meta[n]["default"]) for n in names])
        self.lower = np.array([float(meta[n]["min"]) for n in names])
        self.upper = np.array([float(meta[n]["max"]) for n in names])
        self.fu = face_unit(lm)
        self._build_fields(lm)
        self._build_jaw(lm)

    # ------------------------------------------------------------------ layout
    def landmark_rest_positions(self) -> dict:
        """Landmark name -> rest position (3,), metres."""
        return {k: self.rest[i].copy() for k, i in self.mesh.landmarks.items()}

    @property
    def n_params(self) -> int:
        """Parameter count P."""
        return len(self.param_names)

    def index(self, name: str) -> int:
        """Position of a parameter in the vector (accepts a ``face.`` prefix)."""
        key = name[5:] if name.startswith("face.") else name
        try:
            return self._index[key]
        except KeyError:
            raise unknown_name("face parameter", name, self.param_names) from None

    def params(self, values: Mapping[str, float] | None = None, **kw) -> np.ndarray:
        """A (P,) parameter vector: defaults with ``values`` set (validated against the ranges).

        Raises
        ------
        UnknownNameError, LimitError, ShapeError
        """
        p = self.defaults.copy()
        for k, v in {**(values or {}), **kw}.items():
            i = self.index(k)
            f = float(check_finite(v, f"face parameter {k!r}"))
            if not (self.lower[i] - 1e-12 <= f <= self.upper[i] + 1e-12):
                raise LimitError(f"face parameter {self.param_names[i]!r} = {f:g} is outside its range "
                                 f"[{self.lower[i]:g}, {self.upper[i]:g}]")
            p[i] = f
        return p

    # ------------------------------------------------------------------ fields
    def _build_fields(self, lm: dict) -> None:
        m = self.mesh
        P = self.rest
        N = len(P)
        mask = m.muscle_weight if m.muscle_weight is not None else m.muscle_mask.astype(float)
        jw = m.jaw_weight
        s = self.fu / 0.129
        cl, cr = lm["mouth_corner_left"], lm["mouth_corner_right"]
        mc = 0.5 * (cl + cr)
        wm = 0.5 * np.linalg.norm(cl - cr)
        fields: dict[str, np.ndarray] = {}

        def vec(g, d):
            return g[:, None] * (np.asarray(d, float) * s)[None, :]

        g = _gauss(P, mc, (0.03 * s, 1.6 * wm, 0.025 * s)) * mask
        fields["mouth_width"] = np.stack([np.zeros(N), 0.25 * (P[:, 1] - mc[1]) * g, np.zeros(N)], 1)
        for side, name in ((1.0, "left"), (-1.0, "right")):
            c = lm[f"mouth_corner_{name}"]
            g = _gauss(P, c, (0.016 * s, 0.016 * s, 0.014 * s)) * _side_mask(P, side) * mask
            fields[f"mouth_expression_{name}"] = vec(g, (-0.003, 0.003 * side, 0.005))
            g = _gauss(P, c, (0.012 * s, 0.012 * s, 0.012 * s)) * _side_mask(P, side) * mask
            fields[f"mouth_corner_{name}"] = vec(g, (0.0, 0.0, 0.004))
            b = lm[f"brow_middle_{name}"]
            g = _gauss(P, b, (0.015 * s, 0.02 * s, 0.014 * s)) * _side_mask(P, side) * mask
            fields[f"eyebrow_arch_{name}"] = vec(g, (0.0, 0.0, 0.004))
            g = _gauss(P, b, (0.02 * s, 0.03 * s, 0.016 * s)) * _side_mask(P, side) * mask
            fields[f"eyebrow_height_{name}"] = vec(g, (0.0, 0.0, 0.006))
        sep = np.zeros((N, 3))
        for side, name in ((1.0, "left"), (-1.0, "right")):
            g = _gauss(P, lm[f"brow_inner_{name}"], (0.012 * s, 0.01 * s, 0.012 * s)) * _side_mask(P, side) * mask
            sep += vec(g, (0.0, 0.004 * side, 0.0))
        fields["eyebrow_separation"] = sep
        ul, ll = lm["upper_lip_top"], lm["lower_lip_bottom"]
        g = _gauss(P, ul, (0.012 * s, 1.1 * wm, 0.012 * s)) * (1 - jw) * mask
        fields["upper_lip_position"] = vec(g, (0.0, 0.0, 0.004))
        g = _gauss(P, ll, (0.012 * s, 1.0 * wm, 0.012 * s)) * jw * mask
        fields["lower_lip_position"] = vec(g, (0.001, 0.0, -0.004))
        g = _gauss(P, mc, (0.03 * s, 1.5 * wm, 0.03 * s)) * mask
        fields["mouth_lateral"] = vec(g, (0.0, 0.006, 0.0))
        g = _gauss(P, ul, (0.006 * s, wm, 0.006 * s)) * (1 - jw) * mask
        fields["lip_roll_upper"] = vec(g, (-0.003, 0.0, -0.0015))
        g = _gauss(P, ll, (0.006 * s, wm, 0.006 * s)) * jw * mask
        fields["lip_roll_lower"] = vec(g, (-0.003, 0.0, 0.0015))
        puff = np.zeros((N, 3))
        for side, name in ((1.0, "left"), (-1.0, "right")):
            c = lm[f"mouth_corner_{name}"] + np.array([-0.015, 0.015 * side, 0.005]) * s
            g = _gauss(P, c, (0.02 * s, 0.02 * s, 0.02 * s)) * _side_mask(P, side) * mask
            puff += vec(g, (0.002, 0.006 * side, 0.0))
        fields["cheek_puff"] = puff
        fields["jaw_forward"] = vec(jw, (0.004, 0.0, 0.0))
        fields["jaw_lateral"] = vec(jw, (0.0, 0.005, 0.0))
        tongue = np.zeros((N, 3))
        if "tongue" in m.part_ranges:
            sl = m.part_ranges["tongue"]
            x = P[sl, 0]
            t = (x - x.min()) / max(np.ptp(x), 1e-9)
            tongue[sl] = np.stack([0.028 * (0.5 + 0.5 * t), np.zeros_like(t), 0.003 * t], 1) * s
        fields["tongue_out"] = tongue
        for mu in self.muscles:
            fields[mu.name] = mu.field(P, jw) * mask[:, None]
        self._lin_names = [n for n in self.param_names if n in fields]
        self._lin_idx = np.array([self._index[n] for n in self._lin_names])
        cols = [sp.csr_matrix(fields[n].reshape(1, -1)) for n in self._lin_names]
        stacked = sp.vstack(cols).tocsr()  # (K, 3N)
        stacked.eliminate_zeros()
        # fields below 1e-9 m contribute nothing visible; dropping them keeps the product sparse
        stacked.data[np.abs(stacked.data) < 1e-9] = 0.0
        stacked.eliminate_zeros()
        fT = stacked.T.tocsr()  # (3N, K)
        rows = np.flatnonzero(np.diff(fT.indptr))
        self._active = np.unique(rows // 3)  # vertices some field moves
        sel = (self._active[:, None] * 3 + np.arange(3)).ravel()
        self._fields_active = fT[sel].tocsr()  # (3|A|, K)
        self._fields_T = fT
        self.fields = {n: fields[n] for n in self._lin_names}

    def _build_jaw(self, lm: dict) -> None:
        m = self.mesh
        hl, hr = lm["jaw_hinge_left"], lm["jaw_hinge_right"]
        if m.layout is not None:
            hl = np.asarray(m.layout.hinge[0], float)
            hr = np.asarray(m.layout.hinge[1], float)
        axis = hl - hr
        k = axis / np.linalg.norm(axis)
        self.hinge_axis = k
        self.hinge_point = 0.5 * (hl + hr)
        e1 = np.array([1.0, 0.0, 0.0]) - k[0] * k
        e1 /= np.linalg.norm(e1)
        self._hinge_basis = np.stack([e1, k, np.cross(e1, k)])
        self._jaw_idx = np.flatnonzero(m.jaw_weight > 1e-6)
        self._jaw_w = m.jaw_weight[self._jaw_idx]
        # lower-lip weight: how much "lips together" keeps a jaw vertex with the upper lip
        s = self.fu / 0.129
        cl, cr = lm["mouth_corner_left"], lm["mouth_corner_right"]
        wm = 0.5 * np.linalg.norm(cl - cr)
        P = self.rest[self._jaw_idx]
        g = _gauss(P, lm["lower_lip"], (0.03 * s, 1.2 * wm, 0.011 * s))
        on_skin = m.muscle_mask[self._jaw_idx]  # outer skin and inner lips (not teeth, tongue, deep mouth)
        self._lip_keep = np.clip(g * 1.15, 0.0, 1.0) * on_skin

    # ------------------------------------------------------------------ deformation
    def _as_frames(self, params) -> tuple[np.ndarray, bool]:
        p = np.asarray(params, dtype=np.float64)
        single = p.ndim == 1
        p = np.atleast_2d(p)
        if p.ndim != 2 or p.shape[1] != self.n_params:
            raise ShapeError(f"face params: shape {np.shape(params)} is not (P,) or (F, P) with P = {self.n_params}")
        check_finite(p, "face params")
        return np.clip(p, self.lower, self.upper), single

    def deform(self, params, chunk: int = 32, out: np.ndarray | None = None) -> np.ndarray:
        """Vertex positions for parameter vectors.

        Parameters
        ----------
        params : (P,) or (F, P) float
            Parameter vectors (see :attr:`param_names`); values are clipped to their ranges.
        chunk : int
            Frames per internal batch (keeps the working set in cache).
        out : (F, N, 3) float, optional
            Array to write into (avoids allocating the result for long animations).

        Returns
        -------
        (N, 3) or (F, N, 3) float
            Positions, metres, face frame.
        """
        p, single = self._as_frames(params)
        F = len(p)
        if out is None:
            out = np.empty((F, len(self.rest), 3))
        elif out.shape != (F, len(self.rest), 3):
            raise ShapeError(f"out: shape {out.shape} is not {(F, len(self.rest), 3)}")
        for s in range(0, F, chunk):
            self._deform(p[s:s + chunk], out[s:s + chunk])
        return out[0] if single else out

    def _col(self, p: np.ndarray, name: str) -> np.ndarray:
        return p[:, self._index[name]]

    def _deform(self, p: np.ndarray, X: np.ndarray) -> None:
        F = len(p)
        # 1. linear fields: only the vertices some field moves are computed
        coeff = p[:, self._lin_idx] - self.defaults[self._lin_idx]
        X[:] = self.rest
        A = self._active
        disp = (self._fields_active @ coeff.T).T.reshape(F, len(A), 3)
        X[:, A] += disp
        # 2. jaw rotation (Parke operation 3)
        theta = self._col(p, "jaw_rotation")
        keep = self._col(p, "lips_together")
        J = self._jaw_idx
        if len(J):
            ang = theta[:, None] * self._jaw_w[None, :] * (1.0 - keep[:, None] * self._lip_keep[None, :])
            X[:, J] = self._rotate_about_hinge(X[:, J], ang)
        # 3. procedural eyes and lids (operation 1)
        for eye in self.mesh.eyes:
            self._eye(p, X, eye)
        # 4. contacts
        self._clamp_lips(p, X, theta)
        self._clamp_lids(X)

    def _rotate_about_hinge(self, pts: np.ndarray, ang: np.ndarray) -> np.ndarray:
        """Rotate (F, n, 3) points about the hinge axis by (F, n) angles (positive opens the jaw).

        In the hinge frame (e1, k, e3) with e1 x k = e3 the turn is planar:
        ``a' = a cos + c sin``, ``c' = c cos - a sin``.
        """
        B = self._hinge_basis  # rows e1, k, e3
        v = (pts - self.hinge_point) @ B.T
        c = np.cos(ang)
        s = np.sin(ang)
        a = v[..., 0] * c + v[..., 2] * s
        v[..., 2] = v[..., 2] * c - v[..., 0] * s
        v[..., 0] = a
        return v @ B + self.hinge_point

    def _eye(self, p: np.ndarray, X: np.ndarray, eye) -> None:
        side = "left" if eye.side > 0 else "right"
        yaw = self._col(p, f"eye_yaw_{side}")
        pitch = self._col(p, f"eye_pitch_{side}")
        pupil = self._col(p, f"pupil_size_{side}")
        thp = eye.theta_pupil[0] + pupil * (eye.theta_pupil[1] - eye.theta_pupil[0])
        th = eye.ball_a[None, :] + eye.ball_b[None, :] * thp[:, None]
        ph = eye.ball_phi[None, :]
        st = np.sin(th)
        local = eye.radius * np.stack([np.cos(th), st * np.cos(ph), st * np.sin(ph)], -1)
        cy, sy, cp, spch = np.cos(yaw), np.sin(yaw), np.cos(pitch), np.sin(pitch)
        # R = Rz(yaw) @ Ry(-pitch): +x turns toward +y with yaw, toward +z with pitch
        R = np.empty((len(p), 3, 3))
        R[:, 0, 0] = cy * cp
        R[:, 0, 1] = -sy
        R[:, 0, 2] = -cy * spch
        R[:, 1, 0] = sy * cp
        R[:, 1, 1] = cy
        R[:, 1, 2] = -sy * spch
        R[:, 2, 0] = spch
        R[:, 2, 1] = 0.0
        R[:, 2, 2] = cp
        X[:, eye.ball] = eye.centre + np.einsum("fij,fnj->fni", R, local)
        # lids: closure combines opening and blink by max, so a blink never stacks on a closed eye
        opening = self._col(p, f"eyelid_opening_{side}")
        blink = self._col(p, f"blink_{side}")
        raise_l = self._col(p, f"lower_lid_raise_{side}")
        a_u = np.maximum(1.0 - opening, blink)[:, None]
        a_l = raise_l[:, None]
        follow_u = np.where(pitch < 0, 0.8, 0.4)[:, None] * pitch[:, None]
        al_u = eye.lid_alpha["upper"][None, :]
        al_l = eye.lid_alpha["lower"][None, :]
        lo_open = eye.margin_open(al_l, "lower")
        el_l = lo_open + a_l * (eye.margin_closed(al_l) - lo_open) + 0.3 * pitch[:, None] * (1 - a_l)
        # the upper lid closes onto the lower lid's current margin (same azimuths at each station)
        lo_at_u = eye.margin_open(al_u, "lower")
        lo_at_u = lo_at_u + a_l * (eye.margin_closed(al_u) - lo_at_u) + 0.3 * pitch[:, None] * (1 - a_l)
        up_open = eye.margin_open(al_u, "upper") + follow_u * np.clip(1 - a_u, 0, 1)
        el_u = up_open + a_u * (lo_at_u - up_open)
        el_u = np.maximum(el_u, lo_at_u)
        X[:, eye.upper] = lid_positions(eye, "upper", el_u)
        X[:, eye.lower] = lid_positions(eye, "lower", el_l)

    def _clamp_lips(self, p: np.ndarray, X: np.ndarray, theta: np.ndarray) -> None:
        arch = self.mesh.teeth_arch
        if arch is None:
            return
        ay = arch["y"]
        up = np.flatnonzero(self.mesh.lip_upper)
        if len(up):
            pts = X[:, up]
            xf = np.interp(pts[..., 1], ay, arch["upper_front"]) + _LIP_MARGIN
            inside = np.abs(pts[..., 1]) < np.abs(ay).max()
            X[:, up, 0] = np.where(inside, np.maximum(pts[..., 0], xf), pts[..., 0])
        lo = np.flatnonzero(self.mesh.lip_lower)
        if len(lo):
            # into the jaw's frame: undo the full jaw turn and the jaw offsets, clamp, redo
            off = (self._col(p, "jaw_forward")[:, None, None] * np.array([0.004, 0, 0])
                   + self._col(p, "jaw_lateral")[:, None, None] * np.array([0, 0.005, 0])) * (self.fu / 0.129)
            ang = np.broadcast_to(theta[:, None], (len(p), len(lo)))
            q = self._rotate_about_hinge(X[:, lo], -ang) - off
            xf = np.interp(q[..., 1], ay, arch["lower_front"]) + _LIP_MARGIN
            inside = np.abs(q[..., 1]) < np.abs(ay).max()
            moved = inside & (q[..., 0] < xf)
            q[..., 0] = np.where(moved, xf, q[..., 0])
            back = self._rotate_about_hinge(q + off, ang)
            X[:, lo] = np.where(moved[..., None], back, X[:, lo])

    def _clamp_lids(self, X: np.ndarray) -> None:
        for eye in self.mesh.eyes:
            for sl in (eye.upper, eye.lower):
                v = X[:, sl] - eye.centre
                r = np.linalg.norm(v, axis=-1, keepdims=True)
                rmin = eye.radius + _LID_MARGIN
                X[:, sl] = eye.centre + v * np.maximum(1.0, rmin / np.maximum(r, 1e-12))

    # ------------------------------------------------------------------ helpers
    def landmark_positions(self, vertices: np.ndarray, transform: np.ndarray | None = None) -> dict:
        """Landmark name -> position (3,) (or (F, 3)) for deformed vertices, optionally transformed.

        Parameters
        ----------
        vertices : (N, 3) or (F, N, 3) float
            Output of :meth:`deform`.
        transform : (4, 4) float, optional
            Face frame -> world (e.g. the head's ``face_mount`` site transform, scaled by H/1.75).
        """
        v = np.asarray(vertices, float)
        out = {}
        for k, i in self.mesh.landmarks.items():
            q = v[..., i, :]
            if transform is not None:
                T = np.asarray(transform, float)
                q = q @ T[:3, :3].T + T[:3, 3]
            out[k] = q
        return out


def _muscle_region(name: str) -> str:
    if name.startswith(("frontalis", "secondary_frontalis", "corrugator", "depressor_supercilii")):
        return "brow"
    if name.startswith("orbicularis_oculi"):
        return "eyes"
    return "mouth"


@lru_cache(maxsize=4)
def default_model(resolution: float = 1.0) -> FaceModel:
    """The default face model (cached per resolution)."""
    from .mesh import build_face
    return FaceModel(build_face(resolution=resolution))
