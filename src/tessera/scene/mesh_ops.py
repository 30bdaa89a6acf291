"""Per-vertex normals and tangents for meshes that arrive without them (vectorised numpy)."""

from __future__ import annotations

import numpy as np


def _normalise(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    ok = length[:, 0] > 1e-12
    out = np.empty_like(v)
    out[ok] = v[ok] / length[ok]
    out[~ok] = fallback
    return out


def generate_normals(positions: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Area-weighted smooth normals (the cross product's length is twice the area)."""
    tri = indices.reshape(-1, 3)
    p0, p1, p2 = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    face = np.cross(p1 - p0, p2 - p0)
    normals = np.zeros_like(positions, dtype=np.float64)
    for corner in range(3):
        np.add.at(normals, tri[:, corner], face)
    return _normalise(normals, np.array([0.0, 1.0, 0.0])).astype(np.float32)


def generate_tangents(positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """Tangents from UV gradients (Lengyel's method), Gram-Schmidt against the normal.

    w holds the handedness so mirrored UVs get a correct bitangent = w * cross(N, T).
    """
    tri = indices.reshape(-1, 3)
    p0, p1, p2 = (positions[tri[:, k]].astype(np.float64) for k in range(3))
    t0, t1, t2 = (uvs[tri[:, k]].astype(np.float64) for k in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    safe = np.where(np.abs(det) > 1e-20, det, 1.0)
    r = np.where(np.abs(det) > 1e-20, 1.0 / safe, 0.0)[:, None]
    sdir = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * r
    tdir = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * r
    tan = np.zeros_like(positions, dtype=np.float64)
    bit = np.zeros_like(positions, dtype=np.float64)
    for corner in range(3):
        np.add.at(tan, tri[:, corner], sdir)
        np.add.at(bit, tri[:, corner], tdir)
    n = normals.astype(np.float64)
    tan = tan - n * np.sum(n * tan, axis=1, keepdims=True)
    # Any vector perpendicular to N serves where UVs are degenerate.
    helper = np.where(np.abs(n[:, 0:1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    fallback_t = np.cross(n, helper)
    length = np.linalg.norm(tan, axis=1, keepdims=True)
    bad = length[:, 0] < 1e-12
    tan[bad] = fallback_t[bad]
    tan = tan / np.linalg.norm(tan, axis=1, keepdims=True)
    handedness = np.where(np.sum(np.cross(n, tan) * bit, axis=1) < 0.0, -1.0, 1.0)
    return np.hstack([tan, handedness[:, None]]).astype(np.float32)


def subdivide(mesh, times: int = 1):
    """Split every triangle into four at its edge midpoints, `times` times (attributes
    interpolated, shared edges get one midpoint so the mesh stays watertight). The quality
    benchmark's ground truth uses it to resolve displacement finer than a pixel."""
    from tessera.scene.mesh import Mesh, SubMesh

    positions, normals, uvs, tangents = mesh.positions, mesh.normals, mesh.uvs, mesh.tangents
    indices = mesh.indices.reshape(-1, 3).astype(np.int64)
    for _ in range(times):
        edges = np.concatenate([indices[:, [0, 1]], indices[:, [1, 2]], indices[:, [2, 0]]])
        keys = np.sort(edges, axis=1)
        unique, inverse = np.unique(keys, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        base = len(positions)
        a, b = unique[:, 0], unique[:, 1]
        positions = np.vstack([positions, (positions[a] + positions[b]) * 0.5])
        normals = np.vstack([normals, _normalise((normals[a] + normals[b]) * 0.5, np.array([0.0, 1.0, 0.0]))])
        uvs = np.vstack([uvs, (uvs[a] + uvs[b]) * 0.5])
        mid_tangent = _normalise((tangents[a, :3] + tangents[b, :3]) * 0.5, np.array([1.0, 0.0, 0.0]))
        tangents = np.vstack([tangents, np.hstack([mid_tangent, tangents[a, 3:4]])])
        count = len(indices)
        m01, m12, m20 = (base + inverse[k * count:(k + 1) * count] for k in range(3))
        v0, v1, v2 = indices[:, 0], indices[:, 1], indices[:, 2]
        indices = np.concatenate([np.stack([v0, m01, m20], 1), np.stack([m01, v1, m12], 1),
                                  np.stack([m20, m12, v2], 1), np.stack([m01, m12, m20], 1)])
    factor = 4 ** times
    return Mesh(mesh.name, positions.astype(np.float32), normals.astype(np.float32), uvs.astype(np.float32),
                tangents.astype(np.float32), indices.astype(np.uint32).ravel(),
                # A triangle's four children are spread over the four blocks above, so one
                # sub-mesh covers them all; the quality benchmark draws one material per object.
                [SubMesh(0, mesh.triangle_count * factor * 3, mesh.submeshes[0].material if mesh.submeshes else 0)],
                mesh.materials)


def mikktspace_tangents(positions: np.ndarray, normals: np.ndarray, uvs: np.ndarray,
                        indices: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tangents as MikkTSpace builds them, for models whose files have none (the glTF
    specification asks for MikkTSpace, which is what bakers of normal maps use).

    Returns (tangents (V', 4), vertex_of (V',), indices (3T,)): a vertex shared by triangles
    whose UVs are mirrored against each other (a UV seam of a symmetric model) needs two
    tangent frames, so it is split; `vertex_of` names the original vertex of each output
    vertex (the others keep their place, the copies follow their original).

    The rules MikkTSpace follows, and this does:
    - a triangle's tangent is the unit direction of increasing u, dP/du; its orientation is
      the sign of its UV area (preserving or mirroring);
    - at each corner that tangent is projected into the plane of the vertex normal and
      weighted by the corner's angle, measured between the two edges projected the same way;
    - a vertex's corners are summed per orientation, each sum normalised; w = +1 for
      orientation-preserving groups, -1 for mirrored ones (bitangent = w * cross(N, T)).
    Where this differs from mikktspace.c (no copy of it is used): corners are grouped per
    vertex and orientation, where MikkTSpace also separates same-orientation triangles around
    a vertex that no shared edge connects (a bow-tie vertex); triangles with no UV area add
    nothing (MikkTSpace gives them their neighbours' frames, as this does through the shared
    vertex); and a vertex left with no tangent gets any unit vector perpendicular to its normal.
    """
    positions = np.asarray(positions, np.float64)
    normals = _normalise(np.asarray(normals, np.float64), np.array([0.0, 1.0, 0.0]))
    uvs = np.asarray(uvs, np.float64)
    tri = np.asarray(indices, np.int64).reshape(-1, 3)
    count = len(positions)
    p0, p1, p2 = positions[tri[:, 0]], positions[tri[:, 1]], positions[tri[:, 2]]
    t0, t1, t2 = uvs[tri[:, 0]], uvs[tri[:, 1]], uvs[tri[:, 2]]
    d1, d2, t21, t31 = p1 - p0, p2 - p0, t1 - t0, t2 - t0
    area = t21[:, 0] * t31[:, 1] - t21[:, 1] * t31[:, 0]  # twice the signed UV area
    preserving = area > 0.0
    has_area = np.abs(area) > 1e-20
    face_tangent = (t31[:, 1:2] * d1 - t21[:, 1:2] * d2) * np.where(preserving, 1.0, -1.0)[:, None]
    face_tangent = _normalise(face_tangent, np.array([0.0, 0.0, 0.0]))

    corner_vertex = tri.ravel()
    corner_face = np.repeat(np.arange(len(tri)), 3)
    corner_next = tri[:, [1, 2, 0]].ravel()
    corner_prev = tri[:, [2, 0, 1]].ravel()
    n = normals[corner_vertex]
    projected = _project(face_tangent[corner_face], n)
    edge_a = _normalise(_project(positions[corner_next] - positions[corner_vertex], n), np.zeros(3))
    edge_b = _normalise(_project(positions[corner_prev] - positions[corner_vertex], n), np.zeros(3))
    angle = np.arccos(np.clip(np.einsum("ij,ij->i", edge_a, edge_b), -1.0, 1.0))
    weight = np.where(has_area[corner_face], angle, 0.0)

    # Each vertex keeps one group (the orientation most of its weighted corners have) in
    # its own place; the other orientation, where present, becomes a copy.
    corner_orient = preserving[corner_face].astype(np.int64)
    votes = np.zeros((count, 2))
    np.add.at(votes, (corner_vertex, corner_orient), np.where(has_area[corner_face], 1.0, 0.0))
    main_orient = (votes[:, 1] >= votes[:, 0]).astype(np.int64)
    orient = np.where(has_area[corner_face], corner_orient, main_orient[corner_vertex])
    is_copy = orient != main_orient[corner_vertex]
    copy_vertices, copy_of_corner = np.unique(corner_vertex[is_copy], return_inverse=True)
    corner_group = corner_vertex.copy()
    corner_group[is_copy] = count + copy_of_corner.ravel()
    vertex_of = np.concatenate([np.arange(count), copy_vertices])
    group_orient = np.concatenate([main_orient, 1 - main_orient[copy_vertices]])

    sums = np.zeros((len(vertex_of), 3))
    np.add.at(sums, corner_group, projected * weight[:, None])
    group_normals = normals[vertex_of]
    helper = np.where(np.abs(group_normals[:, 0:1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    fallback = _normalise(np.cross(group_normals, helper), np.array([1.0, 0.0, 0.0]))
    length = np.linalg.norm(sums, axis=1, keepdims=True)
    tangents = np.where(length > 1e-12, sums / np.where(length > 1e-12, length, 1.0), fallback)
    handedness = np.where(group_orient == 1, 1.0, -1.0)[:, None]
    return (np.hstack([tangents, handedness]).astype(np.float32), vertex_of,
            corner_group.astype(np.int64))


def _project(vectors: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """`vectors` with their component along the (unit) normals removed."""
    return vectors - normals * np.einsum("ij,ij->i", vectors, normals)[:, None]


def connected_labels(count: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected components of nodes 0 .. count - 1 joined by the edges a[i]-b[i]: each node's
    label, its component's smallest node. Union-find by hooking and pointer jumping in numpy (a
    few passes even for a million nodes); a node on no edge is its own component."""
    parent = np.arange(count)
    a, b = np.asarray(a, np.int64), np.asarray(b, np.int64)
    while True:
        root_a, root_b = parent[a], parent[b]
        if np.array_equal(root_a, root_b):
            return parent
        np.minimum.at(parent, np.maximum(root_a, root_b), np.minimum(root_a, root_b))
        while True:
            jumped = parent[parent]
            if np.array_equal(jumped, parent):
                break
            parent = jumped
