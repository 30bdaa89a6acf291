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
                                          resolve_texture_path, trs_matrix, weld)
from tessera.assets.models.triangulate import triangulate_polygons
from tessera.assets.models.fbx_document import FbxDocument, FbxNode
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from tessera.scene.material import EmbeddedImage, Sampler, SurfaceMaterial, TextureRef, linear_from_srgb
from tessera.scene.mesh import FileCamera, FileLight

_AXIS_VECTORS = {
    "COORDINATE_AXIS_POSITIVE_X": (1, 0, 0), "COORDINATE_AXIS_NEGATIVE_X": (-1, 0, 0),
    "COORDINATE_AXIS_POSITIVE_Y": (0, 1, 0), "COORDINATE_AXIS_NEGATIVE_Y": (0, -1, 0),
    "COORDINATE_AXIS_POSITIVE_Z": (0, 0, 1), "COORDINATE_AXIS_NEGATIVE_Z": (0, 0, -1),
}
_LAYERS = {  # attribute -> (layer element, values, index array, width, which of its layers: 0 the first)
    "normals": ("LayerElementNormal", "Normals", "NormalsIndex", 3, 0),
    "uvs": ("LayerElementUV", "UV", "UVIndex", 2, 0),
    "uvs1": ("LayerElementUV", "UV", "UVIndex", 2, 1),  # the second UV set (layer 1 in 3ds Max, Maya, Blender)
    "tangents": ("LayerElementTangent", "Tangents", "TangentsIndex", 3, 0),
    "binormals": ("LayerElementBinormal", "Binormals", "BinormalsIndex", 3, 0),
    "colors": ("LayerElementColor", "Colors", "ColorIndex", 4, 0),
}


@dataclass
class Geometry:
    """One polygon mesh record, with every attribute already expanded to polygon corners."""

    name: str
    points: np.ndarray  # (V, 3) control points
    corner_point: np.ndarray  # (C,) control point of each corner
    sizes: np.ndarray  # corners per polygon
    corners: dict  # an attribute of _LAYERS -> (C, k) array; colours already linear RGBA in [0, 1]
    uv_sets: tuple[str, ...] = ()  # the names of the UV layers read, in order (a texture's UVSet names one)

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
    if "colors" in corners:
        corners["colors"] = _linear_vertex_colours(document, name, corners["colors"])
    uv_sets = tuple(_string_child(layer, "Name", "") for layer in _layers_in_order(node, "LayerElementUV")[:2])
    return Geometry(name, points, corner_point, sizes, corners, uv_sets)


def _linear_vertex_colours(document, name: str, colours: np.ndarray) -> np.ndarray:
    """FBX vertex colours as tessera's linear RGBA. DCC tools paint them in display space
    and write those numbers (Blender's exporter writes sRGB unless told otherwise); Blender's
    importer and three.js' FBXLoader decode RGB from sRGB, alpha stays as written. tessera's model pipeline
    is linear with an sRGB framebuffer, so decoding shows the colour the artist saw, as
    assimp's viewer (raw values, gamma-space shading) and three.js do. Values outside [0, 1]
    (Maya allows them) are clamped as assimp's viewer does: an albedo above 1 would make a
    surface give back more light than it receives; non-finite ones are the file's fault."""
    finite = np.isfinite(colours)
    if not finite.all():
        corner = int(np.argmin(finite.all(axis=1)))
        document.fail(f"mesh '{name}' LayerElementColor: non-finite colour {colours[corner].tolist()} "
                      f"at polygon corner {corner}")
    colours = np.clip(colours, 0.0, 1.0)
    colours[:, :3] = linear_from_srgb(colours[:, :3])
    return colours


def _object_name(node: FbxNode) -> str:
    for prop in node.props:
        if isinstance(prop, str) and prop:
            return prop.split("\x00")[0].removeprefix("Geometry::").removeprefix("Model::")
    return node.name


def _layers_in_order(node: FbxNode, element_name: str) -> list[FbxNode]:
    """A geometry's layer elements of one kind by their layer number (file order breaks ties)."""
    return sorted(node.children_named(element_name),
                  key=lambda n: n.props[0] if n.props and isinstance(n.props[0], int) else 0)


def _layer_corners(document, node, name, attribute, corner_point, sizes) -> np.ndarray | None:
    element_name, values_name, index_name, width, rank = _LAYERS[attribute]
    layers = _layers_in_order(node, element_name)
    if len(layers) <= rank:
        return None
    layer = layers[rank]
    what = f"mesh '{name}' {element_name}" + (f" {layer.props[0]}" if rank and layer.props else "")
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
    index = document.array(layer.child(index_name), f"{what} {index_name}")
    # IndexToDirect without its index array: the values are read directly, as assimp does
    # (assimp's own box.fbx writes its colours so); their count is checked as for Direct.
    if reference in ("IndexToDirect", "Index") and index is not None:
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
    unplaced: dict[tuple, list[int | None]] = {}  # (mesh, its material slots) -> indices in model.unplaced
    for node in scene.nodes:
        _place_camera_and_light(node, conversion, model, source)
        mesh = node.mesh
        if mesh is None or mesh.indices is None:
            continue  # a mesh without polygons draws nothing
        instances += 1
        budget.check_instances(source, instances)
        geometry = geometry_of[_identity(mesh)]
        world = conversion @ _node_matrix(node, source)
        slots = [_material_slot(model, material_index, m, path.parent, geometry.uv_sets) for m in mesh.materials] or \
            [_material_slot(model, material_index, None, path.parent, geometry.uv_sets)]
        parts = _geometry_parts(geometry, mesh, slots, model.attributes)
        placed = unplaced.setdefault((_identity(mesh), tuple(slots)), [None] * len(parts))
        for number, part in enumerate(parts):
            totals[0] += len(part.positions)
            totals[1] += len(part.indices) // 3
            budget.check_counts(source, *totals)
            placed[number] = model.place(part, world, placed[number])  # an instanced mesh is shared
    model.details = {"fbx_version": scene.metadata.version, "ascii": bool(scene.metadata.ascii)}
    return model


_LIGHT_KINDS = {"LIGHT_POINT": "point", "LIGHT_DIRECTIONAL": "directional", "LIGHT_SPOT": "spot"}


def _place_camera_and_light(node, conversion: np.ndarray, model: LoadedModel, source: str) -> None:
    """FBX cameras look down their node's +X (ufbx leaves the file's axes as they are); lights
    shine along their `local_direction`. Spot cone angles in FBX are whole apex angles."""
    if node.camera is None and node.light is None:
        return
    world = conversion @ np.asarray(node.world_transform, np.float64).T
    if not np.isfinite(world).all():
        raise TesseraError(source, f"node '{node.name}': non-finite transform")
    position = tuple(float(v) for v in world[:3, 3])

    def along(local) -> tuple[float, float, float]:
        vector = world[:3, :3] @ np.asarray(local, np.float64)
        length = float(np.linalg.norm(vector))
        return tuple(float(v) / length for v in vector) if length > 1e-12 else (0.0, -1.0, 0.0)

    unit = float(np.cbrt(abs(np.linalg.det(conversion[:3, :3])))) or 1.0
    camera = node.camera
    if camera is not None:
        if int(camera.projection_mode) != 0:
            model.note_unsupported(f"orthographic camera '{node.name}'")
        else:
            forward = along((1.0, 0.0, 0.0))
            near = float(camera.near_plane) * unit
            far = float(camera.far_plane) * unit
            fov = float(camera.field_of_view_deg.y)
            if all(np.isfinite((near, far, fov))) and 0.0 < near < far and 0.0 < fov < 180.0:
                model.cameras.append(FileCamera(node.name, position, tuple(p + d for p, d in zip(position, forward)),
                                                fov, near, far))
    light = node.light
    if light is not None:
        kind = _LIGHT_KINDS.get(getattr(light.type, "name", ""), None)
        if kind is None:
            model.note_unsupported(f"{getattr(light.type, 'name', 'unknown').lower().removeprefix('light_')} "
                                   f"light '{node.name}'")
            return
        local = tuple(light.local_direction)
        color = tuple(min(max(float(c), 0.0), 1.0) for c in light.color)
        intensity = float(light.intensity)
        if not np.isfinite(intensity) or intensity < 0.0 or not all(np.isfinite(local)):
            raise TesseraError(source, f"light '{node.name}': bad intensity or direction")
        outer = min(max(float(light.outer_angle) * 0.5, 0.5), 90.0) if np.isfinite(light.outer_angle) else 45.0
        inner = min(max(float(light.inner_angle) * 0.5, 0.0), outer) if np.isfinite(light.inner_angle) else 0.0
        model.lights.append(FileLight(node.name, kind, position, along(local), color, intensity, None, inner, outer,
                                      bool(light.cast_shadows)))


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
    starts = np.cumsum(geometry.sizes) - geometry.sizes
    triangles = triangulate_polygons(geometry.points[geometry.corner_point], starts, geometry.sizes).reshape(-1, 3)
    polygon_of_triangle = fan_polygon_of_triangle(geometry.sizes)
    face_material = mesh.face_material
    if face_material is None or len(face_material) != len(geometry.sizes):
        triangle_slot = np.zeros(len(triangles), np.int64)
    else:
        triangle_slot = np.asarray(face_material, np.int64)[polygon_of_triangle]
        triangle_slot = np.where(triangle_slot < len(slots), triangle_slot, 0)
    normals = geometry.corners.get("normals")
    tangents = _tangents_with_handedness(geometry, normals)
    columns = [geometry.points[geometry.corner_point]]
    names = ["positions"]
    # Vertex colours go to Part.colors, which the lit pass multiplies into the base colour
    # (VERTEX_EXTRAS), as for glTF's COLOR_0: three.js' FBXLoader turns vertexColors on for
    # every material of a mesh that has them, and assimp's viewer multiplies them into the
    # diffuse term. (Blender imports them without wiring them to the material; a viewer
    # that dropped them would show a vertex-painted model as grey.)
    for name, values in (("normals", normals), ("uvs", geometry.corners.get("uvs")), ("tangents", tangents),
                         ("uvs1", geometry.corners.get("uvs1")), ("colors", geometry.corners.get("colors"))):
        if values is not None:
            columns.append(values)
            names.append(name)
    parts = []
    for slot in np.unique(triangle_slot):
        chosen = triangles[triangle_slot == slot].ravel()
        welded, indices = weld([c[chosen] for c in columns])
        arrays = dict(zip(names, welded))
        part = Part(geometry.name, arrays["positions"], indices, arrays.get("normals"), arrays.get("uvs"),
                    arrays.get("tangents"), slots[int(slot)], arrays.get("uvs1"), arrays.get("colors"))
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


def _material_slot(model: LoadedModel, index: dict, material, folder: Path, uv_sets: tuple[str, ...]) -> int:
    """The model's material number for a ufbx material (None: the default). ufbx hands out a
    new wrapper per access, so equal materials are found by their content; `uv_sets` are the
    names of the mesh's UV layers, which its textures' UV sets are looked up in."""
    if material is None:
        surface = SurfaceMaterial(name="default", metallic=0.0)
    else:
        surface = _surface_material(material, folder, model, uv_sets)
    key = repr(surface)
    if key not in index:
        index[key] = len(model.materials)
        model.materials.append(surface)
    return index[key]


def _surface_material(material, folder: Path, model: LoadedModel, uv_sets: tuple[str, ...]) -> SurfaceMaterial:
    """A ufbx material in tessera's vocabulary (scene/material.py). ufbx maps every shading
    model (Lambert/Phong, 3ds Max physical and PBR, Stingray, Arnold) onto both its `fbx_*`
    (classic) and `pbr_*` properties; the classic ones give the colours tessera's Blinn-Phong
    shading reads, the PBR ones metalness/roughness where the file has them."""
    maps = {}
    for key, candidates in _FBX_MAPS.items():
        for name in candidates:
            reference = _texture_reference(getattr(material, name).texture, folder, model, uv_sets)
            if reference is not None:
                maps[key] = reference
                break
    values = {
        "albedo_color": _colour(material.fbx_diffuse_color, material.fbx_diffuse_factor, (1.0, 1.0, 1.0)),
        "specular_color": _colour(material.fbx_specular_color, material.fbx_specular_factor, (0.0, 0.0, 0.0)),
        "emissive_color": _colour(material.fbx_emission_color, material.fbx_emission_factor, (0.0, 0.0, 0.0)),
        "shininess": _clamped(material.fbx_specular_exponent, 0.0, 10000.0, 32.0),
        "metallic": _clamped(material.pbr_metalness, 0.0, 1.0, 0.0),
        "double_sided": bool(material.features.double_sided),
        # A PBR shading model (3ds Max Physical, Stingray PBS, Arnold, ...): its metalness and
        # roughness describe the material, for the `pbr` technique; otherwise Lambert/Phong values.
        "shading": "metallic_roughness" if material.features.pbr else "classic",
    }
    if material.pbr_roughness.has_value and material.features.pbr:
        values["roughness"] = _clamped(material.pbr_roughness, 0.0, 1.0, 1.0)
    else:  # Blinn-Phong exponent -> roughness (n = 2 / r^4 - 2), as for OBJ
        values["roughness"] = float((2.0 / (values["shininess"] + 2.0)) ** 0.25)
    if material.pbr_opacity.has_value:
        values["opacity"] = _clamped(material.pbr_opacity, 0.0, 1.0, 1.0)
        if values["opacity"] < 1.0:
            values["alpha_mode"] = "blend"
    if "albedo" in maps:
        # A texture connected to DiffuseColor replaces that colour in FBX (Maya, 3ds Max and
        # every importer we know of): only the diffuse factor still scales it.
        factor = material.fbx_diffuse_factor
        level = float(factor.value_vec4[0]) if factor.has_value and np.isfinite(factor.value_vec4[0]) else 1.0
        values["albedo_color"] = (min(max(level, 0.0), 1.0),) * 3
    if "normal" not in maps and material.fbx_bump.texture is not None and "height" not in maps:
        bump = _texture_reference(material.fbx_bump.texture, folder, model, uv_sets)
        if bump is not None:  # a bump map is heights: kept for displacement, which the scene file sets
            maps["height"] = bump
    return SurfaceMaterial(name=material.name, **values, **maps)


# Material keys -> the ufbx maps that can hold them, first found wins.
_FBX_MAPS = {"albedo": ("fbx_diffuse_color", "pbr_base_color"), "normal": ("fbx_normal_map", "pbr_normal_map"),
             "height": ("fbx_displacement", "pbr_displacement_map"), "emissive": ("fbx_emission_color", "pbr_emission_color"),
             "specular_map": ("fbx_specular_color",), "occlusion": ("pbr_ambient_occlusion",)}


def _colour(colour_map, factor_map, default) -> tuple[float, float, float]:
    if not colour_map.has_value:
        return default
    factor = float(factor_map.value_vec4[0]) if factor_map.has_value else 1.0
    rgb = tuple(float(v) * factor for v in colour_map.value_vec4[:3])
    return rgb if all(np.isfinite(rgb)) and min(rgb) >= 0.0 else default


def _clamped(material_map, low: float, high: float, default: float) -> float:
    if not material_map.has_value:
        return default
    value = float(material_map.value_vec4[0])
    return min(max(value, low), high) if np.isfinite(value) else default


def _texture_reference(texture, folder: Path, model: LoadedModel, uv_sets: tuple[str, ...]) -> TextureRef | None:
    """A file next to the model (as `resolve_texture_path` finds it), or the bytes the FBX
    embeds (ufbx's `content`), kept as the model's image `embedded:<file name>`. Its UV set:
    the texture's UVSet (a string ufbx reads reliably) names one of the mesh's UV layers; the
    second layer's name picks Part.uvs1, anything else (empty, "default", an unknown name)
    the first set, as FBX SDK readers fall back to it."""
    if texture is None:
        return None
    texcoord = 1 if len(uv_sets) > 1 and texture.uv_set and texture.uv_set == uv_sets[1] != uv_sets[0] else 0
    stated = texture.relative_filename or texture.filename or texture.absolute_filename or ""
    wrap = "clamp" if texture.wrap_u == ufbx.WrapMode.WRAP_MODE_CLAMP else "repeat"
    wrap_v = "clamp" if texture.wrap_v == ufbx.WrapMode.WRAP_MODE_CLAMP else "repeat"
    sampler = Sampler(wrap_s=wrap, wrap_t=wrap_v)
    content = texture.content
    if content:
        name = stated.replace("\\", "/").rsplit("/", 1)[-1] or texture.name
        if name not in model.images:
            model.images[name] = EmbeddedImage(name, bytes(content))
        return TextureRef(embedded=name, stated=stated, sampler=sampler, texcoord=texcoord)
    if not stated:
        return None
    return TextureRef(path=resolve_texture_path(folder, stated), stated=stated, sampler=sampler, texcoord=texcoord)
