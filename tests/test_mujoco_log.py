"""MuJoCo's warnings never leave ``MUJOCO_LOG.TXT`` in the checkout (issue 21).

MuJoCo's default warning handler appends to ``MUJOCO_LOG.TXT`` in the working folder; under
pytest that was the checkout. ``tests/conftest.py`` routes the warnings into memory instead.
"""

import mujoco
import numpy as np

from .conftest import MUJOCO_WARNINGS

XML = "<mujoco><worldbody><body><freejoint/><geom size='0.1'/></body></worldbody></mujoco>"


def test_a_mujoco_warning_is_kept_in_memory_not_in_a_file(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    m = mujoco.MjModel.from_xml_string(XML)
    d = mujoco.MjData(m)
    d.qvel[0] = np.nan   # a bad state: MuJoCo warns and resets
    before = len(MUJOCO_WARNINGS)
    mujoco.mj_step(m, d)
    assert len(MUJOCO_WARNINGS) > before, "MuJoCo did not warn: the test provokes nothing"
    assert "nan" in MUJOCO_WARNINGS[-1].lower() or "inf" in MUJOCO_WARNINGS[-1].lower()
    assert list(tmp_path.iterdir()) == []
