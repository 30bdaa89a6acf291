"""Which way a mesh faces: the invariants a golden image cannot be trusted to keep.

A mesh whose normals and winding are both turned inwards lights plausibly (the two agree), so
an image of it can be approved by eye; back-face culling then removes the near side and shows
the inside of the far side. These checks catch that from the data alone:

- winding: each triangle's counter-clockwise face normal agrees with its stored vertex normals;
- volume: each connected part of the mesh encloses a positive signed volume. For a closed part
  that is the divergence theorem exactly. For an open part (a wall without its bottom face, a
  tube) it is measured about the part's centroid: the missing faces would add cones of positive
  volume for an outward surface around it, so an outward open part still comes out positive
  and an inside-out one negative. A flat part (a plane) has no inside; its facing is its
  mean face normal.

Pure numpy, no GL: used by the tests and by `tessera inspect` on models users bring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tessera.scene.mesh import Mesh
from tessera.scene.mesh_ops import connected_labels

WELD_TOLERANCE = 1e-5  # of the mesh's bounding-box diagonal: seams split vertices, not positions
FLAT_TOLERANCE = 1e-4  # a part whose thickness is below this share of its size is flat


@dataclass(frozen=True)
class Part:
    """One connected part of a mesh (triangles sharing welded positions)."""

    triangles: int
    closed: bool  # every edge is shared by exactly two triangles, in opposite directions
    flat: bool
    volume: float  # signed, about the part's centroid (exact for closed parts)
    facing: tuple[float, float, float]  # the area-weighted mean face normal, unit length (flat parts)

    @property
    def outward(self) -> bool | None:
        """True or False where the part has an inside; None for a flat part (check `facing`)."""
        return None if self.flat else self.volume > 0.0


def face_normals(mesh: Mesh) -> np.ndarray:
    """The counter-clockwise cross product of each triangle, length = twice its area."""
    p = mesh.positions.astype(np.float64)[mesh.indices.reshape(-1, 3)]
    return np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])


def winding_disagreements(mesh: Mesh) -> int:
    """Triangles (with an area) whose winding points against the sum of their vertex normals."""
    faces = face_normals(mesh)
    stored = mesh.normals.astype(np.float64)[mesh.indices.reshape(-1, 3)].sum(axis=1)
    areas = np.linalg.norm(faces, axis=1)
    significant = areas > 1e-12 * max(float(_diagonal(mesh)) ** 2, 1e-30)
    return int(np.count_nonzero(significant & (np.einsum("ij,ij->i", faces, stored) <= 0.0)))


def parts(mesh: Mesh) -> list[Part]:
    """The mesh's connected parts, largest first."""
    if mesh.triangle_count == 0:
        return []
    corners = welded_corners(mesh)
    labels = _triangle_components(corners)
    positions = mesh.positions.astype(np.float64)[mesh.indices.reshape(-1, 3)]
    found = [_part(positions[labels == label], corners[labels == label]) for label in np.unique(labels)]
    return sorted(found, key=lambda part: -part.triangles)


def welded_corners(mesh: Mesh) -> np.ndarray:
    """(T, 3) ids of each triangle's corners, equal where positions are equal (UV and normal
    seams duplicate vertices; the surface is still one)."""
    grid = max(float(_diagonal(mesh)) * WELD_TOLERANCE, 1e-12)
    keys = np.round(mesh.positions.astype(np.float64) / grid).astype(np.int64)
    _, ids = np.unique(keys, axis=0, return_inverse=True)
    return ids.reshape(-1)[mesh.indices.reshape(-1, 3)]


def _diagonal(mesh: Mesh) -> float:
    low, high = mesh.bounds()
    return float(np.linalg.norm(np.asarray(high, np.float64) - np.asarray(low, np.float64)))


def _triangle_components(corners: np.ndarray) -> np.ndarray:
    """A component label per triangle: triangles sharing a corner id are one component."""
    edges = np.concatenate([corners[:, [0, 1]], corners[:, [1, 2]]])
    return connected_labels(int(corners.max()) + 1, edges[:, 0], edges[:, 1])[corners[:, 0]]


def _part(positions: np.ndarray, corners: np.ndarray) -> Part:
    faces = np.cross(positions[:, 1] - positions[:, 0], positions[:, 2] - positions[:, 0])
    centroid = positions.reshape(-1, 3).mean(axis=0)
    p = positions - centroid
    volume = float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)
    total = faces.sum(axis=0)
    facing = total / max(float(np.linalg.norm(total)), 1e-30)
    size = max(float(np.linalg.norm(np.ptp(positions.reshape(-1, 3), axis=0))), 1e-30)
    # A closed solid's face normals sum to ~0: no plane to measure against, so not flat.
    thickness = float(np.abs(p.reshape(-1, 3) @ facing).max()) if np.linalg.norm(total) > 0 else size
    no_area = float(np.linalg.norm(faces, axis=1).sum()) <= 1e-12 * size * size  # slivers only
    flat = no_area or thickness <= FLAT_TOLERANCE * size
    return Part(len(corners), _closed(corners), flat, volume, tuple(float(v) for v in facing))


def _closed(corners: np.ndarray) -> bool:
    """Every directed edge once, and its reverse once: closed and consistently wound.
    Triangles with two corners welded together (a sphere's poles) have no area and no say."""
    corners = corners[(corners[:, 0] != corners[:, 1]) & (corners[:, 1] != corners[:, 2]) & (corners[:, 2] != corners[:, 0])]
    if len(corners) == 0:
        return False  # nothing but slivers: no surface to close
    directed = np.concatenate([corners[:, [0, 1]], corners[:, [1, 2]], corners[:, [2, 0]]])
    n = int(corners.max()) + 1
    forward = np.sort(directed[:, 0] * n + directed[:, 1])
    backward = np.sort(directed[:, 1] * n + directed[:, 0])
    return bool(np.all(forward[1:] != forward[:-1]) and np.array_equal(forward, backward))


def summary(mesh: Mesh) -> str:
    """One line for `tessera inspect`: outward, or what is wrong and where."""
    found = parts(mesh)
    if not found:
        return "no triangles"
    wrong_winding = winding_disagreements(mesh)
    inside_out = sum(part.outward is False for part in found)
    problems = []
    if wrong_winding:
        problems.append(f"{wrong_winding} of {mesh.triangle_count} triangles wound against their normals")
    if inside_out:
        problems.append(f"{inside_out} of {len(found)} parts inside-out (negative volume)")
    counts = f"{len(found)} part{'s' if len(found) != 1 else ''}: {sum(p.closed for p in found)} closed, " \
             f"{sum(p.flat for p in found)} flat"
    return ("; ".join(problems) or "winding agrees with the normals, no part inside-out") + f" ({counts})"
