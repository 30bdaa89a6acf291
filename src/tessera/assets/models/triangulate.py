"""Polygons -> triangles: a fan where a polygon is convex, ear clipping where it is not.

OBJ and FBX faces can have any number of corners. A fan (0, i, i+1) is right for convex
polygons, which is nearly every face of every file, and is computed for all of them at once
with numpy. A concave polygon (an L, a star, a LightWave letter) folds over itself under a fan:
some triangles lie outside the polygon and face backwards. Those polygons, found by the sign
of each corner's turn about the polygon's Newell normal, are re-triangulated one by one by ear
clipping in the polygon's plane.

Both methods give n - 2 triangles for an n-corner polygon, in the polygon's block of the
output, so `fan_polygon_of_triangle` still tells which polygon a triangle came from.
Ear clipping costs O(n^2) per polygon in Python; a concave polygon of more than
`MAX_EAR_CLIP_CORNERS` corners keeps its fan (a bound on the work an untrusted file can ask for).
"""

from __future__ import annotations

import numpy as np

from tessera.assets.models.common import fan_triangles

MAX_EAR_CLIP_CORNERS = 1024


def triangulate_polygons(corner_positions: np.ndarray, starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Corner numbers (3T,) of the triangles of polygons given as runs of corners.

    `corner_positions` (C, 3) is the position of every corner; polygons of fewer than three
    corners are dropped, as in `fan_triangles`."""
    starts = np.asarray(starts, np.int64)
    sizes = np.asarray(sizes, np.int64)
    triangles = fan_triangles(starts, sizes).reshape(-1, 3)
    concave = concave_polygons(corner_positions, starts, sizes)
    if len(concave) == 0:
        return triangles.ravel()
    kept = sizes >= 3
    block = np.zeros(len(sizes), np.int64)  # first output triangle of every polygon
    block[kept] = np.cumsum(sizes[kept] - 2) - (sizes[kept] - 2)
    for polygon in concave:
        start, size = int(starts[polygon]), int(sizes[polygon])
        if size > MAX_EAR_CLIP_CORNERS:
            continue
        corners = np.arange(start, start + size)
        ears = ear_clip(corner_positions[corners])
        triangles[block[polygon]:block[polygon] + size - 2] = corners[ears]
    return triangles.ravel()


def concave_polygons(corner_positions: np.ndarray, starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Numbers of the polygons (4 corners or more) with a corner turning against the others."""
    candidates = np.nonzero(sizes >= 4)[0]
    if len(candidates) == 0:
        return candidates
    run_sizes = sizes[candidates]
    polygon_of_corner = np.repeat(np.arange(len(candidates)), run_sizes)
    local = np.arange(int(run_sizes.sum())) - np.repeat(np.cumsum(run_sizes) - run_sizes, run_sizes)
    first = np.repeat(starts[candidates], run_sizes)
    size = np.repeat(run_sizes, run_sizes)
    here = corner_positions[first + local].astype(np.float64)
    after = corner_positions[first + (local + 1) % size].astype(np.float64)
    before = corner_positions[first + (local - 1) % size].astype(np.float64)
    normal = np.zeros((len(candidates), 3))
    np.add.at(normal, polygon_of_corner, np.cross(here, after))  # Newell: twice the vector area
    turn = np.einsum("ij,ij->i", np.cross(here - before, after - here), normal[polygon_of_corner])
    # A turn against the polygon's normal (beyond rounding) means a reflex corner.
    scale = np.einsum("ij,ij->i", normal, normal)[polygon_of_corner]
    reflex = turn < -1e-9 * scale
    flagged = np.zeros(len(candidates), bool)
    np.logical_or.at(flagged, polygon_of_corner, reflex)
    return candidates[flagged]


def ear_clip(points: np.ndarray) -> np.ndarray:
    """(n - 2, 3) corner numbers triangulating one simple polygon (n, 3), counter-clockwise
    about its Newell normal like the polygon itself.

    The polygon is projected onto its plane; an ear is a convex corner whose triangle holds no
    other corner; each step cuts one off. A polygon that is not simple (self-touching, or
    degenerate) can leave no ear: then the most convex corner is cut, so the result always has
    n - 2 triangles."""
    flat = _in_plane(points)
    remaining = list(range(len(points)))
    triangles = []
    while len(remaining) > 3:
        count = len(remaining)
        best, best_turn = None, -np.inf
        for position in range(count):
            a, b, c = remaining[position - 1], remaining[position], remaining[(position + 1) % count]
            turn = _cross(flat[a], flat[b], flat[c])
            if turn <= 0.0:
                continue
            if turn > best_turn:
                best, best_turn = position, turn
            if not _holds_a_corner(flat, remaining, a, b, c):
                best = position
                break
        else:
            if best is None:
                best = 0
        a, b, c = remaining[best - 1], remaining[best], remaining[(best + 1) % count]
        triangles.append((a, b, c))
        del remaining[best]
    triangles.append(tuple(remaining))
    return np.array(triangles, np.int64)


def _in_plane(points: np.ndarray) -> np.ndarray:
    """2D coordinates in the polygon's plane, oriented so the polygon runs counter-clockwise."""
    points = np.asarray(points, np.float64)
    normal = np.cross(points, np.roll(points, -1, axis=0)).sum(axis=0)
    length = np.linalg.norm(normal)
    if length < 1e-300:
        normal = np.array([0.0, 0.0, 1.0])
    else:
        normal /= length
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(helper, normal)
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    return np.stack([points @ u, points @ v], axis=1)


def _cross(a, b, c) -> float:
    return float((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]))


def _holds_a_corner(flat, remaining, a, b, c) -> bool:
    """Whether another remaining corner lies in triangle abc (on its edges counts: cutting
    there would make a sliver that overlaps the rest)."""
    pa, pb, pc = flat[a], flat[b], flat[c]
    for index in remaining:
        if index in (a, b, c):
            continue
        p = flat[index]
        if np.array_equal(p, pa) or np.array_equal(p, pb) or np.array_equal(p, pc):
            continue  # a repeated point (a polygon touching itself) does not block the ear
        if _cross(pa, pb, p) >= 0.0 and _cross(pb, pc, p) >= 0.0 and _cross(pc, pa, p) >= 0.0:
            return True
    return False
