"""The procedural surfaces look like what they claim: grooves low, blocks high, maps that agree."""

from __future__ import annotations

import numpy as np
import pytest

from tessera.assets.bake import textures as tx

SIZE = 256  # half size keeps the tests quick; the generators scale their pixel figures


@pytest.fixture(scope="module")
def bricks():
    return tx.brick_wall(strength=4.0, size=SIZE), tx.block_layout(SIZE, columns=4, rows=8, stagger=0.5)


@pytest.fixture(scope="module")
def tiles():
    return tx.stone_tiles(strength=4.0, size=SIZE), tx.block_layout(SIZE, columns=4, rows=4, stagger=0.0)


def height01(maps) -> np.ndarray:
    return maps.height.astype(np.float64) / 65535.0


@pytest.mark.parametrize("surface", ["bricks", "tiles"])
def test_joints_are_low_block_faces_high_and_each_block_differs(surface, request):
    maps, layout = request.getfixturevalue(surface)
    h = height01(maps)
    joints = layout.edge_distance < 1.0
    faces = layout.edge_distance > 10.0 * SIZE / 512
    assert h[joints].mean() < 0.25 and h[faces].mean() > 0.7
    per_block = np.array([h[faces & (layout.block == b)].mean() for b in range(layout.block_count)])
    assert per_block.std() > 0.02  # no two bricks laid alike
    within = np.array([h[faces & (layout.block == b)].std() for b in range(layout.block_count)])
    assert within.min() > 0.005  # surface grain on every block


def test_height_maps_use_sixteen_bits(bricks):
    maps, _ = bricks
    assert maps.height.dtype == np.uint16
    assert len(np.unique(maps.height)) > 4096  # more levels than an 8-bit map could hold


@pytest.mark.parametrize("surface", ["bricks", "tiles"])
def test_maps_tile_seamlessly(surface, request):
    maps, _ = request.getfixturevalue(surface)
    h = height01(maps)
    inner_step = np.abs(np.diff(h, axis=1)).mean()
    wrap_step = np.abs(h[:, 0] - h[:, -1]).mean()
    assert wrap_step < 2.5 * inner_step
    inner_step_v = np.abs(np.diff(h, axis=0)).mean()
    assert np.abs(h[0] - h[-1]).mean() < 2.5 * inner_step_v


def test_normal_map_is_the_height_maps_slope(bricks):
    maps, layout = bricks
    h = height01(maps)
    n = maps.normal[..., :3].astype(np.float64) / 255.0 * 2.0 - 1.0
    du = (np.roll(h, -1, 1) - np.roll(h, 1, 1)) * 0.5
    d_row = (np.roll(h, -1, 0) - np.roll(h, 1, 0)) * 0.5
    assert np.corrcoef(-du.ravel(), n[..., 0].ravel())[0, 1] > 0.95  # +X along +u
    assert np.corrcoef(d_row.ravel(), n[..., 1].ravel())[0, 1] > 0.95  # +Y along +v (rows grow downwards)
    assert np.all(n[..., 2] > 0)
    assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=0.02)
    # A brick's upper bevel (height rising downwards in the image) faces up: green above 0.5.
    width, height = layout.block_size
    upper_bevel = (layout.local_y > 2.0) & (layout.local_y < 4.0) & (layout.edge_distance >= 2.0)
    assert n[..., 1][upper_bevel].mean() > 0.2


def test_normal_strength_scales_the_slopes():
    weak = tx.stone_tiles(strength=1.0, size=SIZE).normal[..., 2]
    strong = tx.stone_tiles(strength=8.0, size=SIZE).normal[..., 2]
    assert strong.mean() < weak.mean()  # steeper normals tilt away from +Z


def test_albedo_reads_as_brick_and_mortar(bricks):
    maps, layout = bricks
    rgb = maps.albedo[..., :3].astype(np.float64)
    faces = layout.edge_distance > 8.0 * SIZE / 512
    mortar = layout.edge_distance < 1.0
    red, green, blue = (rgb[..., c][faces].mean() for c in range(3))
    assert red > 1.5 * green and red > 1.5 * blue  # fired clay is red-brown
    mr, mg, mb = (rgb[..., c][mortar].mean() for c in range(3))
    assert max(mr, mg, mb) - min(mr, mg, mb) < 0.15 * mr  # mortar is grey
    assert maps.albedo[..., 3].min() == 255


def test_generators_are_deterministic():
    a, b = tx.stone_tiles(2.0, size=64), tx.stone_tiles(2.0, size=64)
    for name in ("albedo", "height", "normal"):
        assert np.array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(tx.stone_tiles(2.0, size=64, seed=1).height, a.height)


def test_value_noise_wraps_and_stays_in_range():
    rng = np.random.default_rng(0)
    noise = tx.value_noise(rng, 64, 8)
    assert noise.min() >= 0.0 and noise.max() <= 1.0
    tiled = np.tile(noise, (1, 2))
    assert np.abs(np.diff(tiled, axis=1)).max() < 0.2  # no jump where the copies meet
