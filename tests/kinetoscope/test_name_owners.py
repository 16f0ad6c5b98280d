"""Lists of valid names come from the code that owns them (issue 21), not copies that drift.

``test_scene_schema.py::test_name_lists_come_from_their_owners`` covers builds, representations
and extrapolations in the schema; these are the other lists the application offers.
"""

from figures.anthropometry import BUILDS
from kinematics import curves, ik
from kinematics.easing import EASINGS
from kinetoscope import camera_presets, scene_ik, scene_schema, schema_fields
from kinetoscope.sweep import reach as sweep_reach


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
