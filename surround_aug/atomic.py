"""Atomic file writes: a temporary file in the target's folder, then a rename, so a reader (another worker, another
rank, a resumed run) sees the old file or the whole new one, never half of it. Used by the scene cache, the
selection index and the experiment runner."""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

import numpy as np

__all__ = ["write_atomic", "write_bytes_atomic", "write_npz_atomic"]


def write_atomic(path: str | os.PathLike, write: Callable[[BinaryIO], object]) -> Path:
    """Call ``write(file)`` on a temporary file beside ``path`` (parent folders created) and rename it onto
    ``path``; on any error the temporary file is removed and ``path`` is left as it was. Returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "wb") as fh:
            write(fh)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    """``data`` to ``path`` atomically (:func:`write_atomic`)."""
    return write_atomic(path, lambda fh: fh.write(data))


def write_npz_atomic(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> Path:
    """``np.savez`` of ``arrays`` to ``path`` atomically (:func:`write_atomic`)."""
    return write_atomic(path, lambda fh: np.savez(fh, **arrays))
