"""Waters' linear and sphincter muscles: the formula's properties, checked directly."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from face.muscles import LinearMuscle, SphincterMuscle, muscle_displacements
from kinematics.errors import LimitError

V1 = np.array([0.0, 0.0, 0.0])
V2 = np.array([0.05, 0.0, 0.0])


def muscle(**kw):
    args = dict(name="m", bone=V1, insertion=V2, omega=np.radians(40), rs=0.05, rf=0.08, k=0.01)
    args.update(kw)
    return LinearMuscle(**args)


def cloud(n=2000, seed=0):
    return np.random.default_rng(seed).uniform([-0.1, -0.1, -0.1], [0.12, 0.1, 0.1], size=(n, 3))


def test_zero_contraction_moves_nothing():
    p = cloud()
    d = muscle_displacements([muscle()], [0.0], p)
    assert np.array_equal(d, np.zeros_like(p))


def test_nothing_moves_outside_zone_or_beyond_rf():
    m = muscle()
    p = cloud(5000)
    d = m.field(p)
    v = p - V1
    dist = np.linalg.norm(v, axis=1)
    mu = np.arccos(np.clip(v[:, 0] / dist, -1, 1))
    outside = (mu >= m.omega) | (dist >= m.rf)
    assert np.all(d[outside] == 0.0)
    assert np.any(np.linalg.norm(d[~outside], axis=1) > 0)


def test_matches_waters_formula_at_a_point():
    m = muscle()
    p = np.array([[0.06, 0.02, 0.0]])
    D = np.linalg.norm(p[0])
    mu = np.arctan2(0.02, 0.06)
    A = np.cos(mu / m.omega * np.pi / 2)
    R = np.cos((D - m.rs) / (m.rf - m.rs) * np.pi / 2)
    expect = A * R * m.k * (V1 - p[0]) / D
    np.testing.assert_allclose(m.field(p)[0], expect, rtol=1e-12)


def test_continuous_at_zone_edge_and_radial_edges():
    m = muscle()
    D = 0.06
    for eps in (1e-4, 1e-6):
        inside = np.array([[D * np.cos(m.omega - eps), D * np.sin(m.omega - eps), 0.0]])
        assert np.linalg.norm(m.field(inside)) < 1e-2 * m.k * (eps / 1e-4 + 1e-3)
    # continuous through Rs and towards Rf
    a = m.field(np.array([[m.rs - 1e-7, 0, 0]]))
    b = m.field(np.array([[m.rs + 1e-7, 0, 0]]))
    np.testing.assert_allclose(a, b, atol=1e-8)
    c = m.field(np.array([[m.rf - 1e-7, 0, 0]]))
    assert np.linalg.norm(c) < 1e-7


@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0),
       st.tuples(st.floats(-0.08, 0.12), st.floats(-0.08, 0.08), st.floats(-0.08, 0.08)))
def test_displacement_toward_attachment_and_monotone(c1, c2, pt):
    m = muscle()
    p = np.array([pt])
    d = m.field(p)[0]
    if np.linalg.norm(d) > 0:
        to_bone = V1 - p[0]
        cosang = d @ to_bone / (np.linalg.norm(d) * np.linalg.norm(to_bone))
        assert cosang > 1 - 1e-9  # exactly toward the attachment
    lo, hi = sorted((c1, c2))
    assert np.linalg.norm(lo * d) <= np.linalg.norm(hi * d) + 1e-15


def test_order_independent_and_repeatable():
    rng = np.random.default_rng(3)
    ms = [muscle(name=f"m{i}", bone=rng.normal(0, 0.02, 3), insertion=rng.normal(0, 0.02, 3) + [0.05, 0, 0])
          for i in range(6)]
    p = cloud(500)
    c = rng.uniform(0, 1, 6)
    a = muscle_displacements(ms, c, p)
    order = rng.permutation(6)
    b = muscle_displacements([ms[i] for i in order], c[order], p)
    np.testing.assert_allclose(a, b, atol=1e-15)
    assert np.array_equal(a, muscle_displacements(ms, c, p))


def test_bad_muscle_parameters():
    with pytest.raises(LimitError, match="rs"):
        muscle(rs=0.1, rf=0.05)
    with pytest.raises(LimitError, match="omega"):
        muscle(omega=4.0)


def sphincter(**kw):
    args = dict(name="oo", centre=np.zeros(3), lateral=np.array([0, 1.0, 0]), vertical=np.array([0, 0, 1.0]),
                lx=0.03, ly=0.02, k=0.4, protrusion=0.005, depth=0.02)
    args.update(kw)
    return SphincterMuscle(**args)


def test_sphincter_centre_stays_in_plane_and_outside_ellipse_still():
    s = sphincter(protrusion=0.0)
    d = s.field(np.zeros((1, 3)))
    assert np.array_equal(d, np.zeros((1, 3)))
    p = cloud(5000)
    d = s.field(p)
    e = (p[:, 1] / s.lx) ** 2 + (p[:, 2] / s.ly) ** 2
    assert np.all(d[e >= 1.0] == 0.0)
    assert np.all(d[np.abs(p[:, 0]) > s.depth] == 0.0)
    moved = np.linalg.norm(d, axis=1) > 0
    assert moved.any()
    # pulls toward the centre: in-plane displacement opposes the in-plane offset
    assert np.all(np.einsum("ij,ij->i", d[moved][:, 1:], p[moved][:, 1:]) < 0)


def test_sphincter_mirror_symmetric_and_protrudes_most_at_centre():
    s = sphincter()
    p = cloud(1000)
    q = p * [1, -1, 1]
    np.testing.assert_allclose(s.field(q), s.field(p) * [1, -1, 1], atol=1e-15)
    assert s.field(np.zeros((1, 3)))[0, 0] == pytest.approx(s.protrusion)
    assert s.field(np.array([[0.0, 0.015, 0.0]]))[0, 0] < s.protrusion
