"""Atomic output files: write to a temporary name in the destination folder, rename when complete.

An interrupted render, plot or export therefore never leaves a half-written file behind under the
requested name. It lives in the lowest layer so that every package writes files the same way.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

__all__ = ["atomic_path"]


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` when the block succeeds.

    The temporary name keeps the destination's suffix (``.png``, ``.mp4``...) so that writers
    which choose a format from the extension still do. On an exception the temporary file is
    removed and ``path`` is left untouched.

    Parameters
    ----------
    path : str or PathLike
        The final destination. Its folder is created if missing.
    """
    dest = Path(path)
    dest.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(prefix=f".{dest.stem}.", suffix=f".tmp{dest.suffix}",
                                    dir=dest.parent)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.replace(tmp, dest)
    finally:
        if tmp.exists():
            tmp.unlink()
