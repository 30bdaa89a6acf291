"""Atheris target for the PNG / JPEG / TGA loader: only TesseraError may escape.

Pillow's plugins are C and Python mixed; the loader promises to turn every decoder failure
(OSError, SyntaxError, struct.error, ...) into one TesseraError naming the file and to refuse
oversized images before decoding them. Each input is written to one scratch file (the loader
reads paths, and Pillow sniffs the format from the bytes, not the name). A load that succeeds
is checked against what the uploader relies on: RGBA8 levels halving down to 1x1.

Run:  python -m tessera.fuzz.image_target --seeds CORPUS               (write seed images)
      python -m tessera.fuzz.image_target -max_total_time=120 CORPUS   (libFuzzer flags pass through)
"""

from __future__ import annotations

import io
import sys
import tempfile
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError

_scratch = Path(tempfile.mkdtemp(prefix="tessera-image-fuzz-"))


def fuzz_one(data: bytes) -> None:
    from tessera.assets.images import MAX_PIXELS, load_image

    path = _scratch / "input.img"
    path.write_bytes(data)
    try:
        image = load_image(path)
    except TesseraError as error:
        assert path.name in str(error), str(error)
        return
    finally:
        path.unlink(missing_ok=True)
    assert 1 <= image.width * image.height <= MAX_PIXELS
    _check_levels(image)


def _check_levels(image) -> None:
    width, height = image.width, image.height
    for level in image.levels:
        assert level.dtype == np.uint8 and level.shape == (height, width, 4), (level.shape, width, height)
        width, height = max(1, width // 2), max(1, height // 2)
    assert image.levels[-1].shape[:2] == (1, 1)


def write_seeds(folder: Path) -> int:
    """Small images in each accepted format and the modes that take different decoder paths."""
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    y, x = np.mgrid[0:12, 0:10]
    rgba = np.stack([x * 25, y * 20, (x * 7 + y * 13) % 256, np.full_like(x, 200)], axis=2).astype(np.uint8)
    images = {
        "rgba.png": (Image.fromarray(rgba, "RGBA"), "PNG", {}),
        "grey16.png": (Image.fromarray((y * 5000 + x).astype(np.uint16)), "PNG", {}),
        "palette.png": (Image.fromarray(rgba[..., :3], "RGB").convert("P"), "PNG", {}),
        "interlaced.png": (Image.fromarray(rgba[..., :3], "RGB"), "PNG", {"interlace": 1}),
        "rgb.jpg": (Image.fromarray(rgba[..., :3], "RGB"), "JPEG", {"quality": 80}),
        "progressive.jpg": (Image.fromarray(rgba[..., :3], "RGB"), "JPEG", {"progressive": True}),
        "grey.jpg": (Image.fromarray(rgba[..., 0], "L"), "JPEG", {}),
        "rgba.tga": (Image.fromarray(rgba, "RGBA"), "TGA", {}),
        "rle.tga": (Image.fromarray(rgba[..., :3], "RGB"), "TGA", {"compression": "tga_rle"}),
    }
    for name, (image, fmt, options) in images.items():
        buffer = io.BytesIO()
        image.save(buffer, format=fmt, **options)
        (folder / name).write_bytes(buffer.getvalue())
    return len(images)


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv if argv is None else argv)
    if len(argv) >= 3 and argv[1] == "--seeds":
        print(f"wrote {write_seeds(Path(argv[2]))} seeds to {argv[2]}")
        return
    from tessera.fuzz import fuzz

    # Pillow's core is not instrumented; its Python plugins and our loader are.
    fuzz(fuzz_one, ["PIL.JpegImagePlugin", "PIL.PngImagePlugin", "PIL.TgaImagePlugin", "tessera.assets.images"],
         argv, preload=("PIL.Image",), include=["PIL", "tessera"])


if __name__ == "__main__":
    main()
