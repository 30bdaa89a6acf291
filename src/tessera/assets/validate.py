"""The last gate between an untrusted model file and the GPU.

Every loader ends in `validate_mesh`, so a renderer can trust any `Mesh` it is handed: the
shapes and dtypes match the vertex format, every index points at a vertex, every number is
finite and the whole thing fits a memory budget. A failure names the file and the first
problem found, e.g. ``box.obj: index 9 out of range (8 vertices) in triangle 3``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tessera.errors import TesseraError
from tessera.scene.mesh import Mesh

BYTES_PER_VERTEX = 4 * (3 + 3 + 2 + 4)
BYTES_PER_TRIANGLE = 3 * 4


@dataclass(frozen=True)
class MeshBudget:
    """How big a model may be. Loaders check counts against it *before* allocating."""

    max_vertices: int = 20_000_000
    max_triangles: int = 60_000_000
    max_bytes: int = 2 * 1024**3
    # Placing one instance costs ~100 us whatever its size, so a file that instances a tiny
    # mesh millions of times would stay inside the vertex budget yet take minutes.
    max_instances: int = 20_000

    def check_instances(self, source: str, instances: int) -> None:
        if instances > self.max_instances:
            raise TesseraError(source, f"more than {self.max_instances} mesh instances")

    def check_counts(self, source: str, vertices: int, triangles: int) -> None:
        """Refuse counts over the budget, whether declared by a file or already in arrays."""
        if vertices < 0 or triangles < 0:
            raise TesseraError(source, f"negative count ({vertices} vertices, {triangles} triangles)")
        if vertices > self.max_vertices:
            raise TesseraError(source, f"{vertices} vertices is over the limit of {self.max_vertices}")
        if triangles > self.max_triangles:
            raise TesseraError(source, f"{triangles} triangles is over the limit of {self.max_triangles}")
        size = vertices * BYTES_PER_VERTEX + triangles * BYTES_PER_TRIANGLE
        if size > self.max_bytes:
            raise TesseraError(source, f"mesh needs {size} bytes, over the limit of {self.max_bytes}")

    def check_bytes(self, source: str, size: int, what: str) -> None:
        if size < 0 or size > self.max_bytes:
            raise TesseraError(source, f"{what} of {size} bytes is over the limit of {self.max_bytes}")


DEFAULT_BUDGET = MeshBudget()

_ARRAYS = (("positions", 3), ("normals", 3), ("uvs", 2), ("tangents", 4))
_OPTIONAL_ARRAYS = (("uvs1", 2), ("colors", 4))  # None where the file has none


def validate_mesh(mesh: Mesh, source: str, budget: MeshBudget | None = None) -> Mesh:
    """Return `mesh` unchanged if it is safe to draw, else raise TesseraError(source, why)."""
    budget = budget or DEFAULT_BUDGET
    if not isinstance(mesh, Mesh):
        raise TesseraError(source, f"not a mesh: {type(mesh).__name__}")
    vertex_count = _check_vertex_arrays(mesh, source)
    indices = _check_index_array(mesh.indices, source)
    budget.check_counts(source, vertex_count, len(indices) // 3)
    _check_indices_in_range(indices, vertex_count, source)
    _check_submeshes(mesh, len(indices), source)
    return mesh


def _check_vertex_arrays(mesh: Mesh, source: str) -> int:
    vertex_count = None
    present = [(n, w) for n, w in _OPTIONAL_ARRAYS if getattr(mesh, n, None) is not None]
    for name, width in _ARRAYS + tuple(present):
        array = getattr(mesh, name)
        if not isinstance(array, np.ndarray):
            raise TesseraError(source, f"{name} is not an array ({type(array).__name__})")
        if array.dtype != np.float32:
            raise TesseraError(source, f"{name} has dtype {array.dtype}, expected float32")
        if array.ndim != 2 or array.shape[1] != width:
            raise TesseraError(source, f"{name} has shape {array.shape}, expected (N, {width})")
        if vertex_count is None:
            vertex_count = array.shape[0]
        elif array.shape[0] != vertex_count:
            raise TesseraError(source, f"{name} has {array.shape[0]} rows but positions has {vertex_count}")
        finite = np.isfinite(array)
        if not finite.all():
            row = int(np.argmin(finite.all(axis=1)))
            raise TesseraError(source, f"non-finite value in {name} of vertex {row}: {array[row].tolist()}")
    return int(vertex_count)


def _check_index_array(indices, source: str) -> np.ndarray:
    if not isinstance(indices, np.ndarray):
        raise TesseraError(source, f"indices is not an array ({type(indices).__name__})")
    if indices.dtype != np.uint32:
        raise TesseraError(source, f"indices have dtype {indices.dtype}, expected uint32")
    if indices.ndim != 1:
        raise TesseraError(source, f"indices have shape {indices.shape}, expected (3T,)")
    if len(indices) % 3:
        raise TesseraError(source, f"{len(indices)} indices is not a whole number of triangles")
    return indices


def _check_indices_in_range(indices: np.ndarray, vertex_count: int, source: str) -> None:
    if len(indices) == 0:
        return
    bad = indices >= vertex_count
    if bad.any():
        first = int(np.argmax(bad))
        raise TesseraError(source, f"index {int(indices[first])} out of range ({vertex_count} vertices) "
                                   f"in triangle {first // 3}")


def _check_submeshes(mesh: Mesh, index_count: int, source: str) -> None:
    material_count = len(mesh.materials)
    for number, sub in enumerate(mesh.submeshes):
        first, count = sub.first, sub.count
        if not all(isinstance(v, (int, np.integer)) for v in (first, count, sub.material)):
            raise TesseraError(source, f"submesh {number} has non-integer fields")
        if first < 0 or count < 0 or first + count > index_count:
            raise TesseraError(source, f"submesh {number} covers indices {first}..{first + count}, "
                                       f"outside the {index_count} indices")
        if first % 3 or count % 3:
            raise TesseraError(source, f"submesh {number} does not start and end on a triangle")
        if material_count and not 0 <= sub.material < material_count:
            raise TesseraError(source, f"submesh {number} uses material {sub.material} "
                                       f"of {material_count}")
