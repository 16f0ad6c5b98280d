"""MakeHuman's compiled targets from its PyPI wheel (``makehuman==1.3.2``), for the data build.

The wheel's ``makehuman/data/targets.npz`` holds every shape target of the base mesh "hm08",
compiled: for a target file ``targets/<group>/<name>.target`` two arrays,

* ``targets/<group>/<name>.index``: uint16 vertex numbers (of the whole base mesh, helpers
  included: 19,158 vertices);
* ``targets/<group>/<name>.vector``: int16 (K, 3) offsets in thousandths of a decimetre (the
  text files' three decimals: MakeHuman multiplies by 1e-3 when it loads them),

and one licence record for all of them, ``targets/targets.license`` (a pickled object array of
key/value strings: ``license CC0``, ``author MakeHuman Team``, ``copyright (c)
www.makehumancommunity.org 2001-2020``). This module was written from that layout; none of
MakeHuman's (AGPL) code is used. The licence record is read with an unpickler that can build only
numpy arrays (nothing else is importable through it), and the build refuses targets whose record
does not say CC0.

Only :mod:`figures.makehuman.build_data` uses this (at build time); the figure reads the shipped
``data/makehuman/makehuman.npz``.
"""

from __future__ import annotations

import io
import pickle
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from kinematics.errors import DataFileError

__all__ = ["WHEEL", "TARGETS_NPZ", "LICENCE_KEY", "WheelTargets", "download", "open_wheel",
           "read_licence"]

#: The PyPI distribution whose wheel carries the compiled targets.
WHEEL = "makehuman==1.3.2"
TARGETS_NPZ = "makehuman/data/targets.npz"
LICENCE_KEY = "targets/targets.license"


class _ArraysOnly(pickle.Unpickler):
    """An unpickler that can rebuild numpy arrays and dtypes and nothing else."""

    _ALLOWED = frozenset({("numpy._core.multiarray", "_reconstruct"), ("numpy.core.multiarray", "_reconstruct"),
                          ("numpy", "ndarray"), ("numpy", "dtype")})

    def find_class(self, module, name):
        if (module, name) not in self._ALLOWED:
            raise pickle.UnpicklingError(f"{module}.{name} is not a numpy array part")
        return super().find_class(module, name)


def read_licence(raw: bytes, where: str) -> dict[str, str]:
    """The licence record (``targets/targets.license.npy`` bytes) as a dict of strings.

    MakeHuman stores it as two arrays: the concatenated key/value bytes (dtype S1) and their
    lengths (uint32), alternating key, value, key, value ...

    Raises
    ------
    DataFileError
        The record is not in that layout.
    """
    try:
        buf = io.BytesIO(raw)
        np.lib.format.read_magic(buf)
        header = np.lib.format.read_array_header_1_0(buf)
        if header[2] != np.dtype(object):
            raise ValueError("not an object array")
        chars, lengths = _ArraysOnly(buf).load()
        text = b"".join(np.asarray(chars).ravel().tolist())
        ends = np.cumsum(np.asarray(lengths, dtype=np.int64))
        parts = [text[a:b].decode("utf-8") for a, b in zip(np.r_[0, ends[:-1]], ends)]
        if len(parts) % 2:
            raise ValueError("odd number of strings")
    except (ValueError, TypeError, pickle.UnpicklingError, EOFError, UnicodeDecodeError) as exc:
        raise DataFileError(f"{where}: {LICENCE_KEY} is not MakeHuman's licence record ({exc})") from None
    return dict(zip(parts[0::2], parts[1::2]))


class WheelTargets:
    """The compiled targets of a MakeHuman wheel (read into memory once).

    Parameters
    ----------
    path : str or Path
        The ``.whl`` file.

    Raises
    ------
    DataFileError
        Not a zip, no ``makehuman/data/targets.npz`` in it, or its licence record is not CC0.
    """

    def __init__(self, path):
        self.path = Path(path)
        where = str(self.path)
        try:
            with zipfile.ZipFile(self.path) as whl:
                raw = whl.read(TARGETS_NPZ)
        except (OSError, zipfile.BadZipFile) as exc:
            raise DataFileError(f"{where}: cannot read the wheel ({exc})") from None
        except KeyError:
            raise DataFileError(f"{where}: no {TARGETS_NPZ} in the wheel (want {WHEEL})") from None
        self._zip = zipfile.ZipFile(io.BytesIO(raw))
        self.where = f"{where}!{TARGETS_NPZ}"
        try:
            lic = self._zip.read(LICENCE_KEY + ".npy")
        except KeyError:
            raise DataFileError(f"{self.where}: no {LICENCE_KEY} (the targets' licence record)") from None
        self.licence = read_licence(lic, self.where)
        if self.licence.get("license") != "CC0":
            raise DataFileError(f"{self.where}: the targets' licence is {self.licence.get('license')!r}, "
                                "not CC0; refusing to ship them")
        # per-target licence records would override the shared one: none may say otherwise
        others = [n for n in self._zip.namelist() if n.endswith(".license.npy") and n != LICENCE_KEY + ".npy"]
        if others:
            raise DataFileError(f"{self.where}: targets with their own licence records ({others[0]} ...); "
                                "this build expects the one shared CC0 record")

    def names(self) -> list[str]:
        """Target keys without the suffix, e.g. ``targets/macrodetails/caucasian-male-young``."""
        return sorted(n[:-len(".index.npy")] for n in self._zip.namelist() if n.endswith(".index.npy"))

    def _array(self, name: str) -> np.ndarray:
        try:
            with self._zip.open(name + ".npy") as f:
                return np.lib.format.read_array(f, allow_pickle=False)
        except KeyError:
            raise DataFileError(f"{self.where}: no target array {name!r}") from None

    def target(self, key: str, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
        """One target: vertex numbers (K,) int64 and offsets (K, 3) int16, thousandths of a dm.

        Raises
        ------
        DataFileError
            A missing target, arrays of the wrong type or shape, vertices outside the mesh or
            repeated.
        """
        idx = self._array(key + ".index")
        vec = self._array(key + ".vector")
        if idx.dtype != np.uint16 or vec.dtype != np.int16 or vec.shape != (len(idx), 3):
            raise DataFileError(f"{self.where}: {key}: index {idx.dtype}{idx.shape} / vector "
                                f"{vec.dtype}{vec.shape}; want uint16 (K,) and int16 (K, 3)")
        idx = idx.astype(np.int64)
        if len(idx) and (idx.max() >= n_vertices or len(np.unique(idx)) != len(idx)):
            raise DataFileError(f"{self.where}: {key}: vertex numbers out of 0..{n_vertices - 1} or "
                                "repeated (a wheel for another base mesh?)")
        return idx, vec


def download(dest) -> Path:
    """``pip download --no-deps makehuman==1.3.2`` into ``dest``; the wheel's path.

    Raises
    ------
    DataFileError
        pip failed (no network?) or left no wheel.
    """
    dest = Path(dest)
    cmd = [sys.executable, "-m", "pip", "download", "--no-deps", "--only-binary", ":all:", WHEEL, "-d", str(dest)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600, check=False)
    wheels = sorted(dest.glob("makehuman-*.whl"))
    if res.returncode or not wheels:
        tail = (res.stderr or res.stdout).strip().splitlines()[-1:] or ["no output"]
        raise DataFileError(f"pip download {WHEEL} failed: {tail[0]}; pass --wheel PATH instead")
    return wheels[0]


def open_wheel(path=None) -> WheelTargets:
    """The wheel at ``path``, or downloaded from PyPI into a temporary folder when None."""
    if path is not None:
        return WheelTargets(path)
    with tempfile.TemporaryDirectory() as tmp:
        return WheelTargets(download(tmp))  # read into memory before the folder goes
