"""What every model format shares: parts in our convention, transforms, welding, merging.

A loader turns its file into `Part`s (one per mesh part and material) already triangulated,
places each with its node's 4x4 world matrix (`LoadedModel.place`), and hands them to
`assemble`, which fills in missing attributes and merges them into one validated `Mesh`.
Parts that several nodes place are completed once and kept once more, unplaced, as the mesh's
`SharedGeometry`, which the GPU uploads once and draws instanced.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tessera.assets.validate import MeshBudget, validate_mesh
from tessera.errors import TesseraError
from tessera.scene.material import EmbeddedImage, SurfaceMaterial
from tessera.scene.mesh import FileCamera, FileLight, Mesh, SharedGeometry, SubMesh
from tessera.scene.mesh_ops import generate_normals, mikktspace_tangents


def read_regular_file(path: Path, limit: int, source: str, what: str) -> bytes:
    """Bytes of a plain file, at most `limit` of them. Devices and pipes are refused: a model
    that names /dev/zero or a FIFO as its buffer must not make us read forever."""
    try:
        # O_NONBLOCK: opening a FIFO must not wait for a writer before we can refuse it.
        descriptor = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(descriptor, "rb") as handle:
            info = os.fstat(handle.fileno())
            if not stat.S_ISREG(info.st_mode):
                raise TesseraError(source, f"{what} {str(path)!r} is not a regular file")
            if info.st_size > limit:
                raise TesseraError(source, f"{what} of {info.st_size} bytes is over the limit of {limit}")
            data = handle.read(limit + 1)
    except OSError as error:
        raise TesseraError(source, f"cannot read {what} ({error.strerror or error})") from None
    if len(data) > limit:
        raise TesseraError(source, f"{what} is over the limit of {limit} bytes")
    return data


@dataclass
class Part:
    """Triangles of one mesh part with one material; attributes None where the file has none."""

    name: str
    positions: np.ndarray  # (V, 3) float64
    indices: np.ndarray  # (3T,) int64
    normals: np.ndarray | None = None  # (V, 3)
    uvs: np.ndarray | None = None  # (V, 2), bottom-left origin
    tangents: np.ndarray | None = None  # (V, 4), w = handedness
    material: int = 0
    uvs1: np.ndarray | None = None  # (V, 2) a second UV set, bottom-left origin
    colors: np.ndarray | None = None  # (V, 4) linear RGBA


@dataclass
class Attributes:
    """Which attributes the *file* provides (before any are generated), for `inspect`."""

    normals: bool = False
    uvs: bool = False
    tangents: bool = False
    uvs1: bool = False
    colors: bool = False

    def add(self, part: Part) -> None:
        self.normals |= part.normals is not None
        self.uvs |= part.uvs is not None
        self.tangents |= part.tangents is not None
        self.uvs1 |= part.uvs1 is not None
        self.colors |= part.colors is not None

    def as_dict(self) -> dict:
        return {"normals": self.normals, "uvs": self.uvs, "tangents": self.tangents, "uvs1": self.uvs1,
                "colors": self.colors}


@dataclass
class LoadedModel:
    """A loader's result before it becomes a Mesh: also what `inspect_model` reports."""

    name: str
    parts: list[Part]
    materials: list[SurfaceMaterial]
    source_meshes: int
    attributes: Attributes = field(default_factory=Attributes)
    details: dict = field(default_factory=dict)
    images: dict[str, EmbeddedImage] = field(default_factory=dict)
    unsupported: list[str] = field(default_factory=list)  # file-level, by name, each once
    cameras: list[FileCamera] = field(default_factory=list)
    lights: list[FileLight] = field(default_factory=list)
    # Where each of `parts` came from: its unplaced part in `unplaced` and the matrix placing it
    # (LoadedModel.place). Loaders that do not place (OBJ) leave them empty.
    unplaced: list[Part] = field(default_factory=list)
    placements: list[tuple[int, np.ndarray]] = field(default_factory=list)

    def place(self, part: Part, matrix: np.ndarray, unplaced_index: int | None = None) -> int:
        """Add `part` placed by `matrix`; `unplaced_index` names the same part placed before
        (returned by the first call). Returns the unplaced part's index."""
        if unplaced_index is None:
            unplaced_index = len(self.unplaced)
            self.unplaced.append(part)
        self.placements.append((unplaced_index, np.asarray(matrix, np.float64)))
        self.parts.append(transform_part(part, matrix))
        return unplaced_index

    @property
    def textures(self) -> list[str]:
        """Every texture the materials name, as the file states it (embedded: for images inside)."""
        return sorted({ref.shown for m in self.materials for ref in m.maps().values()})

    def note_unsupported(self, what: str) -> None:
        if what not in self.unsupported:
            self.unsupported.append(what)


def transform_part(part: Part, matrix: np.ndarray) -> Part:
    """Place a part with a 4x4 matrix (column vectors): normals by the inverse-transpose,
    tangents by the matrix; a mirroring matrix also flips winding and handedness so front
    faces stay counter-clockwise and bitangent = w * cross(N, T) still holds."""
    linear = np.asarray(matrix, np.float64)[:3, :3]
    offset = np.asarray(matrix, np.float64)[:3, 3]
    det = float(np.linalg.det(linear))
    if not np.isfinite(det) or abs(det) < 1e-300:
        return _degenerate(part, matrix)
    positions = part.positions @ linear.T + offset
    normals = tangents = None
    if part.normals is not None:
        normals = _unit(part.normals @ np.linalg.inv(linear))  # (M^-T n) as rows
    if part.tangents is not None:
        xyz = _unit(part.tangents[:, :3] @ linear.T)
        w = part.tangents[:, 3:4] * (1.0 if det > 0 else -1.0)
        tangents = np.hstack([xyz, w])
    indices = part.indices if det > 0 else part.indices.reshape(-1, 3)[:, ::-1].ravel()
    return Part(part.name, positions, indices, normals, part.uvs, tangents, part.material, part.uvs1, part.colors)


def _degenerate(part: Part, matrix: np.ndarray) -> Part:
    """A zero scale collapses the part; keep it (it is legal) but with no stored normals."""
    linear = np.asarray(matrix, np.float64)
    positions = part.positions @ linear[:3, :3].T + linear[:3, 3]
    return Part(part.name, positions, part.indices, None, part.uvs, None, part.material, part.uvs1, part.colors)


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(length > 1e-30, v / np.where(length > 1e-30, length, 1.0), v)


def weld(columns: list[np.ndarray]) -> tuple[list[np.ndarray], np.ndarray]:
    """Merge corners whose attributes are all equal; returns the unique rows (in order of first
    use, so output is deterministic and close to the file's order) and each corner's index.

    Rows are grouped by a 64-bit hash of their bits (sorting uint64 is ~20x faster than
    np.unique(axis=0) on rows) and every row is then compared with its group's first row, so
    a hash collision can never merge different vertices: it falls back to the exact sort."""
    table = np.hstack([np.asarray(c, np.float64).reshape(len(c), -1) for c in columns])
    if len(table) == 0:
        return [c[:0] for c in columns], np.zeros(0, np.int64)
    table = np.ascontiguousarray(np.where(table == 0.0, 0.0, table))  # -0.0 and 0.0: one vertex
    bits = table.view(np.uint64)
    digest = np.full(len(table), 0xCBF29CE484222325, np.uint64)
    with np.errstate(over="ignore"):
        for column in range(bits.shape[1]):
            digest = (digest ^ bits[:, column]) * np.uint64(0x100000001B3)
            digest ^= digest >> np.uint64(29)
    _, first, inverse = np.unique(digest, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    if not np.array_equal(bits[first[inverse]], bits):
        _, first, inverse = np.unique(table, axis=0, return_index=True, return_inverse=True)
        inverse = inverse.ravel()
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    keep = first[order]
    return [np.asarray(c)[keep] for c in columns], rank[inverse]


def assemble(model: LoadedModel, source: str, budget: MeshBudget) -> Mesh:
    """Complete each part's attributes and merge all parts into one validated Mesh."""
    total_vertices = sum(len(p.positions) for p in model.parts)
    total_triangles = sum(len(p.indices) // 3 for p in model.parts)
    budget.check_counts(source, total_vertices, total_triangles)
    materials = model.materials or [SurfaceMaterial(name="default")]
    shared = _shares_parts(model)
    if shared:
        unplaced = [_complete_checked(part, materials, source) for part in model.unplaced]
        completed = [transform_part(unplaced[index], matrix) for index, matrix in model.placements]
    else:
        completed = [_complete_checked(part, materials, source) for part in model.parts]
    submeshes, first, base, index_runs = [], 0, 0, []
    for part in completed:
        index_runs.append((part.indices + base).astype(np.uint32))
        submeshes.append(SubMesh(first, len(part.indices), part.material))
        base += len(part.positions)
        first += len(part.indices)
    merged = {name: _merged(completed, name, width, fill) for name, width, fill in _MERGED}
    with_uv1 = any(p.uvs1 is not None for p in completed)
    with_colors = any(p.colors is not None for p in completed)
    indices = np.concatenate(index_runs) if index_runs else np.zeros(0, np.uint32)
    mesh = Mesh(model.name, merged["positions"], merged["normals"], merged["uvs"], merged["tangents"],
                indices, submeshes or [SubMesh(0, 0, 0)], materials,
                uvs1=merged["uvs1"] if with_uv1 else None, colors=merged["colors"] if with_colors else None,
                images=dict(model.images), unsupported=tuple(model.unsupported), cameras=list(model.cameras),
                lights=list(model.lights))
    if shared:
        mesh.shared = _shared_geometry(model, unplaced, mesh, source, budget)
    return validate_mesh(mesh, source, budget)


def _complete_checked(part: Part, materials: list[SurfaceMaterial], source: str) -> Part:
    _check_part(part, source)
    material = materials[part.material] if 0 <= part.material < len(materials) else None
    return _complete(part, _tangent_uv_set(material))


def _shares_parts(model: LoadedModel) -> bool:
    """Whether nodes place some part more than once, every placement known and invertible (a
    zero scale collapses a part, whose normals must then come from the placed triangles)."""
    if not model.placements or len(model.placements) != len(model.parts):
        return False
    if len({index for index, _ in model.placements}) == len(model.placements):
        return False
    determinants = [abs(float(np.linalg.det(matrix[:3, :3]))) for _, matrix in model.placements]
    return all(np.isfinite(d) and d > 1e-300 for d in determinants)


def _shared_geometry(model: LoadedModel, unplaced: list[Part], placed: Mesh, source: str,
                     budget: MeshBudget) -> SharedGeometry:
    """The unplaced parts merged into a Mesh of their own (one SubMesh each, with the placed
    mesh's materials and images), and per placed SubMesh its part and matrix."""
    geometry_model = LoadedModel(model.name, unplaced, model.materials, model.source_meshes, images=model.images)
    geometry = assemble(geometry_model, source, budget)
    matrices = np.stack([matrix for _, matrix in model.placements]) if model.placements else np.zeros((0, 4, 4))
    assert len(geometry.submeshes) == len(unplaced) and len(placed.submeshes) == len(model.placements)
    return SharedGeometry(geometry, [index for index, _ in model.placements], matrices)


# Merged attributes: (name, width, value for parts without it).
_MERGED = (("positions", 3, 0.0), ("normals", 3, 0.0), ("uvs", 2, 0.0), ("tangents", 4, 0.0),
           ("uvs1", 2, 0.0), ("colors", 4, 1.0))


def _merged(parts: list[Part], name: str, width: int, fill: float) -> np.ndarray:
    columns = [getattr(p, name) if getattr(p, name) is not None else np.full((len(p.positions), width), fill)
               for p in parts]
    if not columns:
        return np.zeros((0, width), np.float32)
    return np.concatenate(columns).astype(np.float32)


def _tangent_uv_set(material: SurfaceMaterial | None) -> int:
    """Tangents follow the UV set the normal map reads (or the height map, for displacement)."""
    if material is None:
        return 0
    for ref in (material.normal, material.height):
        if ref is not None:
            return ref.texcoord
    return 0


def _check_part(part: Part, source: str) -> None:
    """Catch what would break attribute generation before it runs (validate re-checks the end)."""
    count = len(part.positions)
    if len(part.indices) % 3:
        raise TesseraError(source, f"{part.name}: {len(part.indices)} indices is not a whole number of triangles")
    if len(part.indices) and (part.indices.min() < 0 or part.indices.max() >= count):
        bad = int(np.argmax((part.indices < 0) | (part.indices >= count)))
        raise TesseraError(source, f"{part.name}: index {int(part.indices[bad])} out of range ({count} vertices) "
                                   f"in triangle {bad // 3}")
    for name in ("positions", "normals", "uvs", "tangents", "uvs1", "colors"):
        array = getattr(part, name)
        if array is not None and not np.isfinite(array).all():
            row = int(np.argmin(np.isfinite(array).all(axis=1)))
            raise TesseraError(source, f"{part.name}: non-finite value in {name} of vertex {row}")


def _complete(part: Part, tangent_uv_set: int = 0) -> Part:
    """Every attribute filled in: generated normals, zero UVs, MikkTSpace tangents (which may
    split vertices on mirrored-UV seams, so every attribute is re-indexed with them)."""
    positions = part.positions
    indices = part.indices.astype(np.int64)
    normals = part.normals if part.normals is not None else generate_normals(positions, indices)
    normals = _unit_or_up(normals)
    uvs = part.uvs if part.uvs is not None else np.zeros((len(positions), 2))
    complete = Part(part.name, positions, indices, normals, uvs, part.tangents, part.material, part.uvs1,
                    part.colors)
    if part.tangents is not None:
        return complete
    tangent_uvs = part.uvs1 if tangent_uv_set == 1 and part.uvs1 is not None else uvs
    tangents, vertex_of, new_indices = mikktspace_tangents(positions, normals, tangent_uvs, indices)
    return Part(part.name, positions[vertex_of], new_indices, normals[vertex_of], uvs[vertex_of], tangents,
                part.material, None if part.uvs1 is None else part.uvs1[vertex_of],
                None if part.colors is None else part.colors[vertex_of])


def _unit_or_up(normals: np.ndarray) -> np.ndarray:
    """Unit normals; a zero normal in a file becomes +Y rather than NaN."""
    normals = np.asarray(normals, np.float64)
    length = np.linalg.norm(normals, axis=1, keepdims=True)
    ok = length[:, 0] > 1e-30
    out = np.tile([0.0, 1.0, 0.0], (len(normals), 1))
    out[ok] = normals[ok] / length[ok]
    return out


def trs_matrix(translation, rotation_xyzw, scale) -> np.ndarray:
    """4x4 from translation, unit quaternion (x, y, z, w) and scale: T * R * S."""
    x, y, z, w = (float(v) for v in rotation_xyzw)
    norm = (x * x + y * y + z * z + w * w) ** 0.5
    if not np.isfinite(norm) or norm < 1e-12:
        x, y, z, w = 0.0, 0.0, 0.0, 1.0
    else:
        x, y, z, w = x / norm, y / norm, z / norm, w / norm
    rot = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    matrix = np.eye(4)
    matrix[:3, :3] = rot * np.asarray(scale, np.float64)[None, :]
    matrix[:3, 3] = np.asarray(translation, np.float64)
    return matrix


def fan_triangles(starts: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Corner numbers of a fan triangulation (0, i, i+1) of polygons given as runs of corners.
    Polygons with fewer than three corners are dropped (points and lines draw nothing)."""
    starts = np.asarray(starts, np.int64)
    sizes = np.asarray(sizes, np.int64)
    keep = sizes >= 3
    starts, sizes = starts[keep], sizes[keep]
    per_polygon = sizes - 2
    total = int(per_polygon.sum())
    if total == 0:
        return np.zeros(0, np.int64)
    polygon = np.repeat(np.arange(len(starts)), per_polygon)
    step = np.arange(total) - np.repeat(np.cumsum(per_polygon) - per_polygon, per_polygon)
    first = starts[polygon]
    return np.stack([first, first + step + 1, first + step + 2], axis=1).ravel()


def fan_polygon_of_triangle(sizes: np.ndarray) -> np.ndarray:
    """Which polygon each triangle of `fan_triangles` came from (same dropping rule)."""
    sizes = np.asarray(sizes, np.int64)
    polygons = np.nonzero(sizes >= 3)[0]
    return np.repeat(polygons, sizes[polygons] - 2)


def resolve_texture_path(folder: Path, stated: str) -> Path:
    """The file a model's texture reference means on this machine, or the most likely path
    when none matches (the texture loader then says it is missing, naming it).

    Real files name textures as their authors' machines did: Windows separators (`.\\\\x.jpg`),
    quotes around names with spaces, another letter case than the file has on disk, or an
    absolute path from the author's drive. Tried in order: the path as written (separators
    made '/') relative to `folder`; the same ignoring letter case, folder by folder; the bare
    file name in `folder` (again ignoring case)."""
    cleaned = stated.strip().strip('"').strip("'").replace("\\", "/")
    while cleaned.startswith("./"):
        cleaned = cleaned[2:]
    written = Path(cleaned)
    absolute = written.is_absolute() or (len(cleaned) > 1 and cleaned[1] == ":")
    candidates = [] if absolute else [folder / cleaned]
    candidates.append(folder / written.name)
    for candidate in candidates:
        found = _existing_ignoring_case(folder, candidate.relative_to(folder))
        if found is not None:
            return found
    return candidates[0]


def _existing_ignoring_case(folder: Path, relative: Path) -> Path | None:
    current = folder
    for part in relative.parts:
        if part in ("", "."):
            continue
        exact = current / part
        if exact.exists() or part == "..":
            current = exact
            continue
        try:
            matches = [entry for entry in current.iterdir() if entry.name.lower() == part.lower()]
        except OSError:
            return None
        if not matches:
            return None
        current = sorted(matches)[0]
    return current if current.is_file() else None
