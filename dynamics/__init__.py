"""The MuJoCo mode: figure -> MJCF, passive / tracking / inverse dynamics, comparison metrics.

The only package that imports ``mujoco``. Its names are loaded on first use (PEP 562), so that
``import dynamics.names`` (the valid root modes and controllers, wanted by the command line and
the scene schema) does not load MuJoCo.

>>> from figures.human import build
>>> from dynamics import build_model, passive
>>> fm = build_model(build())
>>> result = passive(fm, duration=0.1, drop_height=0.2)
>>> result.poses.shape[1] == len(fm.dofs)
True
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import TYPE_CHECKING

from .names import CONTROLLERS, ROOT_MODES

if TYPE_CHECKING:  # what __getattr__ loads; the import-cycle test reads these edges too
    from .compare import Comparison, compare
    from .demo import wave_clip
    from .inverse import InverseResult, inverse_dynamics, strength_limits
    from .model import FigureModel, build_model
    from .reference import sample_reference
    from .results import SimulationResult
    from .servo import StabilityReport, stability_bound
    from .simulate import Push, passive, replay, track

#: Public name -> the submodule that defines it (imported when the name is first asked for).
_LAZY = {
    "Comparison": "compare", "wave_clip": "demo",  # compare: the _Package property below
    "InverseResult": "inverse", "inverse_dynamics": "inverse", "strength_limits": "inverse",
    "FigureModel": "model", "build_model": "model", "sample_reference": "reference",
    "SimulationResult": "results", "StabilityReport": "servo", "stability_bound": "servo",
    "Push": "simulate", "passive": "simulate", "replay": "simulate", "track": "simulate",
}

__all__ = [
    "FigureModel", "StabilityReport", "build_model", "stability_bound",
    "Push", "passive", "track", "replay",
    "InverseResult", "inverse_dynamics", "strength_limits",
    "SimulationResult", "sample_reference",
    "Comparison", "compare", "wave_clip",
    "ROOT_MODES", "CONTROLLERS",
]


def __getattr__(name: str):
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'dynamics' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value  # later look-ups skip __getattr__
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY) | {"compare"})


class _Package(types.ModuleType):
    """``compare`` is both a submodule and the function it defines. When anything imports the
    submodule, the import system binds it on the package, which would hide the function from a
    later ``from dynamics import compare``; this property keeps ``dynamics.compare`` the function,
    as the eager ``from .compare import compare`` did."""

    @property
    def compare(self):
        from .compare import compare

        return compare

    @compare.setter
    def compare(self, value):
        pass  # the import system binding the submodule: the package's name stays the function


sys.modules[__name__].__class__ = _Package
