"""FBX (binary and ASCII, 6.1-7.7): geometry from our node-tree reader, the rest from ufbx.

ufbx resolves what is hard to get right in FBX: the node transform stack (pre/post rotation,
pivots, offsets, rotation order, inheritance), materials and their textures, the scene's axes
and unit. Its Python binding (pyufbx 0.0.7) has no load options, so the conversion to our
convention (+Y up, metres) is applied here from the scene settings, and its vertex arrays are
unusable (see fbx_document), so each ufbx mesh is matched to the geometry record with the same
control-point count and polygon-vertex indices, whose attributes we map to corners ourselves.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import ufbx

from tessera.assets.models.common import (Attributes, LoadedModel, Part, fan_polygon_of_triangle,
                                          fan_triangles, transform_part, trs_matrix, weld)
from tessera.assets.models.fbx_document import FbxDocument, FbxNode
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from tessera.scene.mesh import MaterialRef

_AXIS_VECTORS = {
    "COORDINATE_AXIS_POSITIVE_X": (1, 0, 0), "COORDINATE_AXIS_NEGATIVE_X": (-1, 0, 0),
    "COORDINATE_AXIS_POSITIVE_Y": (0, 1, 0), "COORDINATE_AXIS_NEGATIVE_Y": (0, -1, 0),
    "COORDINATE_AXIS_POSITIVE_Z": (0, 0, 1), "COORDINATE_AXIS_NEGATIVE_Z": (0, 0, -1),
}
_LAYERS = {  # layer element -> (values, index array, width)
    "normals": ("LayerElementNormal", "Normals", "NormalsIndex", 3),
    "uvs": ("LayerElementUV", "UV", "UVIndex", 2),
    "tangents": ("LayerElementTangent", "Tangents", "TangentsIndex", 3),
    "binormals": ("LayerElementBinormal", "Binormals", "BinormalsIndex", 3),
}


@dataclass
class Geometry:
    """One polygon mesh record, with every attribute already expanded to polygon corners."""

    name: str
    points: np.ndarray  # (V, 3) control points
    corner_point: np.ndarray  # (C,) control point of each corner
    sizes: np.ndarray  # corners per polygon
    corners: dict  # "normals"/"uvs"/"tangents"/"binormals" -> (C, k) arrays

    def key(self) -> tuple[int, bytes]:
        return len(self.points), self.corner_point.astype(np.uint32).tobytes()


def load_fbx(path: Path, data: bytes, budget: MeshBudget) -> LoadedModel:
    source = str(path)
    document = FbxDocument(data, source, budget)
    records = [node for node in document.walk()
               if node.child("Vertices") is not None and node.child("PolygonVertexIndex") is not None]
    if len(records) > budget.max_instances:
        raise TesseraError(source, f"{len(records)} geometry records, more than {budget.max_instances}")
    geometries = [_read_geometry(document, node, budget) for node in records]
    scene = _open_with_ufbx(path, source)
    try:
        return _build(scene, geometries, path, budget)
    finally:
        scene.close()


def _open_with_ufbx(path: Path, source: str):
    try:
        return ufbx.load_file(str(path))
    except Exception as error:  # the library's boundary: its failures are the file's fault
        message = str(error).removeprefix("Failed to load FBX file: ")
        raise TesseraError(source, f"FBX: {message}") from None


def _read_geometry(document: FbxDocument, node: FbxNode, budget: MeshBudget) -> Geometry:
    name = _object_name(node)
    points = document.array(node.child("Vertices"), f"{name} Vertices").astype(np.float64)
    if len(points) % 3:
        document.fail(f"mesh '{name}': {len(points)} vertex coordinates is not a multiple of 3")
    points = points.reshape(-1, 3)
    raw = document.array(node.child("PolygonVertexIndex"), f"{name} PolygonVertexIndex")
    if raw.dtype.kind == "f" and not np.array_equal(raw, np.round(raw)):
        document.fail(f"mesh '{name}': PolygonVertexIndex holds non-integers")
    raw = raw.astype(np.int64)
    budget.check_counts(document.source, len(raw), max(0, len(raw) - 2))
    ends = raw < 0
    corner_point = np.where(ends, ~raw, raw)
    if len(raw) and not ends[-1]:
        ends = ends.copy()
        ends[-1] = True  # an unterminated last polygon still counts
    if len(corner_point) and (corner_point.max() >= len(points)):
        bad = int(np.argmax(corner_point >= len(points)))
        document.fail(f"mesh '{name}': vertex index {int(corner_point[bad])} out of range "
                      f"({len(points)} vertices) at corner {bad}")
    end_positions = np.nonzero(ends)[0]
    sizes = np.diff(np.concatenate([[-1], end_positions]))
    corners = {}
    for attribute in _LAYERS:
        values = _layer_corners(document, node, name, attribute, corner_point, sizes)
        if values is not None:
            corners[attribute] = values
    return Geometry(name, points, corner_point, sizes, corners)


def _object_name(node: FbxNode) -> str:
    for prop in node.props:
        if isinstance(prop, str) and prop:
            return prop.split("\x00")[0].removeprefix("Geometry::").removeprefix("Model::")
    return node.name


def _layer_corners(document, node, name, attribute, corner_point, sizes) -> np.ndarray | None:
    element_name, values_name, index_name, width = _LAYERS[attribute]
    layers = node.children_named(element_name)
    if not layers:
        return None
    layer = min(layers, key=lambda n: n.props[0] if n.props and isinstance(n.props[0], int) else 0)
    what = f"mesh '{name}' {element_name}"
    values = document.array(layer.child(values_name), f"{what} {values_name}")
    if values is None or len(values) == 0:
        return None
    if len(values) % width:
        document.fail(f"{what}: {len(values)} numbers is not a multiple of {width}")
    values = values.astype(np.float64).reshape(-1, width)
    mapping = _string_child(layer, "MappingInformationType", "ByPolygonVertex")
    reference = _string_child(layer, "ReferenceInformationType", "Direct")
    lookup = _lookup_per_corner(mapping, corner_point, sizes)
    if lookup is None:
        return None  # ByEdge and unknown mappings carry nothing per corner
    if reference in ("IndexToDirect", "Index"):
        index = document.array(layer.child(index_name), f"{what} {index_name}")
        if index is None:
            document.fail(f"{what}: IndexToDirect without {index_name}")
        index = index.astype(np.int64)
        _check_range(document, lookup, len(index), f"{what}: {mapping} needs", index_name)
        lookup = index[lookup]
    _check_range(document, lookup, len(values), f"{what}:", values_name)
    return values[lookup]


def _check_range(document, lookup, available, what, array_name) -> None:
    if len(lookup) and (lookup.min() < 0 or lookup.max() >= available):
        bad = int(lookup.min() if lookup.min() < 0 else lookup.max())
        document.fail(f"{what} {array_name} entry {bad}, it has {available}")


def _lookup_per_corner(mapping: str, corner_point: np.ndarray, sizes: np.ndarray) -> np.ndarray | None:
    corner_count = len(corner_point)
    if mapping == "ByPolygonVertex":
        return np.arange(corner_count)
    if mapping in ("ByVertex", "ByVertice", "ByControlPoint"):
        return corner_point
    if mapping == "ByPolygon":
        return np.repeat(np.arange(len(sizes)), sizes)
    if mapping == "AllSame":
        return np.zeros(corner_count, np.int64)
    return None


def _string_child(node: FbxNode, name: str, default: str) -> str:
    child = node.child(name)
    if child is None or not child.props or not isinstance(child.props[0], str):
        return default
    return child.props[0]


def _build(scene, geometries: list[Geometry], path: Path, budget: MeshBudget) -> LoadedModel:
    source = str(path)
    conversion = _convention_matrix(scene.settings, source)
    meshes = scene.meshes
    geometry_of = _match_meshes(meshes, geometries, source)
    model = LoadedModel(path.stem, [], [], source_meshes=len(meshes))
    material_index: dict = {}
    totals, instances = [0, 0], 0
    for node in scene.nodes:
        mesh = node.mesh
        if mesh is None or mesh.indices is None:
            continue  # a mesh without polygons draws nothing
        instances += 1
        budget.check_instances(source, instances)
        geometry = geometry_of[_identity(mesh)]
        world = conversion @ _node_matrix(node, source)
        slots = [_material_slot(model, material_index, m) for m in mesh.materials] or \
            [_material_slot(model, material_index, None)]
        for part in _geometry_parts(geometry, mesh, slots, model.attributes):
            totals[0] += len(part.positions)
            totals[1] += len(part.indices) // 3
            budget.check_counts(source, *totals)
            model.parts.append(transform_part(part, world))
    model.textures = sorted({t for m in model.materials for t in (m.albedo, m.normal, m.height) if t})
    model.details = {"fbx_version": scene.metadata.version, "ascii": bool(scene.metadata.ascii)}
    return model


def _identity(mesh) -> int:
    """ufbx hands out a new wrapper per access; the address of its index array is the mesh."""
    return mesh.indices.__array_interface__["data"][0]


def _match_meshes(meshes, geometries: list[Geometry], source: str) -> dict[int, Geometry]:
    """Pair ufbx's meshes with our geometry records. Both are in file order, and a pair must
    agree on control-point count and every polygon-vertex index; mirrored copies of a mesh
    (a spider's left and right legs) share those, which is why order decides, not content.
    Records ufbx skipped are passed over."""
    pairs, position = {}, 0
    for mesh in meshes:
        indices = mesh.indices
        if indices is None:
            continue
        key = (mesh.num_vertices, np.asarray(indices, np.uint32).tobytes())
        while position < len(geometries) and geometries[position].key() != key:
            position += 1
        if position == len(geometries):
            raise TesseraError(source, f"mesh '{mesh.name}': its geometry record could not be read")
        pairs[_identity(mesh)] = geometries[position]
        position += 1
    return pairs


def _node_matrix(node, source: str) -> np.ndarray:
    world = np.asarray(node.world_transform, np.float64).T  # the binding returns the transpose
    g = node.geometry_transform
    geometric = trs_matrix(tuple(g.translation), (g.rotation.x, g.rotation.y, g.rotation.z, g.rotation.w),
                           tuple(g.scale))
    matrix = world @ geometric
    if not np.isfinite(matrix).all():
        raise TesseraError(source, f"node '{node.name}': non-finite transform")
    return matrix


def _convention_matrix(settings, source: str) -> np.ndarray:
    """Scene axes and unit -> ours: rows are the file's right, up and front directions."""
    axes = settings.axes
    rows = [_AXIS_VECTORS.get(getattr(a, "name", ""), None) for a in (axes.right, axes.up, axes.front)]
    basis = np.array(rows, np.float64) if all(r is not None for r in rows) else np.eye(3)
    if abs(abs(np.linalg.det(basis)) - 1.0) > 1e-6:
        basis = np.eye(3)  # two axes the same: ufbx's fallback is the identity too
    unit = float(settings.unit_meters)
    if not np.isfinite(unit) or unit <= 0.0:
        raise TesseraError(source, f"FBX unit scale {unit} is not a positive number")
    matrix = np.eye(4)
    matrix[:3, :3] = basis * unit
    return matrix


def _geometry_parts(geometry: Geometry, mesh, slots: list[int], attributes: Attributes) -> list[Part]:
    """Fan-triangulate, split by material, and weld each part's corners into vertices."""
    triangles = fan_triangles(np.cumsum(geometry.sizes) - geometry.sizes, geometry.sizes).reshape(-1, 3)
    polygon_of_triangle = fan_polygon_of_triangle(geometry.sizes)
    face_material = mesh.face_material
    if face_material is None or len(face_material) != len(geometry.sizes):
        triangle_slot = np.zeros(len(triangles), np.int64)
    else:
        triangle_slot = np.asarray(face_material, np.int64)[polygon_of_triangle]
        triangle_slot = np.where(triangle_slot < len(slots), triangle_slot, 0)
    normals = geometry.corners.get("normals")
    uvs = geometry.corners.get("uvs")
    tangents = _tangents_with_handedness(geometry, normals)
    columns = [geometry.points[geometry.corner_point]]
    names = ["positions"]
    for name, values in (("normals", normals), ("uvs", uvs), ("tangents", tangents)):
        if values is not None:
            columns.append(values)
            names.append(name)
    parts = []
    for slot in np.unique(triangle_slot):
        chosen = triangles[triangle_slot == slot].ravel()
        welded, indices = weld([c[chosen] for c in columns])
        arrays = dict(zip(names, welded))
        part = Part(geometry.name, arrays["positions"], indices, arrays.get("normals"), arrays.get("uvs"),
                    arrays.get("tangents"), slots[int(slot)])
        attributes.add(part)
        parts.append(part)
    return parts


def _tangents_with_handedness(geometry: Geometry, normals: np.ndarray | None) -> np.ndarray | None:
    """FBX stores tangent and binormal; our w is the sign of dot(cross(N, T), B)."""
    tangents = geometry.corners.get("tangents")
    if tangents is None or normals is None:
        return None
    binormals = geometry.corners.get("binormals")
    if binormals is None:
        w = np.ones((len(tangents), 1))
    else:
        w = np.where(np.sum(np.cross(normals, tangents) * binormals, axis=1, keepdims=True) < 0, -1.0, 1.0)
    return np.hstack([tangents, w])


def _material_slot(model: LoadedModel, index: dict, material) -> int:
    ref = MaterialRef(name="default") if material is None else _material_ref(material)
    key = (ref.name, ref.albedo, ref.normal, ref.height, ref.base_color)
    if key not in index:
        index[key] = len(model.materials)
        model.materials.append(ref)
    return index[key]


def _material_ref(material) -> MaterialRef:
    albedo = _map_texture(material.fbx_diffuse_color) or _map_texture(material.pbr_base_color)
    normal = _map_texture(material.fbx_normal_map) or _map_texture(material.pbr_normal_map)
    height = _map_texture(material.fbx_displacement) or _map_texture(material.fbx_bump)
    colour = (1.0, 1.0, 1.0)
    diffuse = material.fbx_diffuse_color
    if diffuse.has_value:
        rgb = tuple(float(v) for v in diffuse.value_vec4[:3])
        if all(np.isfinite(rgb)):
            colour = rgb
    return MaterialRef(name=material.name, albedo=albedo, normal=normal, height=height, base_color=colour)


def _map_texture(material_map) -> str | None:
    texture = material_map.texture
    if texture is None:
        return None
    stated = (texture.relative_filename or texture.filename or texture.absolute_filename).replace("\\", "/")
    content = texture.content
    if content:
        return f"embedded:{stated.rsplit('/', 1)[-1] or texture.name}"
    return stated or None
