"""Parallax displacement's slope maps: the height map's derivatives, stored once per height map.

The per-pixel march (shaders/displacement/parallax.glsl) needs the displaced surface's normal
at its hit, i.e. the height map's slope there, filtered like the heights the tessellated path
reads (trilinear, at the mip one pixel spans). Central differences at the hit cost four
trilinear lookups per pixel; a slope map costs one. Each of its levels holds the central
differences (wrapping, as the textures tile) of the height map's level of the same size.
"""

from __future__ import annotations

import numpy as np

from tessera.gl.debug import label


def slope_levels(height: np.ndarray) -> list[np.ndarray]:
    """(dh/du, dh/dv) of a tiling height map, in height per UV unit, for every mip level.

    Level L holds central differences of the height map's own level L (2x2 means of the one
    below), one of its texels either side: the slope the tessellated path sees where its
    vertices are a pixel apart and read heights at level L. `height` is float, rows in texture
    order (row 0 at t = 0, the image's top); v runs up the image (image_uv.glsl), so dh/dv is
    minus the change down the rows."""
    levels = []
    level = np.asarray(height, dtype=np.float32)
    while True:
        levels.append(_central_slopes(level))
        if level.shape[0] == 1 and level.shape[1] == 1:
            return levels
        level = _halve(level)


def _central_slopes(height: np.ndarray) -> np.ndarray:
    rows, columns = height.shape
    dh_du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * (0.5 * columns)
    dh_dv = -(np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * (0.5 * rows)
    return np.stack([dh_du, dh_dv], axis=2).astype(np.float32)


def _halve(level: np.ndarray) -> np.ndarray:
    """The next mip: means of 2x2 texels (a side of odd length wraps its first texel in)."""
    if level.shape[0] > 1 and level.shape[0] % 2:
        level = np.concatenate([level, level[:1]], axis=0)
    if level.shape[1] > 1 and level.shape[1] % 2:
        level = np.concatenate([level, level[:, :1]], axis=1)
    if level.shape[0] > 1:
        level = 0.5 * (level[0::2] + level[1::2])
    if level.shape[1] > 1:
        level = 0.5 * (level[:, 0::2] + level[:, 1::2])
    return level


def read_height(texture) -> np.ndarray:
    """Level 0 of a height texture as float32 rows (the driver converts any format, compressed
    ones included; moderngl's read() returns the stored bytes only)."""
    from OpenGL import GL

    width, height = texture.size
    texture.use(texture.ctx.default_texture_unit)
    GL.glActiveTexture(GL.GL_TEXTURE0 + texture.ctx.default_texture_unit)
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 4)
    data = GL.glGetTexImage(GL.GL_TEXTURE_2D, 0, GL.GL_RED, GL.GL_FLOAT)
    return np.frombuffer(bytes(data), dtype=np.float32).reshape(height, width)


def upload_slope_map(ctx, levels: list[np.ndarray]):
    import moderngl

    from tessera.gl.textures import define_levels

    rows, columns = levels[0].shape[:2]
    texture = ctx.texture((columns, rows), 2, levels[0].astype(np.float16).tobytes(), dtype="f2")
    sizes = [(lv.shape[1], lv.shape[0]) for lv in levels]
    define_levels(texture, sizes, [lv.astype(np.float16).tobytes() for lv in levels], None, 2, "f2")
    texture.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = True
    texture.anisotropy = 1.0
    return texture


class SlopeMaps:
    """Per height texture, made on first use (parallax only pays for it): its slope map and its
    mean height, where the shell is drawn."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._maps: dict[int, tuple[object, float]] = {}

    def get(self, height_texture) -> tuple[object, float]:
        key = height_texture.glo
        if key not in self._maps:
            height = read_height(height_texture)
            texture = upload_slope_map(self.ctx, slope_levels(height))
            label(texture, f"slope map of height texture {key}")
            self._maps[key] = (texture, float(height.mean()))
        return self._maps[key]

    def release(self) -> None:
        for texture, _ in self._maps.values():
            texture.release()
        self._maps.clear()
