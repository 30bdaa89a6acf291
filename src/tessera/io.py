"""Writing output files safely: a temporary file in the same folder, then an atomic rename.

A crash, a full disk or Ctrl-C never leaves a half-written file that claims to be complete, and
the user's existing file stays intact until the new one is whole.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError


def atomic_write(path: str | os.PathLike, data: bytes) -> Path:
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise TesseraError(path, f"cannot write: folder {directory} does not exist")
    try:
        fd, tmp_name = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".tmp")
    except OSError as exc:
        raise TesseraError(path, f"cannot write: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp_name, path)
    except OSError as exc:
        _remove_quietly(tmp_name)
        raise TesseraError(path, f"cannot write: {exc.strerror or exc}") from None
    except BaseException:
        _remove_quietly(tmp_name)
        raise
    return path


def _remove_quietly(name: str) -> None:
    try:
        os.unlink(name)
    except OSError:
        pass


def write_png(path: str | os.PathLike, pixels: np.ndarray) -> Path:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.asarray(pixels, dtype=np.uint8)).save(buffer, format="PNG")
    return atomic_write(path, buffer.getvalue())


def write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write(path, text.encode("utf-8"))
