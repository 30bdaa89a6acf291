"""Relief shadows' climb table (passes/parallax.py relief_climbs), the data auto's rule skips rays
by, against fields whose climbs are known (no GL)."""

import math

import numpy as np

from tessera.passes.parallax import RELIEF_LEVELS, RELIEF_RAY_SLOPES, RELIEF_SLOPES, relief_climbs


def table(height):
    return relief_climbs(np.asarray(height, np.float32)).reshape(RELIEF_LEVELS, RELIEF_SLOPES)


def test_a_step_rises_its_height_less_one_texel_of_the_ray_above_it():
    """Stripes 1 and 0 (each 64 texels): from the foot of a step (the bilinear field climbs it in
    one texel) a ray of slope t ends up 1 - t under the top, along the rows; coarser levels
    keep the one-texel step, where the same ray rises twice as much per texel."""
    step = np.zeros((128, 128))
    step[:, :64] = 1.0
    expected = np.maximum(1.0 - RELIEF_RAY_SLOPES, 0.0)
    assert np.allclose(table(step)[0], expected, atol=1e-4)


def test_a_field_flatter_than_every_ray_climbs_over_none():
    """A sine whose steepest slope (pi / 128 per texel) is below the flattest ray's (2^-5): the
    field never rises above a ray leaving it, at level 0 or the next (row 0 covers both)."""
    u = np.arange(128) / 128.0
    waves = np.tile(0.5 + 0.5 * np.sin(2.0 * math.pi * u), (128, 1))
    assert math.pi / 128 < RELIEF_RAY_SLOPES[0]
    assert table(waves)[0].max() < 1e-4


def test_steeper_rays_are_overtopped_by_no_more():
    rng = np.random.default_rng(7)
    rows = table(rng.random((64, 32)))  # not square: rows and columns have their own counts
    assert np.all(np.diff(rows, axis=1) <= 1e-6)
    assert rows.shape == (RELIEF_LEVELS, RELIEF_SLOPES) and rows.max() <= 1.0
