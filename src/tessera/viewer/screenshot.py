"""Screenshots of the viewer's window image.

The frame loop draws the scene and the panel into a single-sample framebuffer and blits that to
the window, so the window's image is read from that framebuffer *before* the swap: no read of
the default framebuffer (whose back buffer is undefined after a swap and which some drivers
refuse to read as a colour attachment).
"""

from __future__ import annotations

import os
from datetime import datetime
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError
from tessera.io import check_writable, write_png


def read_framebuffer_rgb(fbo, size: tuple[int, int]) -> np.ndarray:
    """(H, W, 3) uint8, top row first, from a single-sample moderngl framebuffer."""
    width, height = size
    data = fbo.read(viewport=(0, 0, width, height), components=3, alignment=1)
    image = np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)
    return np.ascontiguousarray(image[::-1])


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
