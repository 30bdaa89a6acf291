"""A mesh's triangles laid out in small spatial clusters, each with its box: what the lit pass
culls local lights by (tessera.gpu_scene, passes/local_lights.py).

On llvmpipe a light's code costs every SIMD group a program reaches, whether or not the light
reaches its pixels (benchmarks/README.md, "loops on llvmpipe"): the only saving is a program
without that light's code. The default scene's floor is one 512-triangle plane that most pixels
see and every light partly reaches, so culling by object would save nothing there; drawn in
clusters a few metres across, the pieces no light reaches get a program without the lights.

Clusters are runs of consecutive triangles in the file's order, not a spatial reordering: the
meshes tessera draws are coherent along it (grids row by row, rings of a column, a cache-
optimised model's strips), and drawing the pieces in that order keeps every pixel where two
triangles of one part meet at equal depth (a capped shaft inside its capital) as it was, so a
culled frame is the unculled one bit for bit. A mesh in random order gets large boxes: culled
less, never wrongly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

CLUSTER_TRIANGLES = 2  # triangles per cluster: one cell of the default floor (0.66 m); pieces merge them (gpu_scene.MAX_PIECES)
MAX_CLUSTERS = 256  # per drawn range: a larger mesh gets larger clusters


@dataclass(frozen=True)
class Clusters:
    """A range of an index buffer as clusters: cluster k is indices `firsts[k] .. firsts[k] +
    counts[k]` (absolute offsets, whole triangles, consecutive), inside the model-space box
    lows[k] .. highs[k] of its vertices."""

    firsts: np.ndarray  # (K,) int64
    counts: np.ndarray  # (K,) int64
    lows: np.ndarray  # (K, 3) float64
    highs: np.ndarray  # (K, 3) float64
    # The mean of its vertex normals (unit; zero where they cancel) and the widest angle
    # (radians) of one of them from it: how far a ray marched through its displacement's slab
    # may travel (gpu_scene.GpuScene.reach_codes).
    normals: np.ndarray | None = None  # (K, 3) float64
    spreads: np.ndarray | None = None  # (K,) float64

    def __len__(self) -> int:
        return len(self.firsts)

    def corners(self) -> np.ndarray:
        """(K, 8, 4) homogeneous corners of each cluster's box, for placing it in the world."""
        x = np.stack([self.lows[:, 0], self.highs[:, 0]], axis=1)
        y = np.stack([self.lows[:, 1], self.highs[:, 1]], axis=1)
        z = np.stack([self.lows[:, 2], self.highs[:, 2]], axis=1)
        picks = np.array([(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)])
        return np.stack([x[:, picks[:, 0]], y[:, picks[:, 1]], z[:, picks[:, 2]], np.ones((len(self), 8))], axis=2)


def cluster_range(positions: np.ndarray, indices: np.ndarray, first: int, count: int,
                  normals: np.ndarray | None = None) -> Clusters:
    """Indices `first .. first + count` as clusters of CLUSTER_TRIANGLES consecutive triangles
    (more where the range would make more than MAX_CLUSTERS)."""
    triangles = np.asarray(indices[first:first + count], np.int64).reshape(-1, 3)
    if len(triangles) == 0:
        return whole_range(positions, indices, first, count, normals)
    size = max(CLUSTER_TRIANGLES, -(-len(triangles) // MAX_CLUSTERS))
    return _clusters(positions, normals, triangles, np.arange(0, len(triangles), size), first)


def whole_range(positions: np.ndarray, indices: np.ndarray, first: int, count: int,
                normals: np.ndarray | None = None) -> Clusters:
    """Indices `first .. first + count` as one cluster."""
    triangles = np.asarray(indices[first:first + count], np.int64).reshape(-1, 3)
    if len(triangles) == 0:
        zero = np.zeros((1, 3))
        return Clusters(np.array([first]), np.array([count]), zero, zero, zero, np.full(1, np.pi))
    return _clusters(positions, normals, triangles, np.array([0]), first)


def _clusters(positions, normals, triangles: np.ndarray, starts: np.ndarray, first: int) -> Clusters:
    """Clusters of `triangles` beginning at triangles `starts` (the last one to the end)."""
    corners = np.asarray(positions, np.float64)[triangles]  # (T, 3, 3)
    lows = np.minimum.reduceat(corners.min(axis=1), starts, axis=0)
    highs = np.maximum.reduceat(corners.max(axis=1), starts, axis=0)
    counts = np.diff(np.append(starts, len(triangles))) * 3
    mean, spread = None, None
    if normals is not None:
        n = np.asarray(normals, np.float64)[triangles]  # (T, 3, 3)
        total = np.add.reduceat(n.sum(axis=1), starts, axis=0)
        length = np.linalg.norm(total, axis=1, keepdims=True)
        mean = np.where(length > 1e-9, total / np.maximum(length, 1e-300), 0.0)
        owner = np.repeat(np.arange(len(starts)), counts // 3)
        unit = n / np.maximum(np.linalg.norm(n, axis=2, keepdims=True), 1e-300)
        cos = np.clip(np.einsum("tck,tk->tc", unit, mean[owner]).min(axis=1), -1.0, 1.0)
        spread = np.minimum.reduceat(cos, starts)
        spread = np.where(length[:, 0] > 1e-9, np.arccos(spread), np.pi)
    return Clusters(first + starts * 3, counts, lows, highs, mean, spread)
