"""Parallax displacement's slope maps: the height map's derivatives, stored once per height map.

The per-pixel march (shaders/displacement/parallax.glsl) needs the displaced surface's normal
at its hit, i.e. the height map's slope there, filtered like the heights the tessellated path
reads (trilinear, at the mip one pixel spans). Central differences at the hit cost four
trilinear lookups per pixel; a slope map costs one. Each of its levels holds the central
differences (wrapping, as the textures tile) of the height map's level of the same size.
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl
import numpy as np

from tessera.assets.images import mip_chain
from tessera.gl.debug import label
from tessera.gl.textures import define_levels, read_red


def slope_levels(height: np.ndarray) -> list[np.ndarray]:
    """(dh/du, dh/dv) of a tiling height map, in height per UV unit, for every mip level.

    Level L holds central differences of the height map's own level L (its mip chain, the
    sizes GL expects), one of its texels either side: the slope the tessellated path sees where
    its vertices are a pixel apart and read heights at level L. `height` is float, rows in
    texture order (row 0 at t = 0, the image's top); v runs up the image (image_uv.glsl), so
    dh/dv is minus the change down the rows."""
    return [_central_slopes(level) for level in mip_chain(np.asarray(height, dtype=np.float32))]


def _central_slopes(height: np.ndarray) -> np.ndarray:
    rows, columns = height.shape
    dh_du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * (0.5 * columns)
    dh_dv = -(np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * (0.5 * rows)
    return np.stack([dh_du, dh_dv], axis=2).astype(np.float32)


def upload_slope_map(ctx, levels: list[np.ndarray]):
    data = [level.astype(np.float16).tobytes() for level in levels]
    sizes = [(level.shape[1], level.shape[0]) for level in levels]
    texture = ctx.texture(sizes[0], 2, data[0], dtype="f2")
    define_levels(texture, sizes, data, None, 2, "f2")
    texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = True
    texture.anisotropy = 1.0
    return texture


@dataclass(frozen=True)
class HeightRange:
    """A height map's mean (where the shell is drawn) and extremes, 0..1 as stored: the relief
    shadows' ray stops at the highest point, as nothing of the surface lies above it."""

    mean: float
    low: float
    high: float


class SlopeMaps:
    """Per height texture, made on first use (parallax only pays for it): its slope map and its
    HeightRange."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._maps: dict[int, tuple[object, HeightRange]] = {}

    def get(self, height_texture) -> tuple[object, HeightRange]:
        key = height_texture.glo
        if key not in self._maps:
            height = read_red(height_texture)
            texture = upload_slope_map(self.ctx, slope_levels(height))
            label(texture, f"slope map of height texture {key}")
            self._maps[key] = (texture, HeightRange(float(height.mean()), float(height.min()), float(height.max())))
        return self._maps[key]

    def release(self) -> None:
        for texture, _ in self._maps.values():
            texture.release()
        self._maps.clear()
