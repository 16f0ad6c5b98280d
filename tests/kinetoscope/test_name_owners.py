"""Lists of valid names come from the code that owns them (issue 21), not copies that drift.

``test_scene_schema.py::test_name_lists_come_from_their_owners`` covers builds, representations
and extrapolations in the schema; these are the other lists the application offers.

The tracking root modes, controllers and simulation modes belong to ``dynamics``
(``dynamics.simulate.track`` checks them); ``dynamics.names`` holds them without importing
MuJoCo, so that the scene schema, ``kinetoscope.physics`` and the CLI take them from there and the
CLI still starts without MuJoCo.
"""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from dynamics import names
from figures.anthropometry import BUILDS
from kinematics import curves, ik
from kinematics.easing import EASINGS
from kinetoscope import camera_presets, cli, scene_ik, scene_schema, schema_fields
from kinetoscope.scene_schema import SCENE_SCHEMA
from kinetoscope.sweep import reach as sweep_reach

ROOT = Path(__file__).resolve().parents[2]


def test_the_sweeps_builds_are_the_figures():
    assert sweep_reach.BUILDS is BUILDS


def test_camera_presets_are_the_presets_module_s():
    assert scene_schema.CAMERA_PRESETS is camera_presets.PRESETS


def test_key_interpolations_are_the_curves_own_minus_the_easings():
    assert set(schema_fields.INTERPOLATIONS) <= set(curves.INTERPOLATIONS)
    assert set(schema_fields.INTERPOLATIONS) | set(EASINGS) == set(curves.INTERPOLATIONS) | set(EASINGS)
    assert set(curves.CUBIC_INTERPOLATIONS) <= set(schema_fields.INTERPOLATIONS)


def test_ik_methods_are_the_solvers():
    assert scene_ik.methods() == tuple(ik.METHODS)


def test_the_cli_and_the_names_module_do_not_load_mujoco():
    code = ("import sys, kinetoscope.cli, dynamics.names; kinetoscope.cli.build_parser(); "
            "import kinetoscope.scene_schema; print('mujoco' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         timeout=120, check=True).stdout.strip()
    assert out == "False", out


def _choices(parser, command, option):
    sub = next(a for a in parser._actions if a.dest == "command" or getattr(a, "choices", None)
               and command in (a.choices or {}))
    p = sub.choices[command]
    return next(tuple(a.choices) for a in p._actions if option in a.option_strings)


@pytest.mark.parametrize("command", ["simulate", "compare"])
def test_cli_choices_are_the_owners(command):
    parser = cli.build_parser()
    assert _choices(parser, command, "--root") == names.ROOT_MODES
    assert _choices(parser, command, "--controller") == names.CONTROLLERS
    if command == "simulate":
        assert _choices(parser, command, "--mode") == names.SIMULATION_MODES


def test_scene_schema_and_physics_choices_are_the_owners():
    dyn = SCENE_SCHEMA.fields["dynamics"].fields
    assert tuple(dyn["root"].choices) == names.ROOT_MODES
    assert tuple(dyn["controller"].choices) == names.CONTROLLERS
    assert tuple(dyn["mode"].choices) == ("off", *names.SIMULATION_MODES, "compare")
    assert dyn["root"].default in names.ROOT_MODES and dyn["controller"].default in names.CONTROLLERS
    from kinetoscope import physics
    assert physics.ROOT_MODES is names.ROOT_MODES and physics.CONTROLLERS is names.CONTROLLERS


def test_track_refuses_what_the_names_module_does_not_list():
    import numpy as np

    from dynamics import simulate
    from kinematics.errors import UnknownNameError

    ref = np.zeros((2, 3))  # the names are checked before the model is looked at
    with pytest.raises(UnknownNameError, match=r"root mode.*fixed.*free, assisted"):
        simulate.track(None, ref, fps=30, root="fixed")
    with pytest.raises(UnknownNameError, match=r"controller.*mpc.*wbc, pd"):
        simulate.track(None, ref, fps=30, controller="mpc")


def test_no_copies_of_the_names_in_the_schema_the_cli_or_physics():
    """No tuple literal equal to an owner's list of names in these modules."""
    owned = {names.ROOT_MODES, names.CONTROLLERS, names.SIMULATION_MODES}
    for rel in ("kinetoscope/scene_schema.py", "kinetoscope/cli.py", "kinetoscope/physics.py",
                "kinetoscope/scene_ik.py", "dynamics/simulate.py"):
        tree = ast.parse((ROOT / rel).read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Tuple) and all(isinstance(e, ast.Constant) for e in node.elts):
                assert tuple(e.value for e in node.elts) not in owned, f"{rel}:{node.lineno}: a copy"


def test_dynamics_still_offers_its_names_lazily():
    import dynamics
    from dynamics import compare
    assert callable(compare) and compare.__module__ == "dynamics.compare"
    assert set(dynamics.__all__) <= set(dir(dynamics))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        dynamics.nope  # noqa: B018


def test_other_cli_and_scene_lists_are_the_owners():
    from figures.grasp import GRASP_KINDS
    from figures.retarget import ROM_POLICIES
    from kinematics.clip import LOOP_MODES
    from kinematics.drawing.interpolate import METHODS
    from kinetoscope.sweep.executors import EXECUTORS

    parser = cli.build_parser()
    assert _choices(parser, "inbetween", "--method") == METHODS
    assert _choices(parser, "sweep", "--executor") == EXECUTORS
    motion = SCENE_SCHEMA.fields["motion"].fields
    assert tuple(motion["loop"].choices) == LOOP_MODES
    # copies kept on purpose, checked here: figures.grasp imports trimesh (1 s) and a scene's
    # motion block cannot widen the figure's limits (ROM policy "extend" needs the returned figure)
    grasp = SCENE_SCHEMA.fields["hands"].fields["grasp"].item.fields["kind"]
    assert tuple(grasp.choices) == GRASP_KINDS
    assert set(motion["rom"].choices) == set(ROM_POLICIES) - {"extend"}


def test_the_cli_help_lists_the_owners_names():
    from figures.representations import REPRESENTATION_ALIASES, REPRESENTATIONS

    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(getattr(a, "choices", None), dict))

    def helptext(command, option):
        return next(a.help for a in sub.choices[command]._actions if option in a.option_strings)

    assert helptext("pose", "--build") == ", ".join(BUILDS[:-1]) + f" or {BUILDS[-1]}"
    for command in ("pose", "render"):
        text = helptext(command, "--representation")
        assert all(n in text for n in (*REPRESENTATIONS, *REPRESENTATION_ALIASES)), text
