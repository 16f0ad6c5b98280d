"""FACS strings, emotions, ARKit and region layering."""

import numpy as np
import pytest

import face
from face.controls import ARKIT_NAMES, arkit_table, control_names
from face.emotions import EMOTIONS, blend_emotions, emotion_aus
from face.facs import INTENSITY_LETTERS, au_numbers, facs_controls, parse_facs
from kinematics.errors import UnknownNameError

REQUIRED_AUS = {1, 2, 4, 5, 6, 7, 9, 10, 12, 14, 15, 16, 17, 18, 20, 22, 23, 24, 25, 26, 27, 43, 45, 46,
                61, 62, 63, 64}


def test_all_required_aus_exist():
    assert REQUIRED_AUS <= set(au_numbers())


def test_parse_examples():
    a = parse_facs("1+2+5B+26")
    assert [(x.au, x.side, x.intensity) for x in a] == [(1, "both", 1.0), (2, "both", 1.0), (5, "both", 0.4),
                                                       (26, "both", 1.0)]
    b = parse_facs("R12A+R14A")
    assert [(x.au, x.side, x.intensity) for x in b] == [(12, "right", 0.2), (14, "right", 0.2)]
    assert parse_facs(" L7C + 45 ")[0].side == "left"
    assert parse_facs("") == []
    assert INTENSITY_LETTERS["A"] < INTENSITY_LETTERS["B"] < INTENSITY_LETTERS["E"] == 1.0


@pytest.mark.parametrize("bad, token", [("1+2+5Q", "5Q"), ("1++2", "''"), ("X12", "X12"), ("1+3", "3")])
def test_bad_strings_name_token_and_choices(bad, token):
    with pytest.raises(UnknownNameError) as e:
        parse_facs(bad)
    assert token in str(e.value) and "26" in str(e.value)  # names the token, lists valid AUs


def test_intensity_letters_scale_the_effect():
    m = face.default_model()
    r = m.landmark_positions(m.deform(m.defaults))
    z = []
    for letter in "ABCDE":
        v = face.deform(facs_controls(f"12{letter}"), model=m)
        z.append(m.landmark_positions(v)["mouth_corner_left"][2] - r["mouth_corner_left"][2])
    assert np.all(np.diff(z) > 0)


def test_emotion_prototypes_and_blend():
    assert set(EMOTIONS) == {"happiness", "sadness", "surprise", "fear", "anger", "disgust", "contempt"}
    assert emotion_aus("surprise") == {"au1": 1.0, "au2": 1.0, "au5": 0.4, "au26": 1.0}
    assert emotion_aus("contempt") == {"au12_right": 0.2, "au14_right": 0.2}
    b = blend_emotions({"happiness": 0.5, "surprise": 0.5})
    assert b["au12"][0] == 0.5 and b["au26"][0] == 0.5
    with pytest.raises(UnknownNameError, match="happiness"):
        emotion_aus("hapiness")


def test_region_layer_takes_precedence():
    b = blend_emotions({"happiness": 1.0, "sadness": 1.0}, layers={"brow": {"surprise": 1.0}})
    assert b["au12"][0] == 1.0  # mouth keeps the base blend
    assert b["au4"][0] == 0.0  # sadness's brow lowerer is replaced in the brow region
    assert b["au2"][0] == 1.0 and "au26" not in b  # surprise only contributes its brow AUs
    m = face.default_model()
    p = face.resolve_controls(m, {"sadness": 1.0, "brow_surprise": 1.0})[0]
    assert p[m.index("frontalis_outer_left")] > 0.9 and p[m.index("corrugator_left")] == 0.0


def test_contempt_is_one_sided():
    m = face.default_model()
    r = m.landmark_positions(m.deform(m.defaults))
    a = m.landmark_positions(face.deform({"contempt": 1.0}, model=m))
    assert a["mouth_corner_right"][2] > r["mouth_corner_right"][2]
    np.testing.assert_allclose(a["mouth_corner_left"], r["mouth_corner_left"])


def test_arkit_52_table():
    assert len(ARKIT_NAMES) == 52
    names = set(control_names(face.default_model()))
    for bs, rows in arkit_table().items():
        assert bs in names
        for target, _ in rows:
            assert target in names, (bs, target)
    m = face.default_model()
    p = face.resolve_controls(m, {"jawOpen": 1.0, "eyeBlinkLeft": 1.0, "mouthSmileRight": 0.5})[0]
    assert p[m.index("jaw_rotation")] == pytest.approx(0.4363)
    assert p[m.index("blink_left")] == 1.0 and p[m.index("blink_right")] == 0.0
    assert p[m.index("zygomatic_major_right")] == pytest.approx(0.4) and p[m.index("zygomatic_major_left")] == 0.0


def test_unknown_control_suggests():
    with pytest.raises(UnknownNameError, match="au12"):
        face.resolve_controls(face.default_model(), {"au121": 1.0})
