"""Where local lights reach (passes/light_reach.py) and the clusters it is decided by
(scene/clusters.py), without GL: every test is conservativeness against points sampled inside
the boxes (a light left out of a box must reach none of its points), plus that a box far from
the light is left out (so the tests can fail the other way too)."""

import math

import numpy as np
import pytest

from tessera.gpu_scene import _fewer_pieces, _light_count
from tessera.passes.light_reach import (LightReach, Reach, cones_meet_boxes, marched_depth, slack,
                                        spheres_meet_boxes)
from tessera.passes.pointlights import PointLightsTechnique
from tessera.passes.spotlights import SpotLightsTechnique
from tessera.scene import primitives
from tessera.scene.clusters import cluster_range
from tessera.scene.scene import PointLight, SpotLight


def random_boxes(rng, n, spread=6.0, size=2.0):
    lows = rng.uniform(-spread, spread, (n, 3))
    return lows, lows + rng.uniform(0.01, size, (n, 3))


def points_in(rng, lows, highs, per_box=400):
    return lows[:, None, :] + rng.uniform(0.0, 1.0, (len(lows), per_box, 3)) * (highs - lows)[:, None, :]


def in_spot(points, light):
    """The shader's test (spotlights.glsl): nearer than the range and inside the outer cone."""
    offset = points - np.asarray(light.position)
    distance = np.linalg.norm(offset, axis=-1)
    axis = np.asarray(light.direction, float) / np.linalg.norm(light.direction)
    return (distance < light.range) & (offset @ axis > distance * math.cos(math.radians(light.outer_deg)))


def test_a_point_light_is_left_out_only_of_boxes_it_cannot_reach():
    rng = np.random.default_rng(1)
    lows, highs = random_boxes(rng, 400)
    lights = [PointLight(position=tuple(rng.uniform(-4, 4, 3)), range=float(rng.uniform(0.5, 4.0))) for _ in range(3)]
    volumes = PointLightsTechnique.volumes(lights)
    reached = PointLightsTechnique.volumes_reach(volumes, lows, highs)
    points = points_in(rng, lows, highs)
    for l, light in enumerate(lights):
        lit = (np.linalg.norm(points - np.asarray(light.position), axis=-1) < light.range).any(axis=1)
        assert not np.any(lit & ~reached[:, l]), "a box with lit points was left out"
        assert np.any(~reached[:, l]), "no box left out: the test could not tell"
    # exact but for the slack: a box whose nearest point is beyond range + slack is out
    far = spheres_meet_boxes(np.zeros((1, 3)), np.array([1.0]), np.array([[1.0 + slack(1.0) * 1.01, 0, 0]]),
                             np.array([[2.0, 1, 1]]))
    assert not far[0, 0]


@pytest.mark.parametrize("outer_deg", [5.0, 30.0, 60.0, 90.0])
def test_a_spot_is_left_out_only_of_boxes_outside_its_cone_or_range(outer_deg):
    rng = np.random.default_rng(int(outer_deg))
    lows, highs = random_boxes(rng, 500)
    lights = [SpotLight(position=tuple(rng.uniform(-3, 3, 3)), direction=tuple(rng.normal(size=3)),
                        range=float(rng.uniform(2.0, 8.0)), inner_deg=0.0, outer_deg=outer_deg) for _ in range(3)]
    reached = SpotLightsTechnique.volumes_reach(SpotLightsTechnique.volumes(lights), lows, highs)
    points = points_in(rng, lows, highs)
    for l, light in enumerate(lights):
        lit = in_spot(points, light).any(axis=1)
        assert not np.any(lit & ~reached[:, l]), "a box with lit points was left out"
        assert np.any(~reached[:, l]), "no box left out: the test could not tell"
        assert np.any(~lit & reached[:, l] | lit), "sanity"


def test_cone_pieces_leave_out_a_long_box_beside_the_cone_that_its_sphere_would_keep():
    # A 4 m strip lying 1.2 m beside a narrow downward cone's footprint: its bounding sphere
    # (radius ~2 m) would reach into the cone; its pieces do not.
    apex, axis = np.array([[0.0, 3.0, 0.0]]), np.array([[0.0, -1.0, 0.0]])
    lows, highs = np.array([[1.5, 0.0, -2.0]]), np.array([[2.0, 0.05, 2.0]])
    assert not cones_meet_boxes(apex, axis, np.radians([10.0]), np.array([10.0]), lows, highs)[0, 0]


def test_codes_and_defines_name_each_kind_bit_by_bit():
    every = lambda lows, highs: np.ones((len(lows), 2), bool)
    none_of_first = lambda lows, highs: np.tile([False, True, True], (len(lows), 1))
    reach = LightReach((Reach("POINT_LIGHT_REACH", "POINT_SHADOW_REACH", 2, 0b01, ("p",), every),
                        Reach("SPOT_LIGHT_REACH", "SPOT_SHADOW_REACH", 3, 0b110, ("s",), none_of_first)))
    codes = reach.codes(np.zeros((4, 3)), np.ones((4, 3)))
    assert set(codes) == {0b11 | 0b110 << 2}
    assert reach.every == 0b11111
    assert reach.defines(reach.every) == {}  # every light in: the unculled program
    assert reach.defines(int(codes[0])) == {"SPOT_LIGHT_REACH": 0b110, "SPOT_SHADOW_REACH": 0b110}
    assert reach.defines(0b10) == {"POINT_LIGHT_REACH": 0b10, "POINT_SHADOW_REACH": 0,
                                   "SPOT_LIGHT_REACH": 0, "SPOT_SHADOW_REACH": 0}


def test_clusters_cover_their_range_in_order_and_hold_their_triangles():
    mesh = primitives.plane(size=4.0, divisions=6)
    first, count = 6, len(mesh.indices) - 12
    table = cluster_range(mesh.positions, mesh.indices, first, count, mesh.normals)
    ends = table.firsts + table.counts
    assert table.firsts[0] == first and ends[-1] == first + count
    assert np.all(table.firsts[1:] == ends[:-1]) and np.all(table.counts % 3 == 0)
    for k in range(len(table)):
        used = mesh.positions[mesh.indices[table.firsts[k]:ends[k]]]
        assert np.all(used >= table.lows[k] - 1e-9) and np.all(used <= table.highs[k] + 1e-9)
    assert np.allclose(table.normals, [0.0, 1.0, 0.0]) and np.allclose(table.spreads, 0.0, atol=1e-6)


def test_fewer_pieces_keep_every_clusters_lights():
    rng = np.random.default_rng(3)
    for _ in range(50):
        codes = rng.integers(0, 8, 40)
        change = np.flatnonzero(np.diff(codes)) + 1
        starts, ends = np.r_[0, change], np.r_[change, len(codes)]
        runs = [[int(codes[a]), int(a), int(b)] for a, b in zip(starts, ends)]
        merged = _fewer_pieces(runs, 5)
        assert len(merged) <= 5 and merged[0][1] == 0 and merged[-1][2] == len(codes)
        for code, a, b in merged:
            assert np.all(codes[a:b] & ~code == 0), "a piece lost a light one of its clusters needs"
    assert list(_light_count(np.array([0, 1, 6, 255]))) == [0, 1, 2, 8]


def test_marched_depth_bounds_the_march_through_a_flat_slab():
    # A floor cluster (normal +y) whose slab is 0.05 deep, seen from 1.5 m up: a ray through
    # any point of the box travels at most depth / cos(angle to the normal) inside the slab.
    lows, highs = np.array([[2.0, 0.0, -0.5]]), np.array([[3.0, 0.05, 0.5]])
    eye = np.array([0.0, 1.5, 0.0])
    depth = marched_depth(lows, highs, np.array([[0.0, 1.0, 0.0]]), np.zeros(1), eye, np.array([0.05]))[0]
    rng = np.random.default_rng(4)
    for point in lows + rng.uniform(0, 1, (200, 3)) * (highs - lows):
        ray = (point - eye) / np.linalg.norm(point - eye)
        assert 0.05 / abs(ray[1]) <= depth + 1e-12
    assert depth > 0.05  # more than the depth alone: the march goes sideways
    # seen edge-on (the eye inside the slab's plane range): no bound
    edge_on = marched_depth(lows, highs, np.array([[0.0, 1.0, 0.0]]), np.zeros(1), np.array([0.0, 0.02, 0.0]),
                            np.array([0.05]))
    assert np.isinf(edge_on[0])
