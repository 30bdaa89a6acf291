"""Screenshots of the viewer's window image.

The frame loop draws the scene, the HUD and the panel into the window's back buffer, so the
window's image is read from there *before* the swap (after it the back buffer is undefined).
"""

from __future__ import annotations

import os
from datetime import datetime
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError
from tessera.gl.targets import rgb_top_row_first
from tessera.io import check_writable, write_png


def read_back_buffer_rgb(ctx, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8, top row first, from the window's back buffer (before the swap).
    moderngl reads the default framebuffer as if it had a GL_COLOR_ATTACHMENT0, which GL
    refuses (GL_INVALID_OPERATION): its buffer is GL_BACK."""
    from OpenGL import GL

    width, height = size
    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
    GL.glReadBuffer(GL.GL_BACK)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
    data = GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE)
    ctx.screen.use()  # both bindings back to one framebuffer moderngl knows is bound
    return rgb_top_row_first(data, size)


def timestamped_path(folder: str | os.PathLike, now: datetime | None = None) -> Path:
    """`tessera-20260115-143002-123.png` in `folder`; never an existing file's name."""
    now = now or datetime.now()
    stem = f"tessera-{now:%Y%m%d-%H%M%S}-{now.microsecond // 1000:03d}"
    folder = Path(folder)
    candidate = folder / f"{stem}.png"
    counter = 1
    while candidate.exists():
        candidate = folder / f"{stem}-{counter}.png"
        counter += 1
    return candidate


def check_output_png(path: str | os.PathLike) -> Path:
    """Refuse a --screenshot path that could not be written, before the window opens."""
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise TesseraError(path, "screenshot must be a .png file")
    if path.is_dir():
        raise TesseraError(path, "is a folder, not a .png file")
    check_writable(path)
    return path


def save(pixels: np.ndarray, path: str | os.PathLike) -> Path:
    return write_png(path, pixels)
