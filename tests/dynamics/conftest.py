"""Shared fixtures for the dynamics tests: one human figure and its MuJoCo model per session."""

import pytest

from dynamics.demo import wave_clip
from dynamics.model import build_model
from figures.human import build


@pytest.fixture(scope="session")
def figure():
    return build()


@pytest.fixture(scope="session")
def fm(figure):
    """A shared model; tests that change gains or flags build their own."""
    return build_model(figure)


@pytest.fixture(scope="session")
def fm_pd(figure):
    """The PD servos' model: ellipsoid feet, no soles (see dynamics.simulate.track)."""
    return build_model(figure, soles=False)


@pytest.fixture(scope="session")
def clip(figure):
    return wave_clip(figure, duration=2.0)
