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

from tessera.scene.material import EmbeddedImage, SurfaceMaterial


@dataclass(frozen=True)
class FileCamera:
    """A perspective camera a model file places (glTF cameras, FBX cameras), in world space."""

    name: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]  # a point along its view direction
    fov_deg: float  # vertical
    near: float
    far: float | None  # None: infinite (glTF without zfar)


@dataclass(frozen=True)
class FileLight:
    """A punctual light a model file places (KHR_lights_punctual, FBX lights), in world space.
    `kind` is "directional", "point" or "spot"; `range` None means unlimited."""

    name: str
    kind: str
    position: tuple[float, float, float]
    direction: tuple[float, float, float]  # the way the light travels (spot, directional)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float | None = None
    inner_deg: float = 0.0
    outer_deg: float = 45.0
    casts_shadows: bool = True


@dataclass
class SubMesh:
    """A run of triangles `indices[first : first + count]` drawn with one material."""

    first: int
    count: int
    material: int = 0


@dataclass
class SharedGeometry:
    """The vertices of a model whose meshes several nodes place (glTF meshes used by several
    nodes, an FBX mesh instanced): each mesh part once, in its own space (`mesh`, one SubMesh
    per part), and for each SubMesh of the placed mesh the part it draws and the node matrix it
    is drawn with (4x4, column vectors). The GPU uploads these once and draws them instanced;
    everything else reads the placed mesh, which holds the same triangles transformed."""

    mesh: "Mesh"
    submesh_of: list[int]  # per SubMesh of the placed mesh: its part, a SubMesh of `mesh`
    matrices: np.ndarray  # (placed SubMeshes, 4, 4) float64


@dataclass
class Mesh:
    name: str
    positions: np.ndarray  # (N, 3) float32
    normals: np.ndarray  # (N, 3) float32
    uvs: np.ndarray  # (N, 2) float32
    tangents: np.ndarray  # (N, 4) float32, w = handedness (+1 or -1)
    indices: np.ndarray  # (3T,) uint32
    submeshes: list[SubMesh] = field(default_factory=list)
    materials: list[SurfaceMaterial] = field(default_factory=list)
    # Optional attributes, None where no part of the file has them: a second UV set (glTF
    # TEXCOORD_1, bottom-left origin like `uvs`) and linear RGBA vertex colours (COLOR_0).
    uvs1: np.ndarray | None = None  # (N, 2) float32
    colors: np.ndarray | None = None  # (N, 4) float32
    images: dict[str, EmbeddedImage] = field(default_factory=dict)  # the images the file embeds, by name
    # File-level features tessera does not read (extensions, primitive modes), by name.
    unsupported: tuple[str, ...] = ()
    cameras: list[FileCamera] = field(default_factory=list)
    lights: list[FileLight] = field(default_factory=list)
    shared: SharedGeometry | None = field(default=None, repr=False)  # when nodes place parts more than once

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


    def extra_attributes(self) -> np.ndarray | None:
        """The optional attributes as one float32 array (uv1 2, colour 4: 24 bytes a vertex),
        None when the mesh has neither; absent ones are filled with (0, 0) and white."""
        if self.uvs1 is None and self.colors is None:
            return None
        count = self.vertex_count
        uv1 = self.uvs1 if self.uvs1 is not None else np.zeros((count, 2), np.float32)
        colors = self.colors if self.colors is not None else np.ones((count, 4), np.float32)
        return np.hstack([uv1, colors]).astype(np.float32, copy=False)


VERTEX_FORMAT = "3f 3f 2f 4f"
VERTEX_ATTRIBUTES = ("in_position", "in_normal", "in_uv", "in_tangent")
# The optional second buffer (Mesh.extra_attributes): only bound for meshes that have it, so
# the default scene's vertices stay 48 bytes; programs that do not read them skip them.
EXTRA_VERTEX_FORMAT = "2f 4f"
EXTRA_VERTEX_ATTRIBUTES = ("in_uv1", "in_color")
