"""Slope maps for parallax normals (tessera.passes.parallax): values, signs and mip levels."""

import numpy as np

from tessera.passes.parallax import slope_levels


def test_a_ramp_along_u_has_its_slope_per_uv_unit_and_none_along_v():
    columns = 64
    ramp = np.tile(np.arange(columns, dtype=np.float32) / columns, (32, 1))  # rises by 1 over one repeat in u
    slopes = slope_levels(ramp)[0]
    inner = slopes[:, 2:-2]  # the repeat's seam wraps from 1 back to 0
    assert np.allclose(inner[..., 0], 1.0, atol=1e-5)
    assert np.allclose(inner[..., 1], 0.0, atol=1e-6)


def test_v_runs_up_the_image_so_heights_rising_towards_the_top_have_positive_dh_dv():
    rows = 32
    towards_top = np.tile((rows - 1 - np.arange(rows, dtype=np.float32))[:, None] / rows, (1, 16))  # row 0 highest
    slopes = slope_levels(towards_top)[0]
    assert np.allclose(slopes[2:-2, :, 1], 1.0, atol=1e-5)
    assert np.allclose(slopes[2:-2, :, 0], 0.0, atol=1e-6)


def test_every_level_is_the_central_difference_of_the_height_level_of_its_size():
    rng = np.random.default_rng(7)
    height = rng.random((16, 32), dtype=np.float32)
    levels = slope_levels(height)
    assert [lv.shape[:2] for lv in levels] == [(16, 32), (8, 16), (4, 8), (2, 4), (1, 2), (1, 1)]
    half = 0.25 * (height[0::2, 0::2] + height[1::2, 0::2] + height[0::2, 1::2] + height[1::2, 1::2])
    expected_du = (np.roll(half, -1, axis=1) - np.roll(half, 1, axis=1)) * (0.5 * half.shape[1])
    assert np.allclose(levels[1][..., 0], expected_du, atol=1e-4)
    assert np.allclose(levels[-1], 0.0)  # one texel: flat


def test_odd_sizes_still_reach_one_texel():
    levels = slope_levels(np.zeros((5, 3), dtype=np.float32))
    assert levels[-1].shape[:2] == (1, 1)


def test_level_sizes_are_the_ones_gl_expects_so_the_texture_is_complete():
    levels = slope_levels(np.zeros((23, 37), dtype=np.float32))
    assert [lv.shape[:2] for lv in levels] == [(max(1, 23 >> i), max(1, 37 >> i)) for i in range(len(levels))]
    assert levels[-1].shape[:2] == (1, 1)
