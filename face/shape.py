"""The head's outer surface as a smooth implicit function, shaped by the conformation.

The skin is the zero level of ``G(p)`` (negative inside): a smooth union of ellipsoids, capsules
and a neck cylinder (cranium, mandible, cheek bones, brow ridge, nose, lips, chin, ears) with the
eye sockets carved out. Each conformation parameter moves, scales or blends these primitives, so
a conformation change moves vertices but never changes the topology (:mod:`face.mesh` samples
``G`` along a fixed set of rays).

Distances are approximate (scaled ellipsoid distances), which is all a smooth union needs.
Units are metres in the face frame: +X forward, +Y the face's left, +Z up, chin near z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["HeadLayout", "head_layout", "head_sdf", "lip_ellipsoids", "ellipsoid_sdf"]


@dataclass(frozen=True)
class HeadLayout:
    """Key positions of a conformed head (metres, face frame); derived from the conformation."""

    z_mouth: float          # mouth line (lip contact) height
    mouth_half_width: float  # mouth corner |y|
    z_eye: tuple[float, float]  # eye centre heights (left, right)
    eye_y: float            # |y| of the eye centres
    eye_x: float            # x of the eye centres
    eye_radius: float
    z_brow: float
    z_nose_tip: float
    z_subnasale: float
    hinge: tuple[tuple[float, float, float], tuple[float, float, float]]  # jaw hinges (left, right)
    conf: dict


def head_layout(conf: dict) -> HeadLayout:
    """Key heights and positions for a conformation (see ``data/face/conformation.yaml``)."""
    c2m = conf["chin_to_mouth"]
    c2e = conf["chin_to_eye"]
    z_eye0 = 0.1155 * c2e
    zl = z_eye0 + 0.004 * conf["eye_height_left"]
    zr = z_eye0 + 0.004 * conf["eye_height_right"]
    jw = conf["jaw_width"]
    return HeadLayout(
        z_mouth=0.046 * c2m,
        mouth_half_width=0.025 * conf["lip_width"],
        z_eye=(zl, zr),
        # eye centres 58 mm apart and eyeballs 25 mm across: the lid openings are then about one
        # eye width apart (Parke's proportion) instead of close to two; set 1 mm back so the
        # cornea sits inside the lids instead of bulging out of the profile
        eye_y=0.029 * conf["eye_separation"],
        eye_x=0.080,
        eye_radius=0.0125 * conf["eyeball_size"],
        z_brow=z_eye0 + 0.019,
        z_nose_tip=0.046 * c2m + 0.5 * (z_eye0 - 0.046 * c2m) - 0.003,
        z_subnasale=0.046 * c2m + 0.019,
        hinge=((0.006, 0.056 * jw, 0.086 * c2e), (0.006, -0.056 * jw, 0.086 * c2e)),
        conf=conf,
    )


def lip_ellipsoids(lay: HeadLayout):
    """The upper and lower lips' ellipsoids ``((centre, semi_axes), (centre, semi_axes))``, metres.

    Flat ellipsoids set into the muzzle (the corners would otherwise stand out like sausages);
    the skin's shape and the mesh's vermilion colouring both use them.
    """
    zm = lay.z_mouth
    lw = lay.mouth_half_width / 0.025
    lt = lay.conf["lip_thickness"]
    upper = ((0.0945 - 0.004 * (1 - lt), 0.0, zm + 0.0052), (0.0075 * lt, 0.0250 * lw, 0.0052 * lt))
    lower = ((0.0925 - 0.004 * (1 - lt), 0.0, zm - 0.0060), (0.0075 * lt, 0.0220 * lw, 0.0060 * lt))
    return upper, lower


def ellipsoid_sdf(p, c, r):
    """Approximate signed distance to an ellipsoid (centre c, semi-axes r)."""
    q0 = (p[..., 0] - c[0]) / r[0]
    q1 = (p[..., 1] - c[1]) / r[1]
    q2 = (p[..., 2] - c[2]) / r[2]
    return (np.sqrt(q0 * q0 + q1 * q1 + q2 * q2) - 1.0) * min(r)


def _capsule(p, a, b, ra, rb, yscale=1.0):
    """Signed distance to a capsule from a (radius ra) to b (radius rb), squashed in y by yscale."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    pp = p.copy()
    pp[..., 1] = pp[..., 1] / yscale
    ab = b - a
    t = np.clip(np.einsum("...i,i->...", pp - a, ab) / ab.dot(ab), 0.0, 1.0)
    closest = a + t[..., None] * ab
    d = pp - closest
    return np.sqrt(np.einsum("...i,...i->...", d, d)) - (ra + (rb - ra) * t)


def _smin(a, b, k):
    """Smooth minimum (union) with blend width k (metres)."""
    h = np.clip(0.5 + 0.5 * (b - a) / k, 0.0, 1.0)
    return b + (a - b) * h - k * h * (1.0 - h)


def _smax(a, b, k):
    """Smooth maximum (subtraction when b is a negated distance)."""
    return -_smin(-a, -b, k)


def head_sdf(p: np.ndarray, lay: HeadLayout) -> np.ndarray:
    """Implicit head surface: negative inside, zero on the skin.

    Parameters
    ----------
    p : (..., 3) float
        Points in the face frame, metres.
    lay : HeadLayout
        Layout from :func:`head_layout`.

    Returns
    -------
    (...,) float
        Approximate signed distance, metres.
    """
    c = lay.conf
    fs = c["face_scale"]
    zm = lay.z_mouth
    ze = 0.5 * (lay.z_eye[0] + lay.z_eye[1])
    p = np.asarray(p, float)
    y = p[..., 1]
    side = y >= 0.0  # the face's left

    def per_side(left, right):
        return np.where(side, left, right)

    # cranium: forehead height and the head's aspect ratio scale its vertical semi-axis
    rz = 0.0925 * c["head_aspect"] * (0.5 + 0.5 * c["forehead_scale"])
    slope = c["forehead_slope"]
    q = p.copy()
    # sloping forehead: shear the upper front backward (interpolation between two extreme shapes)
    q[..., 0] = q[..., 0] + slope * 0.02 * np.clip((q[..., 2] - 0.14) / 0.08, 0.0, 1.0)
    d = ellipsoid_sdf(q, (-0.006, 0.0, 0.2275 - rz), (0.099, 0.076 * c["head_width"], rz))
    # maxilla / mid-face mass
    d = _smin(d, ellipsoid_sdf(p, (0.038, 0.0, 0.083), (0.060, 0.064 * fs, 0.058)), 0.012)
    # mandible: an ellipsoid that narrows toward the chin (a V in top view gives the jaw line)
    jw = c["jaw_width"]
    qj = p.copy()
    # (a gentle taper: a steeper one gives a gaunt V-shaped lower face)
    taper = np.clip(1.0 - 0.34 * (p[..., 0] - 0.0) / 0.09, 0.62, 1.15)
    qj[..., 1] = qj[..., 1] / taper
    d = _smin(d, ellipsoid_sdf(qj, (0.028, 0.0, 0.038 * (zm / 0.046)), (0.064, 0.058 * jw, 0.045 * (zm / 0.046))), 0.010)
    # chin
    chin = c["chin_shape"]
    d = _smin(d, ellipsoid_sdf(p, (0.076 + 0.006 * chin, 0.0, 0.013), (0.019, 0.021 * fs, 0.016)), 0.008)
    # muzzle (the rounded area around the mouth) and the lips
    lw = lay.mouth_half_width / 0.025
    d = _smin(d, ellipsoid_sdf(p, (0.072, 0.0, zm + 0.003), (0.028, 0.034 * lw, 0.026)), 0.010)
    (upper_c, upper_r), (lower_c, lower_r) = lip_ellipsoids(lay)
    d = _smin(d, ellipsoid_sdf(p, upper_c, upper_r), 0.005)
    d = _smin(d, ellipsoid_sdf(p, lower_c, lower_r), 0.005)
    # cheek bones (per side) and the hollow under them
    cb = per_side(c["cheekbone_left"], c["cheekbone_right"])
    qc = p.copy()
    qc[..., 1] = np.abs(qc[..., 1])
    # (centred inside the face outline so the cheek bones shape the front, not lumps on the sides)
    d_cheek = ellipsoid_sdf(qc, (0.050 + 0.010 * cb, 0.045 * fs, ze - 0.020), (0.030, 0.021, 0.018))
    d = _smin(d, d_cheek, 0.012)
    ch = per_side(c["cheek_hollow_left"], c["cheek_hollow_right"])
    hollow = ellipsoid_sdf(qc, (0.064, 0.066, zm + 0.006), (0.020, 0.016, 0.018))
    d = _smax(d, -hollow - 0.004 * (1.0 - ch) - 0.002, 0.012)
    # brow ridge and glabella
    d = _smin(d, ellipsoid_sdf(qc, (0.086, 0.029 * c["eyebrow_separation"], lay.z_brow), (0.018, 0.027, 0.010)), 0.008)
    d = _smin(d, ellipsoid_sdf(p, (0.094, 0.0, lay.z_brow - 0.003), (0.011, 0.016, 0.014)), 0.006)
    # nose: bridge capsule from the nasion to the tip, tip ball, wings
    nl = c["nose_length"]
    tip = np.array([0.100 + 0.019 * nl, 0.0, lay.z_nose_tip])
    nasion = np.array([0.097, 0.0, ze + 0.006])
    d = _smin(d, _capsule(p, nasion, tip, 0.0045, 0.008, yscale=c["bridge_width"]), 0.005)
    d = _smin(d, ellipsoid_sdf(p, tip - np.array([0.002, 0.0, 0.001]), (0.0095, 0.0105, 0.0095)), 0.004)
    nw = c["nostril_width"]
    d = _smin(d, ellipsoid_sdf(qc, (0.099 + 0.004 * (nl - 1), 0.0135 * nw, lay.z_subnasale + 0.0045), (0.0085, 0.0065, 0.0065)), 0.004)
    # ears
    # (their centre just inside the side of the cranium, so they stand out by about a centimetre)
    d = _smin(d, ellipsoid_sdf(qc, (-0.012, 0.075 * c["head_width"], ze - 0.006), (0.014, 0.009, 0.029)), 0.004)
    # eye sockets: carve so the skin passes behind the cornea inside the eye opening
    for s, z_e in ((1.0, lay.z_eye[0]), (-1.0, lay.z_eye[1])):
        cs = (lay.eye_x + 0.011, s * lay.eye_y, z_e)
        d = _smax(d, -ellipsoid_sdf(p, cs, (0.0115, 0.0190, 0.0105)), 0.0035)
    # neck: a vertical cylinder under the head, cut flat at the bottom
    rn = 0.052 * c["neck_width"]
    dn = np.sqrt((p[..., 0] + 0.012) ** 2 + (p[..., 1] / 1.08) ** 2) - rn
    # cut 5 cm under the chin: the body's own neck (skin or capsule) carries on below, and a
    # longer face neck, turning with the head, sticks out behind the body's neck when it nods
    dn = np.maximum(dn, -(p[..., 2] + 0.05))
    dn = np.maximum(dn, p[..., 2] - 0.15)
    d = _smin(d, dn, 0.018)
    return d
