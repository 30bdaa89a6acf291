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
