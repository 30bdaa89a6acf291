"""Fewer triangles for draws that neither tessellate nor march: flat regions as fans.

llvmpipe runs the whole fragment shader for every triangle that touches a 4x4 pixel block,
masked (benchmarks/README.md, "llvmpipe shades whole 4x4 blocks per triangle"), so a surface
cut into a grid pays for its cells' edges: a full-screen quad in 40 x 22 px cells costs 1.40
shader runs a pixel. Meshes are often gridded for reasons of their own (the default scene's
floor and walls for the displacement's patches; a modeller's quads), so where a draw does not
need the grid, a second index list draws the same surface with as few triangles as it takes.

`coarse_triangles` finds maximal edge-connected sets of coplanar triangles over which every
vertex attribute (position, normal, tangent frame, UVs, colours) is one affine function of the
point in the plane -- each vertex checked against the least-squares fit, at a tight tolerance --
and, where the set's union is convex and hole-free (its area is its convex hull's), draws it
as a fan over the hull's corners. Anything else is kept as it was. Interpolating an affine
attribute over the fan gives what it gave over the grid, up to rounding.

Not merged on purpose: sets that are not convex (an L-shaped floor, a wall with a window) --
splitting them into convex pieces would add T-junctions inside the surface for a small gain.
A merged set's neighbours in the same mesh (another face of a box, another sub-mesh) meet it
on its hull's edges; a set is merged only where none of them keeps a vertex the fan leaves out
(`coarse_ranges`), so no T-junction is made and the mesh stays as watertight as it was.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tessera.scene.mesh_ops import connected_labels

# How far (relative to the part's size) a vertex may lie off the plane or the affine fit.
PLANE_TOLERANCE = 1e-5
ATTRIBUTE_TOLERANCE = 1e-4  # absolute, on unit normals and tangents; scaled by range for UVs/colours
AREA_TOLERANCE = 1e-5  # relative: union area against the hull's


def coarse_triangles(positions: np.ndarray, attributes: np.ndarray, indices: np.ndarray) -> np.ndarray:
    """The triangles `indices` ((3T,) of one drawn range) with every flat, affine, convex,
    hole-free connected set replaced by a fan over its hull's corners; (3T',) uint32, T' <= T.
    `attributes` (N, A): every per-vertex value the draws interpolate, positions excepted.
    `coarse_ranges` for several ranges of one mesh at once."""
    return coarse_ranges(positions, attributes, indices, [(0, len(indices))])[0]


def coarse_ranges(positions: np.ndarray, attributes: np.ndarray, indices: np.ndarray,
                  ranges: list[tuple[int, int]]) -> list[np.ndarray]:
    """`coarse_triangles` of each (first, count) range of `indices` (a mesh's sub-meshes: a set
    never spans two, they are drawn apart), crack-free across all of them: a set becomes a fan
    only where no triangle drawn with the mesh afterwards, in any range, has a corner where the
    fan leaves a vertex out. Such a neighbour would meet the fan's long edge at a point inside
    it (a T-junction), and rasterisation is watertight only along edges both sides share: the
    background would show through in single pixels along it. Where two merged sets meet, both
    leave their shared edge's middle vertices out, so neighbouring box faces still merge; a set
    next to one that cannot (a non-affine strip, an L) keeps its grid, and so may the sets that
    keeping it touches in turn (repeated until nothing changes).

    Each set is written where its first triangle was, its triangles' order kept otherwise, so a
    part's draw order (which decides equal-depth pixels) changes as little as it can."""
    p = np.asarray(positions, np.float64)
    values = np.asarray(attributes, np.float64).reshape(len(p), -1)
    # vertices at one point (split by a seam or a sub-mesh border) are one corner for cracks
    place_of = np.unique(np.asarray(positions), axis=0, return_inverse=True)[1].reshape(-1)
    plans = [_range_sets(p, values, np.asarray(indices[first:first + count], np.int64).reshape(-1, 3), place_of)
             for first, count in ranges]
    fans = [fan for plan in plans for fan in plan[1]]
    while True:
        in_use = np.zeros(len(p) and place_of.max() + 1, np.int64)
        for tri, range_fans in plans:
            merged = np.zeros(len(tri), bool)
            for fan in range_fans:
                if fan.merged:
                    merged[fan.members] = True
                    np.add.at(in_use, place_of[fan.triangles.ravel()], 1)
            np.add.at(in_use, place_of[tri[~merged].ravel()], 1)
        cracking = [fan for fan in fans if fan.merged and in_use[fan.left_out].any()]
        if not cracking:
            break
        for fan in cracking:
            fan.merged = False
    return [_written(tri, [fan for fan in range_fans if fan.merged]) for tri, range_fans in plans]


@dataclass
class _Fan:
    """One flat set of a range: its triangles' rows, the fan replacing them, and the points the
    fan leaves out (indices into the mesh's distinct positions: none is a corner of the fan)."""

    members: np.ndarray
    triangles: np.ndarray
    left_out: np.ndarray
    merged: bool = True


def _range_sets(p: np.ndarray, values: np.ndarray, tri: np.ndarray, place_of: np.ndarray) -> tuple[np.ndarray, list[_Fan]]:
    """A range's triangles and the fans its flat sets could become (fewer triangles each)."""
    if len(tri) < 3:
        return tri, []
    scale = max(float(np.ptp(p[tri.ravel()], axis=0).max()), 1e-30)
    tolerance = _attribute_tolerance(values[tri.ravel()])
    labels = _flat_sets(p, values, tri, scale, tolerance)
    # sets of three or more triangles (fewer cannot get fewer), each its members in order
    roots, sizes = np.unique(labels, return_counts=True)
    chosen = np.flatnonzero(np.isin(labels, roots[sizes >= 3]))
    order = chosen[np.argsort(labels[chosen], kind="stable")]
    starts = np.flatnonzero(np.r_[True, np.diff(labels[order]) != 0])
    fans = []
    for members in (np.split(order, starts[1:]) if len(order) else []):
        fan = _fan(p, values, tri[members], scale, tolerance)
        if fan is not None and len(fan) < len(members):
            fans.append(_Fan(members, fan, np.setdiff1d(place_of[tri[members]], place_of[fan])))
    return tri, fans


def _written(tri: np.ndarray, fans: list[_Fan]) -> np.ndarray:
    """The range's indices with each merged set's triangles replaced by its fan, written where
    the set's first triangle was."""
    if not fans:
        return tri.astype(np.uint32).ravel()
    merged = np.zeros(len(tri), bool)
    for fan in fans:
        merged[fan.members] = True
    kept = np.flatnonzero(~merged)
    pieces = [tri[kept]] + [fan.triangles for fan in fans]
    # each triangle sorted by where it is written: a kept one at its own place, a fan at its set's first
    place = np.concatenate([kept] + [np.full(len(fan.triangles), fan.members[0]) for fan in fans])
    return np.concatenate(pieces)[np.argsort(place, kind="stable")].astype(np.uint32).ravel()


def _attribute_tolerance(values: np.ndarray) -> np.ndarray:
    """Per attribute column: ATTRIBUTE_TOLERANCE times its range (at least 1: unit vectors)."""
    if values.shape[1] == 0:
        return np.zeros(0)
    return ATTRIBUTE_TOLERANCE * np.maximum(np.ptp(values, axis=0), 1.0)


def _flat_sets(p: np.ndarray, values: np.ndarray, tri: np.ndarray, scale: float, tolerance: np.ndarray) -> np.ndarray:
    """Per triangle, a label shared by the triangles it reaches across edges whose two sides
    lie in one plane with one affine attribute map (each side's far vertex on the other's)."""
    edges = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    owner = np.tile(np.arange(len(tri)), 3)
    far = np.concatenate([tri[:, 2], tri[:, 0], tri[:, 1]])  # the vertex opposite each edge
    key = np.sort(edges, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    key, owner, far = key[order], owner[order], far[order]
    same = np.all(key[1:] == key[:-1], axis=1)  # consecutive half-edges of one edge (manifold pairs)
    a, b = owner[:-1][same], owner[1:][same]
    fa, fb = far[:-1][same], far[1:][same]
    # Only edges whose two faces are parallel can join: a cheap test first (a curved mesh has few)
    faces = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    faces /= np.maximum(np.linalg.norm(faces, axis=1, keepdims=True), 1e-300)
    parallel = np.einsum("ij,ij->i", faces[a], faces[b]) > 1.0 - 1e-6
    a, b, fa, fb = a[parallel], b[parallel], fa[parallel], fb[parallel]
    fits = _on_fit(p, values, tri[a], fb, scale, tolerance) & _on_fit(p, values, tri[b], fa, scale, tolerance)
    return connected_labels(len(tri), a[fits], b[fits])


def _on_fit(p: np.ndarray, values: np.ndarray, tri: np.ndarray, vertex: np.ndarray, scale: float,
            tolerance: np.ndarray) -> np.ndarray:
    """Whether each `vertex` lies in its triangle's plane with the attributes the triangle's
    affine map gives there (degenerate triangles never fit)."""
    p0, e1, e2 = p[tri[:, 0]], p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
    normal = np.cross(e1, e2)
    length = np.linalg.norm(normal, axis=1)
    good = length > 1e-12 * scale * scale
    unit = normal / np.maximum(length, 1e-300)[:, None]
    q = p[vertex] - p0
    off_plane = np.abs(np.einsum("ij,ij->i", q, unit))
    g11, g12, g22 = (np.einsum("ij,ij->i", e1, e1), np.einsum("ij,ij->i", e1, e2), np.einsum("ij,ij->i", e2, e2))
    r1, r2 = np.einsum("ij,ij->i", q, e1), np.einsum("ij,ij->i", q, e2)
    det = np.where(good, g11 * g22 - g12 * g12, 1.0)
    s, t = (g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det
    v0 = values[tri[:, 0]]
    predicted = v0 + s[:, None] * (values[tri[:, 1]] - v0) + t[:, None] * (values[tri[:, 2]] - v0)
    close = np.all(np.abs(predicted - values[vertex]) <= tolerance, axis=1)
    return good & (off_plane <= PLANE_TOLERANCE * scale) & close


def _fan(p: np.ndarray, values: np.ndarray, tri: np.ndarray, scale: float, tolerance: np.ndarray):
    """The set's triangles as a fan over its hull's corners, wound as they were, or None where
    a vertex is off the set's one plane or one affine fit, or the union is not its hull."""
    used = np.unique(tri)
    e1, e2 = p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]
    normal = np.cross(e1, e2).sum(axis=0)
    if np.linalg.norm(normal) <= 0.0:
        return None
    normal /= np.linalg.norm(normal)
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    origin = p[used].mean(axis=0)
    local = p[used] - origin
    plane = np.stack([local @ u, local @ v], axis=1)
    if np.abs(local @ normal).max() > PLANE_TOLERANCE * scale:
        return None
    design = np.column_stack([plane, np.ones(len(used))])
    fit, *_ = np.linalg.lstsq(design, values[used], rcond=None)
    if values.shape[1] and np.any(np.abs(design @ fit - values[used]) > tolerance):
        return None
    hull = _convex_hull(plane, scale)
    area = 0.5 * np.abs(np.cross(e1, e2) @ normal).sum()
    hull_area = _polygon_area(plane[hull])
    if len(hull) < 3 or abs(area - hull_area) > AREA_TOLERANCE * hull_area:
        return None
    corners = used[hull]  # counter-clockwise about `normal` (u, v, normal is right-handed)
    return np.column_stack([np.full(len(corners) - 2, corners[0]), corners[1:-1], corners[2:]])


def _convex_hull(points: np.ndarray, scale: float) -> np.ndarray:
    """Indices of the 2D hull's corners, counter-clockwise, points on its edges left out
    (monotone chain)."""
    order = np.lexsort((points[:, 1], points[:, 0])).tolist()
    xy = points.tolist()
    eps = PLANE_TOLERANCE * scale * scale

    def chain(sequence):
        kept: list[int] = []
        for i in sequence:
            x, y = xy[i]
            while len(kept) >= 2:
                (ox, oy), (ax, ay) = xy[kept[-2]], xy[kept[-1]]
                if (ax - ox) * (y - oy) - (ay - oy) * (x - ox) > eps:
                    break
                kept.pop()
            kept.append(i)
        return kept

    lower, upper = chain(order), chain(order[::-1])
    return np.array(lower[:-1] + upper[:-1], np.int64)


def _polygon_area(corners: np.ndarray) -> float:
    x, y = corners[:, 0], corners[:, 1]
    return 0.5 * float(abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
