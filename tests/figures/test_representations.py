"""One name for one thing: ``surface`` everywhere, ``skin`` accepted as its other name."""

import numpy as np
import pytest

from figures import human
from figures.export import figure_mesh
from figures.representations import REPRESENTATIONS, representation
from kinematics.errors import UnknownNameError


def test_names_and_alias():
    assert REPRESENTATIONS == ("stick", "volume", "surface")
    assert [representation(n) for n in ("stick", "volume", "surface", "skin")] == \
        ["stick", "volume", "surface", "surface"]
    with pytest.raises(UnknownNameError, match="did you mean 'surface'"):
        representation("surfce", where="--representation")


def test_export_api_takes_surface_and_skin():
    fig = human.build()
    a = figure_mesh(fig, representation="surface", target_vertices=3000)
    b = figure_mesh(fig, representation="skin", target_vertices=3000)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(figure_mesh(fig, target_vertices=3000).vertices, a.vertices)
