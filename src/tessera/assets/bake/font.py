"""The bitmap-font atlas for the text pass: printable ASCII (32..126) from Pillow's bundled font.

Pillow (>= 10.1, with FreeType) bundles "Aileron Regular" (CC0, public domain) and gives it at
any size through `ImageFont.load_default(size=...)`, so no font file has to ship or download.

The atlas is a single-channel (grayscale "L") PNG: coverage is in the red channel however the
image is loaded (L -> RGB(A) copies it). Metrics come from the ink actually drawn, not from the
font's declared boxes, so quads fit the pixels exactly. All figures are integers except the
advance (FreeType's fractional pen advance, in pixels).

Metrics JSON (format "tessera.font/1"):
    line_height, ascent, descent: pixels
    glyphs: {"65": {"char": "A", "x", "y", "w", "h": rect in the atlas, origin top-left,
             "bearing_x": pen -> left of the rect, "bearing_y": baseline -> top of the rect (up),
             "advance": pen movement}}
"""

from __future__ import annotations

import io
import json
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError

FONT_SIZE_PX = 24
FIRST_CHAR, LAST_CHAR = 32, 126
ATLAS_WIDTH = 256
PADDING = 2  # empty pixels around each glyph so bilinear filtering never bleeds a neighbour in
METRICS_FORMAT = "tessera.font/1"


@dataclass(frozen=True)
class Glyph:
    char: str
    x: int
    y: int
    w: int
    h: int
    bearing_x: int
    bearing_y: int
    advance: float


@dataclass(frozen=True)
class FontAtlas:
    pixels: np.ndarray  # (H, W) uint8 coverage
    glyphs: dict[int, Glyph]
    font_name: str
    size_px: int
    line_height: int
    ascent: int
    descent: int

    def png_bytes(self) -> bytes:
        from PIL import Image

        buffer = io.BytesIO()
        Image.fromarray(self.pixels, mode="L").save(buffer, format="PNG", optimize=False)
        return buffer.getvalue()

    def metrics(self, atlas_name: str) -> dict:
        return {
            "format": METRICS_FORMAT, "font": self.font_name, "size_px": self.size_px, "atlas": atlas_name,
            "atlas_size": [int(self.pixels.shape[1]), int(self.pixels.shape[0])], "coverage_channel": "red",
            "line_height": self.line_height, "ascent": self.ascent, "descent": self.descent,
            "glyphs": {str(code): {"char": g.char, "x": g.x, "y": g.y, "w": g.w, "h": g.h, "bearing_x": g.bearing_x,
                                   "bearing_y": g.bearing_y, "advance": g.advance} for code, g in self.glyphs.items()},
        }


def build_font_atlas(size_px: int = FONT_SIZE_PX) -> FontAtlas:
    """Render every glyph, measure its ink, and shelf-pack the glyphs into one atlas."""
    from PIL import ImageFont

    try:
        font = ImageFont.load_default(size=size_px)
    except (ImportError, TypeError, AttributeError) as exc:  # Pillow built without FreeType
        raise TesseraError(None, f"cannot bake the font atlas: Pillow has no FreeType support ({exc})") from None
    ascent, descent = font.getmetrics()
    bitmaps = {code: _render_glyph(font, chr(code), ascent, descent) for code in range(FIRST_CHAR, LAST_CHAR + 1)}
    placements, atlas_height = _shelf_pack({code: b[0].shape for code, b in bitmaps.items()})
    pixels = np.zeros((atlas_height, ATLAS_WIDTH), np.uint8)
    glyphs = {}
    for code, (ink, bearing_x, bearing_y, advance) in bitmaps.items():
        x, y = placements[code]
        h, w = ink.shape
        pixels[y:y + h, x:x + w] = ink
        glyphs[code] = Glyph(chr(code), x, y, w, h, bearing_x, bearing_y, advance)
    family, style = font.getname()
    return FontAtlas(pixels, glyphs, f"{family} {style}", size_px, ascent + descent, ascent, descent)


def _render_glyph(font, char: str, ascent: int, descent: int) -> tuple[np.ndarray, int, int, float]:
    """The glyph's ink (cropped), its bearings from the pen position on the baseline, its advance."""
    from PIL import Image, ImageDraw

    margin = font.size
    canvas = Image.new("L", (3 * font.size + 2 * margin, ascent + descent + 2 * margin), 0)
    origin = (margin, margin + ascent)
    ImageDraw.Draw(canvas).text(origin, char, fill=255, font=font, anchor="ls")
    advance = float(font.getlength(char))
    box = canvas.getbbox()
    if box is None:  # the space: no ink, only an advance
        return np.zeros((0, 0), np.uint8), 0, 0, advance
    x0, y0, x1, y1 = box
    ink = np.asarray(canvas, np.uint8)[y0:y1, x0:x1]
    return ink, x0 - origin[0], origin[1] - y0, advance


def _shelf_pack(shapes: dict[int, tuple[int, int]]) -> tuple[dict[int, tuple[int, int]], int]:
    """Left to right in rows ("shelves") as tall as their tallest glyph; height to a power of two."""
    x = y = PADDING
    shelf_height = 0
    placements = {}
    for code, (h, w) in shapes.items():
        if x + w + PADDING > ATLAS_WIDTH:
            x, y = PADDING, y + shelf_height + PADDING
            shelf_height = 0
        placements[code] = (x, y)
        x += w + PADDING
        shelf_height = max(shelf_height, h)
    used = y + shelf_height + PADDING
    return placements, 1 << max(0, math.ceil(math.log2(used)))


def write_font(folder: Path, atlas: FontAtlas, stem: str = "font") -> tuple[Path, Path]:
    from tessera.io import atomic_write, write_text

    png = atomic_write(folder / f"{stem}.png", atlas.png_bytes())
    metrics = write_text(folder / f"{stem}.json", json.dumps(atlas.metrics(png.name), indent=1, sort_keys=True) + "\n")
    return png, metrics


def load_font_metrics(path: str | os.PathLike) -> dict:
    """Read and check a metrics file: every printable ASCII glyph present, rects inside the atlas."""
    path = Path(path)
    try:
        data = json.loads(path.read_text("utf-8"))
    except FileNotFoundError:
        raise TesseraError(path, "no such file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise TesseraError(path, f"cannot read: {exc}") from None
    except json.JSONDecodeError as exc:
        raise TesseraError(path, f"not valid JSON: {exc.msg} at line {exc.lineno}") from None
    except RecursionError:  # the json module recurses per nesting level
        raise TesseraError(path, "not a font metrics file: JSON nested too deeply") from None
    if not isinstance(data, dict) or data.get("format") != METRICS_FORMAT:
        raise TesseraError(path, f"not a font metrics file (format must be {METRICS_FORMAT!r})")
    try:
        width, height = (int(v) for v in data["atlas_size"])
        glyphs = data["glyphs"]
        for code in range(FIRST_CHAR, LAST_CHAR + 1):
            g = glyphs[str(code)]
            x, y, w, h = (int(g[k]) for k in ("x", "y", "w", "h"))
            if min(x, y, w, h) < 0 or x + w > width or y + h > height or not math.isfinite(float(g["advance"])):
                raise TesseraError(path, f"glyph {code} ({chr(code)!r}): rect outside the {width}x{height} atlas")
    except (KeyError, TypeError, ValueError, OverflowError) as exc:  # Overflow: int(1e400), float(10**400)
        raise TesseraError(path, f"malformed metrics: missing or bad entry {exc}") from None
    return data
