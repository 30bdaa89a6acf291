"""The future-work techniques' registry entries, benchmark set and Python mirrors of the
shader formulas (the GL tests compare pixels with these)."""

import math

import pytest

from tessera.bench.matrix import all_configs, parse_configs
from tessera.passes import BENCH_TECHNIQUES, FUTURE_TECHNIQUES, TECHNIQUES, VIEWS
from tessera.passes.pointlights import attenuation
from tessera.passes.specular import lobe
from tessera.passes.spotlights import cone_factor
from tessera.renderer import parse_techniques


def test_registry_has_the_four_and_the_bench_keeps_the_thesis_sixteen():
    assert set(FUTURE_TECHNIQUES) == {"specular", "pointlights", "spotlights", "ao", "pbr"} <= set(TECHNIQUES)
    assert "ao" in VIEWS
    assert BENCH_TECHNIQUES == ("displacement", "lighting", "shadows", "normalmap")
    assert len(all_configs()) == 16
    assert parse_techniques("all") == frozenset(TECHNIQUES)
    assert parse_techniques("lighting,ao,specular") == {"lighting", "ao", "specular"}


def test_future_configs_are_the_thesis_four_plus_each_and_all():
    configs = parse_configs("future")
    thesis = set(BENCH_TECHNIQUES)
    assert configs[0].techniques == thesis
    assert [set(c.techniques) - thesis for c in configs[1:-1]] == [{t} for t in FUTURE_TECHNIQUES]
    assert configs[-1].techniques == thesis | set(FUTURE_TECHNIQUES)
    assert parse_configs("lighting+pointlights,lighting+ao")[1].name == "lighting+ao"


def test_attenuation_is_smooth_and_ends_at_the_range():
    assert attenuation(0.0, 5.0) == 1.0
    assert attenuation(1.0, 1e9) == pytest.approx(0.5)
    assert attenuation(5.0, 5.0) == 0.0 and attenuation(7.0, 5.0) == 0.0
    values = [attenuation(d / 10, 5.0) for d in range(0, 51)]
    assert all(a > b for a, b in zip(values, values[1:-1]))  # strictly falling until the range
    slope_at_range = (attenuation(5.0, 5.0) - attenuation(4.999, 5.0)) / 0.001
    assert abs(slope_at_range) < 1e-3  # no kink where the light ends


def test_cone_factor_is_one_inside_zero_outside_smooth_between():
    cos = lambda deg: math.cos(math.radians(deg))
    assert cone_factor(cos(5), 10, 20) == 1.0 and cone_factor(cos(25), 10, 20) == 0.0
    between = [cone_factor(cos(10 + i / 10), 10, 20) for i in range(101)]
    assert all(a > b for a, b in zip(between, between[1:]))  # falls all the way from inner to outer
    assert between[1] > 0.999 and between[-2] < 0.001  # and flattens at both ends (no visible ring)
    assert cone_factor(cos(19.9), 20, 20) == 1.0 and cone_factor(cos(20.1), 20, 20) == 0.0


def test_specular_lobe_is_normalised():
    """(n + 8) / (8 pi): the lobe's integral over the hemisphere (N.L cos-weighted, N.H about the
    reflection) stays near constant over shininess, instead of falling as 1/n unnormalised."""
    def reflected(n, steps=4000):
        # Light along the normal: N.H = cos(theta / 2) for a view at angle theta; integrate over the hemisphere.
        total = 0.0
        for i in range(steps):
            theta = (i + 0.5) / steps * math.pi / 2
            total += lobe(math.cos(theta / 2), 1.0, n) * math.cos(theta) * math.sin(theta) * (math.pi / 2 / steps) * 2 * math.pi
        return total
    energies = [reflected(n) for n in (8, 32, 128, 512)]
    assert max(energies) / min(energies) < 1.6
    assert lobe(1.0, 0.0, 32) == 0.0 and lobe(1.0, -0.5, 32) == 0.0
