"""Passive joint properties of the relaxed body (the ragdoll): literature moment curves, joint-group
limits and light damping, as MuJoCo tendons switched on for the passive mode only.

``data/passive_joints.yaml`` holds the curves and their sources: Riener & Edrich (1999)'s
double-exponential passive moments at the hip, knee and ankle, and Anderson (1999)'s exponential
limit moments (with Falisse et al. 2019's values) for hip ab/adduction and rotation and for the
trunk's extension, bending and rotation over the five vertebrae; one damping for every joint
(0.1 N m s/rad, Falisse et al. 2019).

How they enter MuJoCo (no Python per step, so MuJoCo's C ``rollout`` still runs the ragdoll).
Each curve acts on a fixed tendon ``L = sum_j c_j q_j`` (our DOF signs, radians; the hip's is the
femur on the pelvis, ``thigh.flexion - hip.flexion``). The nonlinear curve ``M(L)`` is replaced
by its piecewise-linear interpolant through knots every ``knot_step_deg`` from its zero ``L_0``
to both ends of its range: a sum of one-sided dead-band springs (MuJoCo tendon ``stiffness`` with
``springlength="-inf u_i"`` above ``L_0``, ``"l_i inf"`` below), each the change of slope at its
knot (:func:`fit_springs`). So the simulated moment equals the published curve at every knot and
interpolates it between (the slope capped at ``max_stiffness_Nm_per_rad`` for the explicit
integrator; the group limits hold the range's ends). Generalised force on DOF ``j``: ``c_j M``.

The MJCF (:func:`dynamics.mjcf.mjcf_text`) carries these tendons with zero stiffness and the
group limits (:mod:`dynamics.groups`) with ``limited="false"``; :func:`passive_body` sets the
stiffnesses, switches the limits on, and sets the joint damping for the run, restoring the
tracking model after.
"""

from __future__ import annotations

import functools
from contextlib import contextmanager
from typing import NamedTuple
from xml.sax.saxutils import quoteattr

import mujoco
import numpy as np
from scipy.optimize import brentq

from kinematics.data import data_path, load_yaml
from kinematics.errors import DataFileError

from .groups import group_tendons

__all__ = ["SpringTendon", "load_passive", "curve_moment", "fit_springs", "spring_tendons", "spring_xml",
           "passive_body", "SPRING_PREFIX"]

#: The tendon name prefix of the passive springs in the MJCF.
SPRING_PREFIX = "passive:"
_BIG = 1e3  # an open dead-band end, rad (beyond any reachable combination of joint angles)
#: Springs softer than this (N m / rad) are left out (the hip's rotation curve is flat in range).
MIN_STIFFNESS = 0.01


class SpringTendon(NamedTuple):
    """One one-sided dead-band spring: its tendon name, DOF terms ``[(dof, c)]``, stiffness
    (N m / rad) and ``springlength`` (lo, hi) in radians."""

    name: str
    terms: tuple
    stiffness: float
    springlength: tuple


@functools.lru_cache(maxsize=4)
def _load(path: str) -> dict:
    raw = load_yaml(path)
    where = str(path)
    if not isinstance(raw, dict) or not isinstance(raw.get("curves"), dict):
        raise DataFileError(f"{where}: expected a mapping with 'curves'")
    for key in ("damping_Nms_per_rad", "knot_step_deg", "max_stiffness_Nm_per_rad"):
        v = raw.get(key)
        if not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0 or (key != "damping_Nms_per_rad" and v == 0):
            raise DataFileError(f"{where}: {key}: {v!r} must be a positive number")
    for name, c in raw["curves"].items():
        if c.get("model") not in ("riener_edrich", "anderson"):
            raise DataFileError(f"{where}: curves.{name}.model: {c.get('model')!r} is not one of "
                                "'riener_edrich', 'anderson'")
        lo, hi = c.get("range_deg", (None, None))
        if not (isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and lo < hi):
            raise DataFileError(f"{where}: curves.{name}.range_deg: {c.get('range_deg')!r} must be [lower, upper]")
    return raw


def load_passive(path=None) -> dict:
    """The passive-joint table (default ``data/passive_joints.yaml``), checked.

    Raises
    ------
    DataFileError
        A missing key, an unknown curve model or a bad range, naming the file and field.
    """
    return _load(str(data_path("passive_joints.yaml") if path is None else path))


def curve_moment(curve: dict, x) -> np.ndarray:
    """A curve's passive moment at tendon angles ``x``.

    Parameters
    ----------
    curve : dict
        One entry of the table's ``curves``.
    x : array_like
        Tendon angle(s), radians.

    Returns
    -------
    ndarray
        Moment along the tendon angle, N m (positive: toward larger ``x``).
    """
    x = np.asarray(x, dtype=float)
    if curve["model"] == "anderson":
        k1, k2, k3, k4 = curve["k"]
        t1, t2 = curve["theta"]
        return k1 * np.exp(k2 * (x - t2)) + k3 * np.exp(k4 * (x - t1))
    deg = np.degrees(x)
    var = curve["variable"]
    adj = curve.get("adjacent", {})
    out = np.full(deg.shape, float(curve["constant"]))
    for sign, a, coefs in curve["terms"]:
        arg = a + sum(float(b) * (deg if v == var else float(adj[v])) for v, b in coefs.items())
        out = out + sign * np.exp(arg)
    return out


def fit_springs(curve: dict, knot_step_deg: float, max_stiffness: float) -> tuple[float, list]:
    """The one-sided springs whose sum interpolates the curve at its knots.

    Returns
    -------
    zero : float
        The curve's zero ``L_0`` in its range, rad.
    springs : list of (stiffness, (lo, hi))
        N m / rad and the dead band, rad.

    Raises
    ------
    DataFileError
        The curve has no zero in its range (it would push the joint out of it).
    """
    lo, hi = np.radians(curve["range_deg"])
    f = functools.partial(curve_moment, curve)
    if np.sign(f(lo)) == np.sign(f(hi)):
        raise DataFileError(f"passive curve over {curve['angle']!r}: no zero in its range {curve['range_deg']}")
    x0 = brentq(lambda x: float(f(x)), lo, hi, xtol=1e-12)
    step = np.radians(knot_step_deg)
    springs = []
    for end, side in ((hi, 1.0), (lo, -1.0)):
        dist = abs(end - x0)
        offs = np.arange(0.0, dist - 1e-9, step)  # every step from the zero, then the range's end
        knots = x0 + side * np.append(offs, dist)
        m = f(knots)
        m[0] = 0.0
        slope = -np.diff(m) / np.diff(knots)  # stiffness of each segment (restoring: positive)
        slope = np.clip(slope, -max_stiffness, max_stiffness)
        dk = np.diff(np.concatenate([[0.0], slope]))
        for k, u in zip(dk, knots[:-1]):
            if abs(k) < MIN_STIFFNESS:  # a tendon costs every step; this one would add < 0.01 N m
                continue
            band = (-_BIG, float(u)) if side > 0 else (float(u), _BIG)
            springs.append((float(k), band))
    return float(x0), springs


def spring_tendons(skeleton, path=None) -> list[SpringTendon]:
    """Every passive spring the skeleton's DOFs carry (curves on missing DOFs are left out)."""
    tab = load_passive(path)
    out = []
    for name, c in tab["curves"].items():
        terms = tuple((str(d), float(k)) for d, k in c["angle"])
        if not all(d in skeleton.dofs for d, _ in terms):
            continue
        _, springs = fit_springs(c, tab["knot_step_deg"], tab["max_stiffness_Nm_per_rad"])
        for i, (k, band) in enumerate(springs):
            out.append(SpringTendon(f"{SPRING_PREFIX}{name}:{i}", terms, k, band))
    return out


def spring_xml(skeleton, fmt) -> list[str]:
    """The ``<fixed>`` tendons of the passive springs, zero stiffness (:func:`passive_body` sets it)."""
    out = []
    for s in spring_tendons(skeleton):
        joints = "".join(f'<joint joint={quoteattr(d)} coef="{fmt(c)}"/>' for d, c in s.terms)
        out.append(f'<fixed name={quoteattr(s.name)} stiffness="0" springlength="{fmt(s.springlength)}">'
                   f'{joints}</fixed>')
    return out


def _tendon_ids(model, names) -> np.ndarray:
    ids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_TENDON, n) for n in names]
    return np.array([i for i in ids if i >= 0], dtype=int)


@contextmanager
def passive_body(fm, solref=None, solimp=None):
    """The relaxed body for one run: literature springs, group limits on, light damping.

    Parameters
    ----------
    fm : FigureModel
    solref, solimp : array_like, optional
        The group limits' soft-constraint parameters (default: the model's tendon limit ones).

    Restores the model's stiffness, limits, damping and tendon solver parameters after.
    """
    m = fm.model
    tab = load_passive()
    springs = spring_tendons(fm.skeleton)
    sid = _tendon_ids(m, [s.name for s in springs])
    gid = _tendon_ids(m, [n for n, _ in group_tendons(fm.skeleton)])
    old = (m.tendon_stiffness.copy(), m.tendon_limited.copy(), m.dof_damping.copy(),
           m.tendon_solref_lim.copy(), m.tendon_solimp_lim.copy())
    try:
        if len(sid) == len(springs):  # a model built without the tendons gets none
            m.tendon_stiffness[sid] = [s.stiffness for s in springs]
        m.tendon_limited[gid] = 1
        if solref is not None:
            m.tendon_solref_lim[gid] = solref
        if solimp is not None:
            m.tendon_solimp_lim[gid] = solimp
        hinge = np.ones(m.nv, bool)
        if fm.free_root:
            hinge[fm.pose_map.free_vadr:fm.pose_map.free_vadr + 6] = False
        m.dof_damping[hinge] = tab["damping_Nms_per_rad"]
        yield
    finally:
        (m.tendon_stiffness[:], m.tendon_limited[:], m.dof_damping[:], m.tendon_solref_lim[:],
         m.tendon_solimp_lim[:]) = old
