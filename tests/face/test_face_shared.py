"""The face's cached objects (default mesh, default model, data tables) are read-only."""

import numpy as np
import pytest

import face
from face.conformation import conformation_params
from face.controls import arkit_table
from face.emotions import emotion_table
from face.facs import au_table
from face.rig import default_model, expression_table
from face.speech import arpabet_table, viseme_table


def test_default_face_hands_out_read_only_arrays():
    m = face.default_face()
    assert face.default_face() is m   # shared ...
    for arr in (m.vertices, m.faces, m.colors, m.jaw_weight, m.muscle_mask):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0
    with pytest.raises(TypeError, match="read-only"):
        m.landmarks["chin"] = 0
    # ... so the next caller gets the rest shape it expects
    assert np.all(np.isfinite(face.default_face().vertices))


def test_default_model_is_read_only_and_still_deforms():
    model = default_model()
    for arr in (model.rest, model.defaults, model.lower, model.upper):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0
    with pytest.raises(TypeError, match="read-only"):
        model.param_info["jaw_rotation"]["max"] = 3.0
    p = model.params({"jaw_rotation": 0.2})   # a fresh, writable vector
    p[0] = p[0]
    v = model.deform(p)
    assert v.shape == model.rest.shape and not np.allclose(v, model.rest)


@pytest.mark.parametrize("table", [expression_table, au_table, emotion_table, viseme_table,
                                   arpabet_table, conformation_params, arkit_table])
def test_cached_face_tables_refuse_writes(table):
    t = table()
    key = next(iter(t))
    with pytest.raises(TypeError, match="read-only"):
        t[key] = None
    assert table()[key] is not None
