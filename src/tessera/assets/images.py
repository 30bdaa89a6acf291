"""PNG / JPEG / TGA images via Pillow, as RGBA8 with a box-filtered mip chain.

Pillow decodes lazily: `Image.open` reads only the header, so the size is checked before any
pixel is decoded, and a decompression bomb (a tiny file that claims billions of pixels) is
refused without allocating. Rows are top row first, like DDS, so both kinds of texture share
one UV convention (v = 0 at the top of the image).
"""

from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tessera.assets.dds import MAX_DIMENSION
from tessera.errors import TesseraError

# The Pillow formats a texture may come in; others (PSD, ICO, ...) are refused by name.
IMAGE_FORMATS = ("PNG", "JPEG", "TGA")
# Pixels one image may have (a 8192x8192 RGBA8 image is 256 MiB before mips).
MAX_PIXELS = 8192 * 8192


@dataclass
class ImageData:
    """A decoded image: `levels[0]` is the (H, W, 4) uint8 base level, then its mips to 1x1.

    `mode` is the Pillow mode the file had ('RGB', 'L', 'I;16', ...) before conversion; colour
    modes are taken to be sRGB-encoded (`srgb`), grey ones (height maps, masks) linear.
    """

    name: str
    width: int
    height: int
    mode: str
    format: str
    levels: list[np.ndarray] = field(repr=False)

    @property
    def mip_count(self) -> int:
        return len(self.levels)

    @property
    def srgb(self) -> bool:
        return self.mode not in _GREY_MODES


_GREY_MODES = {"1", "L", "LA", "La", "I", "I;16", "I;16B", "I;16L", "I;16N", "F"}


def load_image(path: str | os.PathLike, *, mipmaps: bool = True) -> ImageData:
    """Decode an image file; a bad, huge or unsupported file is a TesseraError naming it."""
    path = Path(path)
    if not path.is_file():
        raise TesseraError(path, "no such file" if not path.exists() else "is not a file")
    pixels, mode, fmt = _decode(path, path.name)
    levels = mip_chain(pixels) if mipmaps else [pixels]
    return ImageData(path.name, pixels.shape[1], pixels.shape[0], mode, fmt, levels)


def decode_image(data: bytes, name: str, *, mipmaps: bool = True) -> ImageData:
    """Decode image bytes a model file embeds (glTF bufferView / data: uri, FBX content),
    refused the same ways a file is; `name` stands for the file in messages."""
    import io

    pixels, mode, fmt = _decode(io.BytesIO(data), name)
    levels = mip_chain(pixels) if mipmaps else [pixels]
    return ImageData(name, pixels.shape[1], pixels.shape[0], mode, fmt, levels)


def inspect_image(path: str | os.PathLike) -> dict:
    image = load_image(path)
    return {"format": image.format, "width": image.width, "height": image.height,
            "mode": image.mode, "levels": image.mip_count}


def _decode(path, name: str) -> tuple[np.ndarray, str, str]:
    """Pillow's failures on a broken file come as many exception types (OSError, SyntaxError,
    ValueError, struct.error, EOFError, ...): every one of them is the file's fault here."""
    from PIL import Image

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("error", Image.DecompressionBombWarning)
            with Image.open(path, formats=IMAGE_FORMATS) as image:
                _check_size(name, image.width, image.height)
                image.load()
                return _to_rgba(image), image.mode, image.format
    except TesseraError:
        raise
    except Image.UnidentifiedImageError:
        raise TesseraError(name, f"not a {', '.join(IMAGE_FORMATS)} image") from None
    except (Image.DecompressionBombError, Image.DecompressionBombWarning) as exc:
        raise TesseraError(name, f"refused as a decompression bomb: {exc}") from None
    except MemoryError:
        raise TesseraError(name, "too large to decode in memory") from None
    except Exception as exc:  # noqa: BLE001 - see the docstring
        raise TesseraError(name, f"cannot decode: {type(exc).__name__}: {exc}") from None


def _check_size(name: str, width: int, height: int) -> None:
    if width <= 0 or height <= 0:
        raise TesseraError(name, f"image size {width}x{height} is empty")
    if width > MAX_DIMENSION or height > MAX_DIMENSION or width * height > MAX_PIXELS:
        raise TesseraError(name, f"image size {width}x{height} is larger than the limit "
                                      f"({MAX_DIMENSION} per side, {MAX_PIXELS} pixels)")


def _to_rgba(image) -> np.ndarray:
    """RGBA8 whatever the mode; 16/32-bit grey keeps its top 8 bits, not Pillow's clipping."""
    if image.mode.startswith("I;16") or image.mode == "I":
        grey = np.asarray(image, dtype=np.uint32 if image.mode == "I" else np.uint16)
        grey = np.clip(grey.astype(np.int64) >> 8, 0, 255).astype(np.uint8)
        return _grey_to_rgba(grey)
    if image.mode == "F":
        grey = np.clip(np.asarray(image, dtype=np.float32) * 255.0 + 0.5, 0, 255).astype(np.uint8)
        return _grey_to_rgba(grey)
    return np.array(image.convert("RGBA"), dtype=np.uint8)


def _grey_to_rgba(grey: np.ndarray) -> np.ndarray:
    rgba = np.empty(grey.shape + (4,), np.uint8)
    rgba[..., :3] = grey[..., None]
    rgba[..., 3] = 255
    return rgba


def mip_chain(image: np.ndarray) -> list[np.ndarray]:
    """The image and its box-filtered reductions down to 1x1 (sizes max(1, n >> level)).

    Each level averages 2x2 texels of the one before (1x2 or 2x1 once a side is 1), in float,
    keeping the dtype (integer levels rounded). An odd last row or column is dropped, as the DDS size
    rule max(1, n // 2) implies. Averages are of the stored values: for sRGB colour that is a
    slight darkening at small mips, acceptable for the baked textures.
    """
    levels = [image]
    while levels[-1].shape[0] > 1 or levels[-1].shape[1] > 1:
        levels.append(_half(levels[-1]))
    return levels


def _half(level: np.ndarray) -> np.ndarray:
    height, width = level.shape[:2]
    values = level.astype(np.float64)
    if height > 1:
        values = values[: height // 2 * 2]
        values = (values[0::2] + values[1::2]) * 0.5
    if width > 1:
        values = values[:, : width // 2 * 2]
        values = (values[:, 0::2] + values[:, 1::2]) * 0.5
    if np.issubdtype(level.dtype, np.floating):
        return values.astype(level.dtype)
    return np.floor(values + 0.5).astype(level.dtype)
