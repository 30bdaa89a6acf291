"""Procedural textures for the default scene: stone-tile floor, brick wall, plain column stone.

Each surface is one height field first (bricks/tiles high, mortar/grout grooves low, per-block
height and tilt, chipped edges, surface grain); albedo and normal map are both derived from
it, so the three maps always agree: a groove is dark in the albedo, low in the height map and
sloped in the normal map.

Everything tiles seamlessly (noise is periodic, gradients wrap around), because the scene
repeats each texture many times. Everything is seeded, so a bake gives the same bytes each
run. Conventions: image row 0 is the top of the image (v = 1, as in any image file); the
normal map is tangent space, +X along +u, +Y along +v ("OpenGL"/Y+ convention), encoded as
rgb = n * 0.5 + 0.5.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TEXTURE_SIZE = 512


@dataclass(frozen=True)
class SurfaceMaps:
    """The three maps of one surface, ready for the DDS writer."""

    albedo: np.ndarray  # (H, W, 4) uint8 RGBA, alpha 255
    height: np.ndarray  # (H, W) uint16, 0 = deepest groove, 65535 = highest point
    normal: np.ndarray  # (H, W, 4) uint8 RGBA: rgb = tangent-space normal * 0.5 + 0.5, alpha 255


# --------------------------------------------------------------------------------------------
# Noise and helpers (all periodic over the texture)


def value_noise(rng: np.random.Generator, size: int, cells: int) -> np.ndarray:
    """Smooth noise in [0, 1] from a random `cells`×`cells` lattice, wrapping at the edges."""
    lattice = rng.random((cells, cells))
    t = (np.arange(size) + 0.5) * cells / size
    i0 = np.floor(t).astype(np.int64)
    f = t - i0
    f = f * f * (3.0 - 2.0 * f)
    i0 %= cells
    i1 = (i0 + 1) % cells
    top = lattice[i0][:, i0] * (1 - f[None, :]) + lattice[i0][:, i1] * f[None, :]
    bottom = lattice[i1][:, i0] * (1 - f[None, :]) + lattice[i1][:, i1] * f[None, :]
    return top * (1 - f[:, None]) + bottom * f[:, None]


def fbm(rng: np.random.Generator, size: int, cells: int, octaves: int, gain: float = 0.5) -> np.ndarray:
    """Fractal sum of value noise, normalised to [0, 1]; each octave doubles the lattice."""
    total = np.zeros((size, size))
    weight, weights = 1.0, 0.0
    for octave in range(octaves):
        total += weight * value_noise(rng, size, min(cells << octave, size))
        weights += weight
        weight *= gain
    return total / weights


def periodic_blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur that wraps around (in the frequency domain), so blurred maps still tile."""
    fy = np.fft.fftfreq(image.shape[0])[:, None]
    fx = np.fft.fftfreq(image.shape[1])[None, :]
    kernel = np.exp(-2.0 * (np.pi * sigma) ** 2 * (fx * fx + fy * fy))
    return np.real(np.fft.ifft2(np.fft.fft2(image) * kernel))


def pits(rng: np.random.Generator, size: int, count: int, radius: float) -> np.ndarray:
    """Small round dents in [0, 1]: random points blurred into soft discs."""
    points = np.zeros((size, size))
    ys, xs = rng.integers(0, size, count), rng.integers(0, size, count)
    points[ys, xs] = rng.uniform(0.5, 1.0, count)
    blurred = periodic_blur(points, radius)
    return smoothstep(0.0, 0.6, blurred / blurred.max())


def smoothstep(edge0: float, edge1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - edge0) / (edge1 - edge0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


@dataclass(frozen=True)
class BlockLayout:
    """Which block every pixel belongs to, where in the block it is, how far from its border."""

    block: np.ndarray  # (H, W) int block id
    local_x: np.ndarray  # (H, W) pixel position inside the block, 0..block width
    local_y: np.ndarray
    edge_distance: np.ndarray  # (H, W) distance in pixels to the nearest block border
    block_count: int
    block_size: tuple[float, float]  # width, height in pixels


def block_layout(size: int, columns: int, rows: int, stagger: float) -> BlockLayout:
    """Rectangular blocks, every other row shifted by `stagger` × block width (0.5 = running bond)."""
    width, height = size / columns, size / rows
    y = np.arange(size)[:, None] + 0.5
    x = np.arange(size)[None, :] + 0.5
    row = np.floor(y / height).astype(np.int64)
    shifted = x + (row % 2) * stagger * width
    column = np.floor(shifted / width).astype(np.int64) % columns
    local_x = np.mod(shifted, width) * np.ones_like(y)
    local_y = np.mod(y, height) * np.ones_like(x)
    edge = np.minimum(np.minimum(local_x, width - local_x), np.minimum(local_y, height - local_y))
    block = (row % rows) * columns + column
    return BlockLayout(block, local_x, local_y, edge, rows * columns, (width, height))


def normal_map_from_height(height: np.ndarray, strength: float) -> np.ndarray:
    """Tangent-space normals from central differences (wrapping, so the map tiles).

    `strength` = (world height of the full 0..1 range) / (world size of one texel): with it the
    normal map shows the same slopes the displaced geometry has.
    """
    du = (np.roll(height, -1, axis=1) - np.roll(height, 1, axis=1)) * 0.5  # d height / d column
    d_row = (np.roll(height, -1, axis=0) - np.roll(height, 1, axis=0)) * 0.5  # rows grow downwards, v upwards
    normal = np.stack([-du * strength, d_row * strength, np.ones_like(height)], axis=-1)
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    return _rgba8(normal * 0.5 + 0.5)


def _rgba8(rgb: np.ndarray) -> np.ndarray:
    rgb8 = np.round(np.clip(rgb, 0.0, 1.0) * 255.0).astype(np.uint8)
    alpha = np.full(rgb8.shape[:2] + (1,), 255, np.uint8)
    return np.ascontiguousarray(np.concatenate([rgb8, alpha], axis=-1))


def _height16(height: np.ndarray) -> np.ndarray:
    return np.round(np.clip(height, 0.0, 1.0) * 65535.0).astype(np.uint16)


def _maps(albedo_rgb: np.ndarray, height: np.ndarray, strength: float) -> SurfaceMaps:
    height = np.clip(height, 0.0, 1.0)
    return SurfaceMaps(_rgba8(albedo_rgb), _height16(height), normal_map_from_height(height, strength))


def _per_block(rng: np.random.Generator, layout: BlockLayout, low: float, high: float) -> np.ndarray:
    """One random value per block, spread over the pixels of that block."""
    return rng.uniform(low, high, layout.block_count)[layout.block]


def _block_profile(rng, layout: BlockLayout, size: int, gap: float, bevel: float, chips: float) -> np.ndarray:
    """0 in the joint, rising over `bevel` pixels to 1 on the block face; edges chipped by noise."""
    ragged = layout.edge_distance - chips * fbm(rng, size, 16, 4)
    return smoothstep(gap, gap + bevel, ragged)


def _tilted_top(rng, layout: BlockLayout, base: float, spread: float, tilt: float) -> np.ndarray:
    """Each block's face height: its own level plus a small slope, as laid by hand."""
    width, height = layout.block_size
    slope_x = _per_block(rng, layout, -tilt, tilt) * (layout.local_x / width - 0.5)
    slope_y = _per_block(rng, layout, -tilt, tilt) * (layout.local_y / height - 0.5)
    return base + _per_block(rng, layout, -spread, spread) + slope_x + slope_y


# --------------------------------------------------------------------------------------------
# The three surfaces


def brick_wall(strength: float, size: int = TEXTURE_SIZE, seed: int = 7101) -> SurfaceMaps:
    """Running-bond bricks (4 per row, 8 courses), recessed mortar, each brick a little different."""
    rng = np.random.default_rng(seed)
    layout = block_layout(size, columns=4, rows=8, stagger=0.5)
    unit = size / 512.0  # the pixel figures below are tuned at 512²
    face = _block_profile(rng, layout, size, gap=2.5 * unit, bevel=5.0 * unit, chips=5.0 * unit)
    top = _tilted_top(rng, layout, base=0.80, spread=0.07, tilt=0.08)
    grain = fbm(rng, size, 32, 4)
    holes = pits(rng, size, count=260, radius=1.6 * unit)  # small holes in the fired clay
    mortar = 0.10 + 0.06 * fbm(rng, size, 64, 3)
    brick = top + 0.07 * (grain - 0.5) - 0.10 * holes
    height = mortar + (brick - mortar) * face

    hue = _per_block(rng, layout, 0.0, 1.0)[..., None]
    dark, light = np.array([0.38, 0.14, 0.09]), np.array([0.66, 0.30, 0.18])
    brick_color = dark + (light - dark) * hue
    weathering = fbm(rng, size, 4, 4)[..., None]
    brick_color = brick_color * (0.72 + 0.3 * grain[..., None] + 0.25 * weathering) * (1.0 - 0.35 * holes[..., None])
    burnt_edges = 1.0 - 0.25 * (1.0 - smoothstep(0.0, 12.0 * unit, layout.edge_distance))[..., None]
    mortar_color = np.array([0.60, 0.58, 0.54]) * (0.85 + 0.3 * fbm(rng, size, 48, 3))[..., None]
    albedo = mortar_color + (brick_color * burnt_edges - mortar_color) * face[..., None]
    albedo *= (0.7 + 0.3 * np.clip(height, 0, 1))[..., None]  # grooves catch less light
    return _maps(albedo, height, strength)


def stone_tiles(strength: float, size: int = TEXTURE_SIZE, seed: int = 7202) -> SurfaceMaps:
    """Square stone flags (4×4), grout lines between them, worn faces with mottling and pits."""
    rng = np.random.default_rng(seed)
    layout = block_layout(size, columns=4, rows=4, stagger=0.0)
    unit = size / 512.0
    face = _block_profile(rng, layout, size, gap=2.5 * unit, bevel=6.0 * unit, chips=5.0 * unit)
    top = _tilted_top(rng, layout, base=0.82, spread=0.05, tilt=0.07)
    wear = fbm(rng, size, 8, 5)
    holes = pits(rng, size, count=180, radius=2.0 * unit)
    grout = 0.08 + 0.05 * fbm(rng, size, 64, 3)
    stone = top + 0.09 * (wear - 0.5) - 0.08 * holes
    height = grout + (stone - grout) * face

    tone = _per_block(rng, layout, 0.0, 1.0)[..., None]
    cool, warm = np.array([0.46, 0.46, 0.45]), np.array([0.62, 0.57, 0.49])
    stone_color = (cool + (warm - cool) * tone) * (0.8 + 0.35 * wear[..., None]) * (1.0 - 0.3 * holes[..., None])
    veins = 1.0 - smoothstep(0.0, 0.012, np.abs(fbm(rng, size, 6, 5) - 0.5))  # thin lines where the noise crosses 0.5
    stone_color *= (1.0 - 0.15 * veins)[..., None]
    grout_color = np.array([0.30, 0.29, 0.27]) * (0.8 + 0.4 * fbm(rng, size, 64, 2))[..., None]
    albedo = grout_color + (stone_color - grout_color) * face[..., None]
    albedo *= (0.72 + 0.28 * np.clip(height, 0, 1))[..., None]
    return _maps(albedo, height, strength)


def column_stone(strength: float, size: int = TEXTURE_SIZE, seed: int = 7303) -> SurfaceMaps:
    """Plain light limestone for the columns: mottling and fine grain, no joints."""
    rng = np.random.default_rng(seed)
    mottling = fbm(rng, size, 4, 6)
    grain = fbm(rng, size, 64, 3)
    height = 0.5 + 0.25 * (mottling - 0.5) + 0.15 * (grain - 0.5)
    base = np.array([0.78, 0.75, 0.69])
    albedo = base * (0.82 + 0.25 * mottling[..., None] + 0.08 * grain[..., None])
    return _maps(albedo, height, strength)
