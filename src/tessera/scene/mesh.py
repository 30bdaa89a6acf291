"""The one mesh type every loader and primitive produces.

Convention (all loaders convert to it): right-handed, +Y up, metres, counter-clockwise front
faces, UV origin at the bottom-left (OpenGL: v up, so image row 0 is v = 1), tangents with
handedness in w so that bitangent = w * cross(normal, tangent). Textures are uploaded top row
first; the shaders flip v once where they sample (shaders/common/image_uv.glsl). Normal maps are
"OpenGL" style: green along +v.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class MaterialRef:
    """What a model file says about a material: a name and texture file references."""

    name: str = ""
    albedo: str | None = None
    normal: str | None = None
    height: str | None = None
    base_color: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass
class SubMesh:
    """A run of triangles `indices[first : first + count]` drawn with one material."""

    first: int
    count: int
    material: int = 0


@dataclass
class Mesh:
    name: str
    positions: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32
    uvs: np.ndarray  # (N, 2) float32
    tangents: np.ndarray  # (N, 4) float32, w = handedness (+1 or -1)
    indices: np.ndarray  # (3T,) uint32
    submeshes: list[SubMesh] = field(default_factory=list)
    materials: list[MaterialRef] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.submeshes:
            self.submeshes = [SubMesh(0, int(len(self.indices)), 0)]

    @property
    def vertex_count(self) -> int:
        return int(len(self.positions))

    @property
    def triangle_count(self) -> int:
        return int(len(self.indices) // 3)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        if self.vertex_count == 0:
            zero = np.zeros(3, np.float32)
            return zero, zero
        return self.positions.min(axis=0), self.positions.max(axis=0)

    def interleaved(self) -> np.ndarray:
        """Vertices as one float32 array: position 3, normal 3, uv 2, tangent 4 (48 bytes)."""
        return np.hstack([self.positions, self.normals, self.uvs, self.tangents]).astype(np.float32, copy=False)


VERTEX_FORMAT = "3f 3f 2f 4f"
VERTEX_ATTRIBUTES = ("in_position", "in_normal", "in_uv", "in_tangent")
