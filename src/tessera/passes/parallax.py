"""Parallax displacement's slope maps: the height map's derivatives, stored once per height map.

The per-pixel march (shaders/displacement/parallax.glsl) needs the displaced surface's normal
at its hit, i.e. the height map's slope there, filtered like the heights the tessellated path
reads (trilinear, at the mip one pixel spans). Central differences at the hit cost four
trilinear lookups per pixel; a slope map costs one. Each of its levels holds the central
differences (wrapping, as the textures tile) of the height map's level of the same size.
"""

from __future__ import annotations

import functools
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


# Relief shadows' climb table (shaders/displacement/parallax.glsl relief_shadow_pixels): per mip
# level and per slope of the sun's ray, the most the field rises above that ray anywhere in the
# map, in any direction. Rays rising 2^(j/2 - 5) slab heights per texel for j = 0.. (the last
# value stands for all steeper ones; flatter rays are never skipped).
RELIEF_LEVELS = 16
RELIEF_DIRECTIONS = 16  # searched, not stored: the shader takes the worst
RELIEF_SLOPES = 10
RELIEF_RAY_SLOPES = 2.0 ** (np.arange(RELIEF_SLOPES) / 2.0 - 5.0)


def relief_climbs(height: np.ndarray) -> np.ndarray:
    """(RELIEF_LEVELS * RELIEF_SLOPES,) float32, row by level: for a sun ray leaving the field
    at any point and rising RELIEF_RAY_SLOPES[j] slab heights per texel of level L, in any of
    RELIEF_DIRECTIONS directions, the most the field rises above that ray: max over a < b along
    any line of h(b) - h(a) - slope (b - a). A level receiver's shadow is no longer than that
    over the slope (texels), and there is none where it is under the ray's tolerance. Row L
    also covers level L + 1 (the shader indexes floor(mip), its sampler reads the nearest
    level): the same ray there rises twice as much per texel, two slope steps on. Cached by
    content (the default scene's maps are drawn by many renderers in one process); about a
    second for a 512 x 512 map."""
    height = np.ascontiguousarray(height, dtype=np.float32)
    return _climbs(height.tobytes(), height.shape)


@functools.lru_cache(maxsize=8)
def _climbs(data: bytes, shape: tuple) -> np.ndarray:
    levels = mip_chain(np.frombuffer(data, np.float32).reshape(shape))[:RELIEF_LEVELS]
    climbs = [_level_climbs(level).max(axis=0) for level in levels]
    climbs += [climbs[-1]] * (RELIEF_LEVELS + 1 - len(climbs))
    table = np.empty((RELIEF_LEVELS, RELIEF_SLOPES), np.float32)
    for level in range(RELIEF_LEVELS):
        coarser = climbs[level + 1]
        table[level] = np.maximum(climbs[level], np.concatenate([coarser[2:], np.repeat(coarser[-1:], 2)]))
    table.flags.writeable = False
    return table.reshape(-1)


def _level_climbs(level: np.ndarray) -> np.ndarray:
    """(RELIEF_DIRECTIONS, RELIEF_SLOPES) of one level: lines of its bilinear field one texel
    apart in each direction, long enough to wrap the tile and reach as far as the flattest ray
    can be overtopped (1 / its slope texels); a line read backwards is the opposite direction."""
    climbs = np.empty((RELIEF_DIRECTIONS, RELIEF_SLOPES), np.float32)
    reach = int(np.ceil(1.0 / RELIEF_RAY_SLOPES[0]))
    for k in range(RELIEF_DIRECTIONS // 2):
        heights, along = _line_profiles(level, 2.0 * np.pi * k / RELIEF_DIRECTIONS, reach)
        climbs[k] = _climbs_over_rays(heights, along)
        climbs[k + RELIEF_DIRECTIONS // 2] = _climbs_over_rays(heights[:, ::-1], along)
    return climbs


def _line_profiles(level: np.ndarray, angle: float, reach: int) -> tuple[np.ndarray, np.ndarray]:
    rows, columns = level.shape
    count = max(rows, columns)
    along = np.arange(count + reach, dtype=np.float32)
    across = np.arange(count, dtype=np.float32)[:, None]
    x = -np.float32(np.sin(angle)) * across + np.float32(np.cos(angle)) * along  # columns
    y = np.float32(np.cos(angle)) * across + np.float32(np.sin(angle)) * along  # rows
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = x - x0, y - y0
    c0, r0 = x0.astype(np.int64) % columns, y0.astype(np.int64) % rows
    c1, r1 = (c0 + 1) % columns, (r0 + 1) % rows
    top = level[r0, c0] + (level[r0, c1] - level[r0, c0]) * fx
    bottom = level[r1, c0] + (level[r1, c1] - level[r1, c0]) * fx
    return top + (bottom - top) * fy, along


def _climbs_over_rays(heights: np.ndarray, along: np.ndarray) -> np.ndarray:
    climbs = np.empty(RELIEF_SLOPES, np.float32)
    for j, slope in enumerate(RELIEF_RAY_SLOPES):
        over_ray = heights - np.float32(slope) * along  # h(b) - slope b; minus its running minimum:
        over_ray -= np.minimum.accumulate(over_ray, axis=1)  # the best a < b
        climbs[j] = over_ray.max()
    return climbs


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


# --- `silhouette`: where a part's surface ends ------------------------------------------------

CLOSED = (-np.inf, -np.inf, np.inf, np.inf)


@dataclass(frozen=True)
class PositionTwins:
    """Which of a mesh's vertices share a position (its welded groups), worked out once per mesh
    for all its parts (open_uv_domain)."""

    group: np.ndarray  # per vertex, its position's group
    order: np.ndarray  # vertices sorted by group
    starts: np.ndarray  # group g's vertices: order[starts[g]:starts[g + 1]]

    @staticmethod
    def of(mesh) -> "PositionTwins":
        positions = np.asarray(mesh.positions, np.float64)
        grid = max(float(np.ptp(positions, axis=0).max()) * 1e-5, 1e-12) if len(positions) else 1.0
        _, group = np.unique(np.round(positions / grid).astype(np.int64), axis=0, return_inverse=True)
        group = group.reshape(-1)
        order = np.argsort(group, kind="stable")
        return PositionTwins(group, order, np.searchsorted(group[order], np.arange(group.max(initial=0) + 2)))

    def of_vertex(self, vertex: int) -> np.ndarray:
        twins = self.order[self.starts[self.group[vertex]]:self.starts[self.group[vertex] + 1]]
        return twins[twins != vertex]


def open_uv_domain(mesh, first: int, count: int, twins: PositionTwins | None = None) -> tuple[float, float, float, float]:
    """The UV rectangle (umin, vmin, umax, vmax) of the triangles `first .. first + count`, with
    each side that is not an open border of the surface made infinite.

    `silhouette` discards a ray that leaves its part's slab through an open border without
    meeting the field there (the far side of a box's face: the surface beyond is another face's,
    marched by that face's own pixels). A side is open where most of its vertices end the
    surface: no other vertex at their position (a plane's edge) or one with another normal (a
    box's crease). A side whose vertices are twins with the same normal is a UV seam (a sphere's
    or a column's u = 0 / 1, a pole) and the surface goes on across it: the textures tile, so
    the march does too."""
    indices = np.asarray(mesh.indices[first:first + count], np.int64)
    if len(indices) == 0:
        return CLOSED
    used = np.unique(indices)
    uv = np.asarray(mesh.uvs, np.float64)[used]
    low, high = uv.min(axis=0), uv.max(axis=0)
    span = float(max(high - low))
    if span <= 0.0:
        return CLOSED
    twins = twins or PositionTwins.of(mesh)
    normals = np.asarray(mesh.normals, np.float64)

    def ends_surface(vertex: int) -> bool:
        others = twins.of_vertex(vertex)
        return len(others) == 0 or bool((normals[others] @ normals[vertex] < 0.999).any())

    sides = []
    for axis, bound in ((0, low[0]), (1, low[1]), (0, high[0]), (1, high[1])):
        on_side = used[np.abs(uv[:, axis] - bound) <= 1e-6 * span]
        open_ = np.mean([ends_surface(int(v)) for v in on_side]) > 0.5 if len(on_side) else False
        sides.append(float(bound) if open_ else CLOSED[len(sides)])
    return tuple(sides)


def uv_domain_uniforms(domain: tuple, material) -> dict:
    """`open_uv_domain` in the UV space the shaders read (the GpuMaterial's UV map applied, e.g.
    its tiling), and how near a vertex must lie to a side to be on it. A map that rotates UVs
    (or a base colour map on the second UV set) leaves the part unclipped."""
    (a, b, c), (d, e, f) = material.surface.uv_transform()
    if b != 0.0 or d != 0.0 or int(material.uniforms.get("u_uv_set", 0)) == 1:
        domain = CLOSED
    u = sorted((a * domain[0] + c, a * domain[2] + c))  # a negative scale swaps the sides
    v = sorted((e * domain[1] + f, e * domain[3] + f))
    finite = [abs(x) for x in (*u, *v) if np.isfinite(x)]
    big = 1e30  # "no border": beyond any UV a surface reaches (GLSL has no infinity literal)
    return {"u_uv_domain": tuple(float(np.clip(x, -big, big)) for x in (u[0], v[0], u[1], v[1])),
            "u_uv_domain_tolerance": 1e-5 * max(finite, default=1.0)}
