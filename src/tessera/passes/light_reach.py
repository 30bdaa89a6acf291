"""Where local lights reach, so the lit pass compiles each draw without the lights that cannot
reach its geometry (the point and spot lights: passes/local_lights.py; drawn by gpu_scene).

llvmpipe runs every instruction of a program at least once per SIMD group, masked or not: a
light's code (its arithmetic, its shadow set-up) costs every group it is in, however few of the
group's pixels it lights, and a loop or an `if` saves nothing (benchmarks/README.md, "loops on
llvmpipe"). Work is skipped only where it is not in the program. So the lights' reach is
decided per piece of geometry on the CPU -- each cluster of a part's triangles (scene/clusters.py)
against each light's volume -- and each piece is drawn by a program variant holding only the
lights that may reach it (`#define`s per kind: a bit per light), none where none does.

The test is conservative: a light is left out only where its volume (a point light's sphere of
its range, a spot's range and cone) misses the piece's box, grown by the displacement the piece
may move by and by REACH_SLACK; a pixel never loses light it would have had (tests/gl: culled
images equal unculled ones). A technique whose lights reach a bounded volume says so by
returning a `Reach` from `Technique.light_reach`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

# Each light's volume grown by this share of its range (and by REACH_EPSILON): a fragment at a
# cluster's edge may be shaded a little outside its triangle (multisampling evaluates at the
# pixel centre), and float32 on the GPU rounds where float64 here does not.
REACH_SLACK = 0.02
REACH_EPSILON = 1e-3
# Where a marched view ray meets a displaced cluster more nearly edge-on than this, it may
# travel anywhere: every light stays in (marched_depth).
MAX_MARCH_ANGLE = np.radians(88.0)


@dataclass(frozen=True)
class Reach:
    """One technique's lights, as the lit pass may leave them out of a draw."""

    define: str  # bit i: light i may reach the draw's geometry ("POINT_LIGHT_REACH")
    shadow_define: str  # the same bits for the lights with a shadow map ("POINT_SHADOW_REACH")
    count: int  # lights in use
    shadowed: int  # bit i: light i has a shadow map
    key: tuple  # what decides `reaches` (the lights' volumes), for caching its answers
    # (lows (N, 3), highs (N, 3)) world boxes -> (N, count) bool: the light may reach the box
    reaches: Callable[[np.ndarray, np.ndarray], np.ndarray] = field(compare=False, repr=False)

    @property
    def every(self) -> int:
        return (1 << self.count) - 1


@dataclass(frozen=True)
class LightReach:
    """Every bounded technique's reach in one integer code per piece of geometry: each
    technique's bits side by side, in their order. A code is a program variant (`defines`)."""

    kinds: tuple[Reach, ...]

    @property
    def key(self) -> tuple:
        return tuple(kind.key for kind in self.kinds)

    @property
    def every(self) -> int:
        """The code of a piece every light may reach: today's program, no define."""
        return self.code([kind.every for kind in self.kinds])

    def code(self, masks) -> int:
        code, shift = 0, 0
        for kind, mask in zip(self.kinds, masks):
            code |= int(mask) << shift
            shift += kind.count
        return code

    def masks(self, code: int) -> list[int]:
        masks, shift = [], 0
        for kind in self.kinds:
            masks.append((code >> shift) & kind.every)
            shift += kind.count
        return masks

    def codes(self, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
        """(N,) int64: the code of each box."""
        codes = np.zeros(len(lows), np.int64)
        shift = 0
        for kind in self.kinds:
            reached = np.asarray(kind.reaches(lows, highs), bool).reshape(len(lows), kind.count)
            codes |= (reached.astype(np.int64) << (np.arange(kind.count, dtype=np.int64) + shift)).sum(axis=1)
            shift += kind.count
        return codes

    def defines(self, code: int) -> dict:
        """The `#define`s of a code's program: only for a kind some of whose lights are left
        out (where all reach, the program is the one drawn without culling)."""
        defines = {}
        for kind, mask in zip(self.kinds, self.masks(code)):
            if mask != kind.every:
                defines[kind.define] = mask
                defines[kind.shadow_define] = mask & kind.shadowed
        return defines


def light_reach(techniques, frame) -> LightReach | None:
    """The reach of the techniques' bounded lights this frame, or None where none has any."""
    kinds = tuple(r for r in (t.light_reach(frame) for t in techniques) if r is not None and r.count > 0)
    return LightReach(kinds) if kinds else None


def slack(ranges: np.ndarray) -> np.ndarray:
    return np.asarray(ranges, np.float64) * REACH_SLACK + REACH_EPSILON


def spheres_meet_boxes(centres: np.ndarray, radii: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
    """(N boxes, L spheres) bool: sphere l (grown by its slack) meets box n -- the box's point
    nearest the centre is within the radius."""
    centres = np.asarray(centres, np.float64).reshape(1, -1, 3)
    nearest = np.clip(centres, lows[:, None, :], highs[:, None, :])
    distance = np.linalg.norm(nearest - centres, axis=2)
    radii = np.asarray(radii, np.float64)
    return ~(distance > radii + slack(radii))  # NaN (a degenerate light) reaches: conservative


def cones_meet_boxes(apexes: np.ndarray, axes: np.ndarray, half_angles: np.ndarray, ranges: np.ndarray,
                     lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
    """(N boxes, L cones) bool: cone l (apex, unit axis, half angle in radians; grown by its
    slack) meets one of the bounding spheres of box n's pieces (CONE_PIECES: a long flat
    cluster's one sphere would be several times too wide)."""
    pieces_low, pieces_high = _box_pieces(lows, highs)  # (N, P, 3)
    n, p = pieces_low.shape[:2]
    met = _cones_meet_spheres(apexes, axes, half_angles, ranges, pieces_low.reshape(-1, 3), pieces_high.reshape(-1, 3))
    return met.reshape(n, p, -1).any(axis=1)


CONE_PIECES = (4, 2, 1)  # a box cut in pieces for the cone test: along its longest, middle, shortest axis


def _box_pieces(lows: np.ndarray, highs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(N, P, 3) lows and highs of each box cut CONE_PIECES ways along its axes by length."""
    extents = highs - lows
    order = np.argsort(-extents, axis=1)  # per box: its axes from longest to shortest
    pattern = np.array([(i, j, k) for i in range(CONE_PIECES[0]) for j in range(CONE_PIECES[1])
                        for k in range(CONE_PIECES[2])], np.float64)  # piece indices along the sorted axes
    index = np.empty((len(lows), len(pattern), 3))
    np.put_along_axis(index, np.broadcast_to(order[:, None, :], index.shape), np.broadcast_to(pattern, index.shape),
                      axis=2)
    cuts = np.empty_like(extents)
    np.put_along_axis(cuts, order, np.broadcast_to(np.array(CONE_PIECES, np.float64), extents.shape), axis=1)
    step = (extents / cuts)[:, None, :]
    low = lows[:, None, :] + index * step
    return low, low + step


def _cones_meet_spheres(apexes, axes, half_angles, ranges, lows, highs) -> np.ndarray:
    """(N, L): cone l (grown by its slack) meets box n's bounding sphere. The sphere's distance
    to the cone, in the plane of the axis and its centre at (a along the axis, b off it): 0
    inside (a >= |c| cos t); else to the cone's side, b cos(t) - a sin(t), where the centre
    projects onto the side's ray, or to the apex."""
    centres = (lows + highs)[:, None, :] * 0.5
    radius = np.linalg.norm(highs - lows, axis=1)[:, None] * 0.5
    offset = centres - np.asarray(apexes, np.float64)[None]
    along = np.einsum("nlk,lk->nl", offset, np.asarray(axes, np.float64))
    length = np.linalg.norm(offset, axis=2)
    off_axis = np.sqrt(np.maximum(length * length - along * along, 0.0))
    cos_t, sin_t = np.cos(half_angles)[None], np.sin(half_angles)[None]
    to_side = off_axis * cos_t - along * sin_t
    distance = np.where(along * cos_t + off_axis * sin_t >= 0.0, to_side, length)
    distance = np.where(along >= length * cos_t, 0.0, distance)
    return ~(distance > radius + slack(ranges)[None])  # NaN (a degenerate light) reaches: conservative


def marched_depth(lows: np.ndarray, highs: np.ndarray, normals: np.ndarray, spreads: np.ndarray, eye,
                  depth: np.ndarray) -> np.ndarray:
    """(N,) how far from its box a displaced cluster's shaded point may lie where the lit pass
    marches the height field (displacement/parallax.glsl): the hit is on the view ray inside
    the slab of thickness `depth` in the surface's own frame, so up to depth / cos(angle between
    the ray and the normal) from where the ray entered it -- metres at a grazing view of a
    centimetres-deep floor, which the depth alone does not cover. The angle's bound: the
    widest one between the eye's rays to the box's corners and the cluster's mean normal, plus
    the spread of its normals. Infinite where the eye sees the slab edge-on (the box straddles
    the plane through the eye, or the bound reaches MAX_MARCH_ANGLE)."""
    picks = np.array([(i, j, k) for i in (0, 1) for j in (0, 1) for k in (0, 1)])
    boxes = np.stack([lows, highs], axis=1)  # (N, 2, 3)
    corners = np.stack([boxes[:, picks[:, a], a] for a in range(3)], axis=2)  # (N, 8, 3)
    rays = corners - np.asarray(eye, np.float64)[None, None, :]
    along = np.einsum("nck,nk->nc", rays, normals)
    one_side = (along.min(axis=1) > 0.0) | (along.max(axis=1) < 0.0)
    nearest = np.abs(along).min(axis=1)
    longest = np.linalg.norm(rays, axis=2).max(axis=1)
    angle = np.arccos(np.clip(nearest / np.maximum(longest, 1e-300), 0.0, 1.0)) + spreads
    bounded = one_side & (angle < MAX_MARCH_ANGLE) & (np.linalg.norm(normals, axis=1) > 0.5)
    return np.where(bounded, depth / np.cos(np.minimum(angle, MAX_MARCH_ANGLE)), np.inf)
