"""ik.solve refuses, by name, every option the chosen method does not use (issue 21).

The issue's case: ``restarts``, ``seed``, ``damping``, ``collision`` and ``start`` were ignored by
``ccd``, ``fabrik`` and ``two_bone`` (CCD accepted ``collision="not a collision model"``). Here
every method is tried with every option some other method takes, so a new option or method is
covered without editing the test.
"""

import inspect

import pytest

from kinematics import ik
from kinematics.errors import SolverError
from kinematics.ik.solvers import METHOD_OPTIONS, METHODS

from .test_ik_solvers import planar

ALL_OPTIONS = frozenset().union(*METHOD_OPTIONS.values())
#: a value of the right kind for each option (the refusal comes before any use of the value)
VALUE = {"dofs": ["a.r"], "max_iterations": 10, "restarts": 1, "seed": 1, "damping": 1e-3,
         "collision": "not a collision model", "start": "pose", "tolerance": 1e-4, "mu": 0.5,
         "cone": 0.5, "cones": {"b": 0.5}, "base": "a", "root": "a", "mid": "b", "pole": (0, 1, 0),
         "swivel": 0.1, "softness": 0.0}
CASES = [(m, o) for m in METHODS for o in sorted(ALL_OPTIONS - METHOD_OPTIONS[m])]


def test_every_named_option_of_solve_is_owned_by_some_method():
    named = set(inspect.signature(ik.solve).parameters) - {"skeleton", "tasks", "pose", "method", "options"}
    assert named <= ALL_OPTIONS, named - ALL_OPTIONS
    assert ALL_OPTIONS <= set(VALUE), ALL_OPTIONS - set(VALUE)


def test_the_issues_cases_are_among_them():
    for m in ("ccd", "fabrik", "two_bone"):
        for o in ("restarts", "seed", "damping", "collision", "start"):
            assert (m, o) in CASES


@pytest.mark.parametrize("method, option", CASES)
def test_an_option_the_method_does_not_use_is_refused_by_name(method, option):
    with pytest.raises(SolverError, match=rf"method {method!r} got option\(s\) it does not use: .*\b{option}\b.*it takes"):
        ik.solve(planar(), ik.Position([0.3, 0.2, 0], joint="tip"), method=method, **{option: VALUE[option]})


def test_an_unknown_option_is_refused_as_unknown():
    with pytest.raises(SolverError, match="unknown option.*restart\\b"):
        ik.solve(planar(), ik.Position([0.3, 0.2, 0], joint="tip"), method="ccd", restart=3)
