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


def check_writable(path: str | os.PathLike) -> None:
    """Fail early, with the reason, when `path` cannot be written (missing folder, no permission)."""
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise TesseraError(path, f"cannot write: folder {directory} does not exist")
    if not os.access(directory, os.W_OK | os.X_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise TesseraError(path, "cannot write: permission denied")
    if path.is_dir():
        raise TesseraError(path, "cannot write: it is a folder")
    _probe(path, directory)


def _probe(path: Path, directory: Path) -> None:
    """Create (and remove) a temporary file where the output will go: the permission bits say
    nothing for root, a read-only mount or /proc, and only trying tells."""
    try:
        fd, name = tempfile.mkstemp(dir=directory, prefix=f".{path.name}.", suffix=".probe")
    except OSError as exc:
        raise TesseraError(path, f"cannot write: {exc.strerror or exc}") from None
    os.close(fd)
    _remove_quietly(name)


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
        os.chmod(tmp_name, _final_mode(path))  # mkstemp makes 0600; give the file a normal mode
        os.replace(tmp_name, path)
    except OSError as exc:
        _remove_quietly(tmp_name)
        raise TesseraError(path, f"cannot write: {exc.strerror or exc}") from None
    except BaseException:
        _remove_quietly(tmp_name)
        raise
    return path


def _final_mode(path: Path) -> int:
    """The mode the file would get from a plain open(): kept if it exists, else 0666 - umask."""
    try:
        return path.stat().st_mode & 0o777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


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
