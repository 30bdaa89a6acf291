"""scene.coplanar: flat, affine, convex sets of triangles drawn as fans, everything else kept."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings, strategies as st

from tessera.gpu_scene import coarse_index_buffer
from tessera.scene import primitives
from tessera.scene.coplanar import coarse_ranges, coarse_triangles
from tessera.scene.mesh import Mesh, SubMesh


def _attributes(mesh: Mesh) -> np.ndarray:
    return np.hstack([mesh.normals, mesh.uvs, mesh.tangents])


def _area_normal(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The sum of the triangles' area vectors: their total area along their winding's normal."""
    tri = positions[np.asarray(indices, np.int64).reshape(-1, 3)].astype(np.float64)
    return 0.5 * np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]).sum(axis=0)


def _grid(nu: int, nv: int, width: float = 2.0, height: float = 1.0, keep=None) -> Mesh:
    """A grid in XZ facing +Y with UVs affine in the position; `keep(i, j)` drops cells."""
    xs, zs = np.meshgrid(np.linspace(0.0, width, nu + 1), np.linspace(0.0, height, nv + 1))
    positions = np.stack([xs.ravel(), np.zeros(xs.size), -zs.ravel()], axis=1).astype(np.float32)
    normals = np.tile(np.float32([0.0, 1.0, 0.0]), (xs.size, 1))
    uvs = np.stack([xs.ravel() * 0.7 + 0.1, zs.ravel() * 1.3], axis=1).astype(np.float32)
    tangents = np.tile(np.float32([1.0, 0.0, 0.0, 1.0]), (xs.size, 1))
    cells = []
    for j in range(nv):
        for i in range(nu):
            if keep is not None and not keep(i, j):
                continue
            a = j * (nu + 1) + i
            b, c, d = a + 1, a + nu + 1, a + nu + 2
            cells.append([a, b, d, a, d, c])  # counter-clockwise seen from +Y (z grows towards -row)
    return Mesh("grid", positions, normals, uvs, tangents, np.array(cells, np.uint32).ravel())


def test_a_grid_plane_becomes_two_triangles_of_its_corners_wound_as_before():
    plane = primitives.plane(size=10.6, divisions=16)
    coarse = coarse_triangles(plane.positions, _attributes(plane), plane.indices)
    assert len(coarse) == 6
    corners = {tuple(np.round(p.astype(np.float64), 4).tolist()) for p in plane.positions[coarse]}
    assert corners == {(-5.3, 0.0, -5.3), (5.3, 0.0, -5.3), (-5.3, 0.0, 5.3), (5.3, 0.0, 5.3)}
    np.testing.assert_allclose(_area_normal(plane.positions, coarse), _area_normal(plane.positions, plane.indices),
                               rtol=1e-6)
    assert _area_normal(plane.positions, coarse)[1] > 0.0  # still facing +Y


def test_an_l_shaped_region_is_left_as_it_was():
    grid = _grid(4, 4, keep=lambda i, j: i < 2 or j < 2)
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    np.testing.assert_array_equal(coarse, grid.indices)


def test_a_region_with_a_hole_is_left_as_it_was():
    grid = _grid(3, 3, keep=lambda i, j: (i, j) != (1, 1))
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    np.testing.assert_array_equal(coarse, grid.indices)


def test_a_crease_in_the_uvs_splits_the_grid_into_its_affine_pieces():
    grid = _grid(4, 2)  # cells 0.5 wide
    grid.uvs[grid.positions[:, 0] > 1.0 + 1e-6, 0] += 0.25  # u steeper over x in 1 .. 1.5, then as before
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    assert len(coarse) == 3 * 6  # three affine rectangles (x 0..1, 1..1.5, 1.5..2), two triangles each
    pieces = [(0.0, 1.0), (1.0, 1.5), (1.5, 2.0)]
    for tri in coarse.reshape(-1, 3):
        x = grid.positions[tri, 0]
        assert any(low - 1e-6 <= x.min() and x.max() <= high + 1e-6 for low, high in pieces), x
    _same_surface(grid, coarse)


def test_a_uv_jump_inside_the_set_keeps_every_triangle():
    grid = _grid(3, 1)
    grid.uvs[:, 0] = np.float32([0.0, 0.3, 0.4, 1.0] * 2)  # piecewise linear, not affine: a crease in the map
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    np.testing.assert_array_equal(coarse, grid.indices)


def test_a_non_planar_set_is_left_as_it_was():
    grid = _grid(4, 4)
    grid.positions[12, 1] = 0.05  # the middle vertex lifted: no four cells around it are coplanar
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    lifted = {tuple(t) for t in grid.indices.reshape(-1, 3) if 12 in t}
    assert lifted <= {tuple(t) for t in coarse.reshape(-1, 3)}


def test_a_box_is_its_twelve_triangles_and_a_curved_column_keeps_its_rings_apart():
    box = primitives.box((1.0, 2.0, 3.0))
    assert len(coarse_triangles(box.positions, _attributes(box), box.indices)) == len(box.indices)
    sphere = primitives.sphere()
    np.testing.assert_array_equal(coarse_triangles(sphere.positions, _attributes(sphere), sphere.indices),
                                  sphere.indices)


def _same_surface(mesh: Mesh, coarse: np.ndarray) -> None:
    """The coarse triangles cover what the mesh's did: the same area vector, each attribute's
    integral over the surface the same (an affine attribute's mean over a triangle is its
    corners' mean)."""
    positions = mesh.positions.astype(np.float64)

    def integral(indices):
        tri = np.asarray(indices, np.int64).reshape(-1, 3)
        area = 0.5 * np.linalg.norm(np.cross(positions[tri[:, 1]] - positions[tri[:, 0]],
                                             positions[tri[:, 2]] - positions[tri[:, 0]]), axis=1)
        return (area[:, None] * mesh.uvs[tri].astype(np.float64).mean(axis=1)).sum(axis=0), area.sum()

    np.testing.assert_allclose(_area_normal(mesh.positions, coarse), _area_normal(mesh.positions, mesh.indices),
                               rtol=1e-5, atol=1e-6)
    (uv_fine, area_fine), (uv_coarse, area_coarse) = integral(mesh.indices), integral(coarse)
    np.testing.assert_allclose(area_coarse, area_fine, rtol=1e-5)
    np.testing.assert_allclose(uv_coarse, uv_fine, rtol=1e-5, atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(nu=st.integers(1, 9), nv=st.integers(1, 9), width=st.floats(0.01, 100.0), height=st.floats(0.01, 100.0),
       turn=st.floats(0.0, 6.28))
def test_any_rectangular_grid_merges_to_two_triangles_covering_the_same_surface(nu, nv, width, height, turn):
    grid = _grid(nu, nv, width, height)
    c, s = np.cos(turn), np.sin(turn)
    spin = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # about z: the plane leaves XZ
    grid.positions = (grid.positions.astype(np.float64) @ spin.T).astype(np.float32)
    grid.normals = (grid.normals.astype(np.float64) @ spin.T).astype(np.float32)
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    assert len(coarse) == (6 if nu * nv > 1 else len(grid.indices))
    _same_surface(grid, coarse)


def test_the_index_buffer_keeps_the_mesh_and_appends_each_sub_mesh_s_coarse_triangles():
    plane = primitives.plane(divisions=4)
    plane.submeshes = [SubMesh(0, 48), SubMesh(48, 48, 1)]  # two halves, one per material
    indices, coarse = coarse_index_buffer(plane)
    np.testing.assert_array_equal(indices[:96], plane.indices)  # the tessellated draws' grid, unchanged
    assert set(coarse) == {(0, 48), (48, 48)}
    for (first, count), (start, length) in coarse.items():
        assert length == 6 and start >= 96
        np.testing.assert_allclose(_area_normal(plane.positions, indices[start:start + length]),
                                   _area_normal(plane.positions, plane.indices[first:first + count]), rtol=1e-6)


def _t_junctions(positions: np.ndarray, indices: np.ndarray) -> int:
    """Corners of the triangles lying strictly inside another triangle's edge (where
    rasterisation is not watertight)."""
    tri = np.asarray(indices, np.int64).reshape(-1, 3)
    corners = np.unique(positions[tri.ravel()].astype(np.float64), axis=0)
    count = 0
    for a, b in np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]):
        pa, pb = positions[a].astype(np.float64), positions[b].astype(np.float64)
        edge = pb - pa
        t = (corners - pa) @ edge / (edge @ edge)
        off = np.linalg.norm(corners - (pa + t[:, None] * edge), axis=1)
        count += int(np.sum((t > 1e-6) & (t < 1 - 1e-6) & (off < 1e-6)))
    return count


def test_a_set_whose_neighbour_keeps_its_grid_is_not_merged_into_a_t_junction():
    grid = _grid(4, 2)  # cells 0.5 wide; x 0..1 flat (it would merge), x 1..2 bent up (kept as it is)
    x = grid.positions[:, 0]
    grid.positions[:, 1] = np.where(x > 1.0, (x - 1.0) * grid.positions[:, 2] ** 2, 0.0)  # no two cells coplanar
    assert _t_junctions(grid.positions, grid.indices) == 0
    coarse = coarse_triangles(grid.positions, _attributes(grid), grid.indices)
    assert _t_junctions(grid.positions, coarse) == 0
    left = {tuple(t) for t in grid.indices.reshape(-1, 3) if grid.positions[t, 0].max() <= 1.0 + 1e-6}
    assert len(left) == 8 and left <= {tuple(t) for t in coarse.reshape(-1, 3)}  # kept: its edge x = 1's middle is used


def test_neighbouring_sets_that_both_merge_meet_without_t_junctions_even_across_sub_meshes():
    plane = primitives.plane(divisions=4)
    halves = [(0, 48), (48, 48)]
    one, two = coarse_ranges(plane.positions, _attributes(plane), plane.indices, halves)
    assert len(one) == len(two) == 6
    assert _t_junctions(plane.positions, np.concatenate([one, two])) == 0
    # the second half kept as its grid: the first may not leave its shared edge's middle out
    grid_two = plane.indices[48:]
    kept_one, = coarse_ranges(plane.positions, _attributes(plane), np.concatenate([plane.indices[:48], grid_two]),
                              [(0, 48)])
    assert len(kept_one) == 6  # alone, it merges (nothing else is drawn with it)
