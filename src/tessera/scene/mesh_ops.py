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
