"""MikkTSpace-style tangents for models without their own (scene/mesh_ops.mikktspace_tangents)."""

from __future__ import annotations

import math

import numpy as np

from tessera.scene import primitives
from tessera.scene.mesh_ops import mikktspace_tangents


def test_a_plane_gets_u_as_tangent_and_v_as_bitangent():
    mesh = primitives.plane(2.0, 3)
    tangents, vertex_of, indices = mikktspace_tangents(mesh.positions, mesh.normals, mesh.uvs, mesh.indices)
    assert len(vertex_of) == mesh.vertex_count and np.array_equal(indices, mesh.indices)  # nothing to split
    np.testing.assert_allclose(tangents, np.tile([1, 0, 0, 1], (mesh.vertex_count, 1)), atol=1e-6)


def test_the_frame_follows_the_uv_directions_on_a_curved_mesh():
    """w * cross(N, T) points along dP/dv and T along dP/du (as far as the tangent plane lets
    them): what a normal map baked in MikkTSpace expects."""
    mesh = primitives.sphere(1.0, 24, 12)
    tangents, vertex_of, indices = mikktspace_tangents(mesh.positions, mesh.normals, mesh.uvs, mesh.indices)
    normals = mesh.normals[vertex_of]
    bitangents = tangents[:, 3:4] * np.cross(normals, tangents[:, :3])
    tri = indices.reshape(-1, 3)
    positions, uvs = mesh.positions[vertex_of], mesh.uvs[vertex_of]
    e1, e2 = positions[tri[:, 1]] - positions[tri[:, 0]], positions[tri[:, 2]] - positions[tri[:, 0]]
    d1, d2 = uvs[tri[:, 1]] - uvs[tri[:, 0]], uvs[tri[:, 2]] - uvs[tri[:, 0]]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = (np.abs(det) > 1e-9) & (np.linalg.norm(np.cross(e1, e2), axis=1) > 1e-9)  # not the poles' slivers
    dpdu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2])[ok] / det[ok, None]
    dpdv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1])[ok] / det[ok, None]
    corner = tri[ok, 0]
    assert (np.einsum("ij,ij->i", tangents[corner, :3], dpdu) > 0).all()
    assert (np.einsum("ij,ij->i", bitangents[corner], dpdv) > 0).all()
    np.testing.assert_allclose(np.einsum("ij,ij->i", tangents[:, :3], normals), 0, atol=1e-5)
    np.testing.assert_allclose(np.linalg.norm(tangents[:, :3], axis=1), 1, atol=1e-5)


def test_a_mirrored_uv_seam_splits_its_vertices_into_both_handednesses():
    """Two quads sharing an edge, the right one's texture mirrored (u runs back): the shared
    vertices need w = +1 on the left and -1 on the right, so each becomes two."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0, 0], [2, 1, 0]], np.float64)
    normals = np.tile([0.0, 0.0, 1.0], (6, 1))
    uvs = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0], [0, 1]], np.float64)  # x = 2 maps back to u = 0
    indices = np.array([0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2])
    tangents, vertex_of, new_indices = mikktspace_tangents(positions, normals, uvs, indices)
    assert sorted(vertex_of.tolist()) == [0, 1, 1, 2, 2, 3, 4, 5]
    tri = new_indices.reshape(-1, 3)
    left, right = tri[:2].ravel(), tri[2:].ravel()
    np.testing.assert_allclose(tangents[left], np.tile([1, 0, 0, 1], (6, 1)), atol=1e-9)
    np.testing.assert_allclose(tangents[right], np.tile([-1, 0, 0, -1], (6, 1)), atol=1e-9)


def test_corners_are_weighted_by_their_angle():
    """A vertex shared by a triangle with a 90 degree corner (u along x) and one with a 30
    degree corner (u along y): the tangent leans 3:1 towards the wider corner's."""
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [-math.sin(math.radians(30)), -math.cos(math.radians(30)), 0],
                          [0, -1, 0]], np.float64)
    normals = np.tile([0.0, 0.0, 1.0], (5, 1))
    # Triangle A (0, 1, 2): right angle at vertex 0, u along +x. Triangle B (0, 3, 4): 30 degrees
    # at vertex 0, UVs chosen so dP/du is +y there.
    uvs = positions[:, :2].copy()
    uvs[3:] = np.stack([positions[3:, 1], -positions[3:, 0]], axis=1)  # B: u = y, v = -x (not mirrored)
    indices = np.array([0, 1, 2, 0, 3, 4])
    tangents, vertex_of, _ = mikktspace_tangents(positions, normals, uvs, indices)
    assert len(vertex_of) == 5  # both triangles keep the orientation: one group at vertex 0
    expected = 90.0 * np.array([1.0, 0, 0]) + 30.0 * np.array([0.0, 1.0, 0.0])
    np.testing.assert_allclose(tangents[0, :3], expected / np.linalg.norm(expected), atol=1e-9)
