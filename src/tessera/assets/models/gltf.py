"""glTF 2.0 (.gltf with external or data-URI buffers, .glb) via pygltflib.

pygltflib only turns the JSON into objects; it checks nothing, so every index, offset, count
and stride is checked here before a byte is read: an accessor must lie inside its buffer view,
the view inside its buffer, the buffer inside the data actually present. The node graph must
be a forest (no cycles, one parent per node). glTF is already +Y up, metres and
counter-clockwise; only the UV origin differs (top-left), so v becomes 1 - v.
"""

from __future__ import annotations

import base64
import binascii
import dataclasses
import json
import struct
import urllib.parse
from pathlib import Path

import numpy as np
import pygltflib

from tessera.assets.models.common import LoadedModel, Part, read_regular_file, resolve_texture_path, trs_matrix
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from tessera.scene.material import EmbeddedImage, Sampler, SurfaceMaterial, TextureRef, UvTransform
from tessera.scene.mesh import FileCamera, FileLight

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942
COMPONENT_DTYPES = {5120: np.dtype("i1"), 5121: np.dtype("u1"), 5122: np.dtype("<i2"),
                    5123: np.dtype("<u2"), 5125: np.dtype("<u4"), 5126: np.dtype("<f4")}
NORMALIZE_DIVISOR = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}
TYPE_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}
# Extensions that change nothing we read (materials, texture look) or that we read anyway
# (quantization is just more component types). Anything else that is *required* is refused.
HARMLESS_EXTENSIONS = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_materials_emissive_strength",
                       "KHR_materials_unlit", "KHR_materials_ior", "KHR_materials_specular",
                       "KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_clearcoat",
                       "KHR_materials_sheen", "KHR_materials_variants", "KHR_lights_punctual"}
MODE_TRIANGLES, MODE_STRIP, MODE_FAN = 4, 5, 6
LINE_AND_POINT_MODES = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP"}
READ_ATTRIBUTES = ("POSITION", "NORMAL", "TANGENT", "TEXCOORD_0", "TEXCOORD_1", "COLOR_0")
MAX_ELEMENTS = 100_000  # per collection (nodes, accessors, ...): bounds the work before any check


def _get(obj, name, default=None):
    """A field of a pygltflib object, or of a dict where pygltflib left one unconverted."""
    value = obj.get(name, default) if isinstance(obj, dict) else getattr(obj, name, default)
    return default if value is None else value


class _Document:
    """The parsed JSON plus lazily fetched buffers, with checked access to everything."""

    def __init__(self, path: Path, data: bytes, budget: MeshBudget):
        self.path, self.source, self.budget = path, str(path), budget
        json_bytes, self.glb_bin = _split_glb(data, self.source) if data[:4] == GLB_MAGIC else (data, None)
        self.json, self.gltf = _parse_json(json_bytes, self.source)
        self.buffers: dict[int, bytes] = {}
        self.primitive_total = 0

    def fail(self, reason: str):
        raise TesseraError(self.source, reason)

    def items(self, name: str) -> list:
        value = _get(self.gltf, name, [])
        if not isinstance(value, list):
            self.fail(f"'{name}' is not a list")
        return value

    def index(self, value, collection: str, what: str) -> int:
        count = len(self.items(collection))
        if not _is_int(value) or not 0 <= value < count:
            self.fail(f"{what}: {collection} index {value!r} out of range ({count} {collection})")
        return int(value)

    def integer(self, value, what: str, low: int = 0, high: int = 2**53) -> int:
        if not _is_int(value) or not low <= value <= high:
            self.fail(f"{what}: {value!r} is not an integer in {low}..{high}")
        return int(value)

    def buffer(self, number: int) -> bytes:
        if number not in self.buffers:
            self.buffers[number] = self._fetch_buffer(number)
        return self.buffers[number]

    def _fetch_buffer(self, number: int) -> bytes:
        buffer = self.items("buffers")[number]
        declared = self.integer(_get(buffer, "byteLength"), f"buffer {number} byteLength", 1)
        self.budget.check_bytes(self.source, declared, f"buffer {number}")
        uri = _get(buffer, "uri")
        if uri is None:
            if number != 0 or self.glb_bin is None:
                self.fail(f"buffer {number} has no uri and there is no GLB binary chunk for it")
            data = self.glb_bin
        elif not isinstance(uri, str):
            self.fail(f"buffer {number} uri is not a string")
        elif uri.startswith("data:"):
            data = _decode_data_uri(uri, self.source, f"buffer {number}")
        else:
            data = self._read_relative(uri, f"buffer {number}")
        if len(data) < declared:
            self.fail(f"buffer {number} declares {declared} bytes but has {len(data)}")
        return data

    def _read_relative(self, uri: str, what: str) -> bytes:
        relative = urllib.parse.unquote(uri)
        if "://" in relative or relative.startswith(("/", "\\")) or (len(relative) > 1 and relative[1] == ":"):
            self.fail(f"{what}: only relative file uris are allowed, not {uri!r}")
        return read_regular_file(self.path.parent / relative, self.budget.max_bytes, self.source,
                                 f"{what} file {relative!r}")

    def view_bytes(self, number, what: str) -> bytes:
        """The bytes of a bufferView (an embedded image), checked against its buffer."""
        view_number = self.index(number, "bufferViews", what)
        view = self.items("bufferViews")[view_number]
        buffer_number = self.index(_get(view, "buffer"), "buffers", f"bufferView {view_number}")
        offset = self.integer(_get(view, "byteOffset", 0), f"bufferView {view_number} byteOffset")
        length = self.integer(_get(view, "byteLength"), f"bufferView {view_number} byteLength", 1)
        data = self.buffer(buffer_number)
        if offset + length > len(data):
            self.fail(f"bufferView {view_number}: bytes {offset}..{offset + length} are past the end of buffer "
                      f"{buffer_number} ({len(data)} bytes)")
        return bytes(data[offset:offset + length])

    def accessor(self, number, what: str, widths: tuple[int, ...]) -> np.ndarray:
        """Accessor `number` as float64 (or int64 for index-like data) of shape (count, width)."""
        number = self.index(number, "accessors", what)
        accessor = self.items("accessors")[number]
        label = f"accessor {number} ({what})"
        kind = _get(accessor, "type")
        if not isinstance(kind, str) or kind not in TYPE_WIDTHS or TYPE_WIDTHS[kind] not in widths:  # a list is unhashable
            self.fail(f"{label}: type {kind!r} where {' or '.join(_type_names(widths))} is needed")
        width = TYPE_WIDTHS[kind]
        component = _get(accessor, "componentType")
        if not isinstance(component, int) or component not in COMPONENT_DTYPES:
            self.fail(f"{label}: unknown componentType {component!r}")
        # Index accessors may hold three per triangle, attribute accessors one per vertex.
        most = 3 * self.budget.max_triangles if width == 1 else self.budget.max_vertices
        count = self.integer(_get(accessor, "count"), f"{label} count", 1)
        if count > most:
            self.fail(f"{label}: count {count} is over the limit of {most}")
        dtype = COMPONENT_DTYPES[component]
        self.budget.check_bytes(self.source, count * width * 8, label)
        if _get(accessor, "bufferView") is None:
            values = np.zeros((count, width), dtype)
        else:
            values = self._view_elements(accessor, label, count, width, dtype)
        sparse = _get(accessor, "sparse")
        if sparse is not None:
            values = self._apply_sparse(sparse, values, label, width, dtype)
        return _to_numbers(values, component, bool(_get(accessor, "normalized", False)))

    def _view_elements(self, accessor, label, count, width, dtype, view_key="bufferView", offset_key="byteOffset"):
        view_number = self.index(_get(accessor, view_key), "bufferViews", label)
        view = self.items("bufferViews")[view_number]
        buffer_number = self.index(_get(view, "buffer"), "buffers", f"bufferView {view_number}")
        view_offset = self.integer(_get(view, "byteOffset", 0), f"bufferView {view_number} byteOffset")
        view_length = self.integer(_get(view, "byteLength"), f"bufferView {view_number} byteLength", 1)
        element = width * dtype.itemsize
        stride = self.integer(_get(view, "byteStride", element), f"bufferView {view_number} byteStride", 1, 252)
        if stride < element:
            self.fail(f"{label}: byteStride {stride} is smaller than an element ({element} bytes)")
        offset = self.integer(_get(accessor, offset_key, 0), f"{label} byteOffset")
        end = offset + stride * (count - 1) + element
        if end > view_length:
            self.fail(f"{label}: needs {end} bytes but bufferView {view_number} has {view_length}")
        data = self.buffer(buffer_number)
        if view_offset + view_length > len(data):
            self.fail(f"bufferView {view_number}: bytes {view_offset}..{view_offset + view_length} "
                      f"are past the end of buffer {buffer_number} ({len(data)} bytes)")
        array = np.ndarray((count, width), dtype, buffer=data, offset=view_offset + offset,
                           strides=(stride, dtype.itemsize))
        return array.copy()

    def _apply_sparse(self, sparse, values, label, width, dtype) -> np.ndarray:
        count = self.integer(_get(sparse, "count"), f"{label} sparse count", 1, len(values))
        indices_info, values_info = _get(sparse, "indices"), _get(sparse, "values")
        if indices_info is None or values_info is None:
            self.fail(f"{label}: sparse needs indices and values")
        index_type = _get(indices_info, "componentType")
        if index_type not in (5121, 5123, 5125):
            self.fail(f"{label}: sparse index componentType {index_type!r} is not unsigned")
        where = self._view_elements(indices_info, f"{label} sparse indices", count, 1,
                                    COMPONENT_DTYPES[index_type]).astype(np.int64).ravel()
        if (where >= len(values)).any():
            self.fail(f"{label}: sparse index {int(where.max())} out of range ({len(values)} elements)")
        replacement = self._view_elements(values_info, f"{label} sparse values", count, width, dtype)
        values = values.copy()
        values[where] = replacement
        return values


def _type_names(widths):
    return [name for name, w in TYPE_WIDTHS.items() if w in widths]


def _is_int(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


def _to_numbers(values: np.ndarray, component: int, normalized: bool) -> np.ndarray:
    if component == 5126:
        return values.astype(np.float64)
    if normalized:
        return np.maximum(values.astype(np.float64) / NORMALIZE_DIVISOR.get(component, 1.0), -1.0)
    return values.astype(np.int64) if component in (5121, 5123, 5125) else values.astype(np.float64)


def _split_glb(data: bytes, source: str) -> tuple[bytes, bytes | None]:
    """The JSON and BIN chunks of a GLB container, every length checked against the data."""
    if len(data) < 20:
        raise TesseraError(source, f"GLB file too short ({len(data)} bytes)")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version != 2:
        raise TesseraError(source, f"GLB version {version} is not supported (only 2)")
    if length > len(data) or length < 20:
        raise TesseraError(source, f"GLB header says {length} bytes but the file has {len(data)}")
    chunks, position = [], 12
    while position + 8 <= length:
        chunk_length, chunk_type = struct.unpack_from("<II", data, position)
        start, end = position + 8, position + 8 + chunk_length
        if end > length:
            raise TesseraError(source, f"GLB chunk at byte {position} runs past the end of the file")
        chunks.append((chunk_type, data[start:end]))
        position = end + (-end % 4)
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise TesseraError(source, "GLB file does not start with a JSON chunk")
    binary = next((chunk for kind, chunk in chunks[1:] if kind == CHUNK_BIN), None)
    return chunks[0][1], binary


def _parse_json(json_bytes: bytes, source: str):
    try:
        text = json_bytes.decode("utf-8-sig")
        document = json.loads(text)
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        raise TesseraError(source, f"not valid glTF JSON ({type(error).__name__}: {error})") from None
    if not isinstance(document, dict):
        raise TesseraError(source, "glTF JSON is not an object")
    asset = document.get("asset")
    version = asset.get("version") if isinstance(asset, dict) else None
    if not isinstance(version, str) or not version.startswith("2."):
        raise TesseraError(source, f"not a glTF 2.0 file (asset.version {version!r})")
    required = document.get("extensionsRequired", [])
    if not isinstance(required, list):
        raise TesseraError(source, "extensionsRequired is not a list")
    unknown = [str(e) for e in required if not isinstance(e, str) or e not in HARMLESS_EXTENSIONS]
    if unknown:
        raise TesseraError(source, f"requires unsupported glTF extension {', '.join(unknown)}")
    for key in ("extensionsUsed",):
        if not isinstance(document.get(key, []), list):
            raise TesseraError(source, f"{key} is not a list")
    if not isinstance(document.get("extensions", {}), dict):
        raise TesseraError(source, "extensions is not an object")
    return document, _typed_document(document, source)


# The collections we read, as pygltflib's dataclasses. They are built directly rather than
# with GLTF2.from_dict: its dataclasses_json decoding costs about half a millisecond per
# element (20,000 nodes take 20 s), an easy way for an untrusted file to hang us. Nested
# values (primitives, texture infos, sparse) stay plain JSON; `_get` reads both.
_COLLECTIONS = {"accessors": pygltflib.Accessor, "bufferViews": pygltflib.BufferView,
                "buffers": pygltflib.Buffer, "meshes": pygltflib.Mesh, "nodes": pygltflib.Node,
                "scenes": pygltflib.Scene, "materials": pygltflib.Material,
                "textures": pygltflib.Texture, "images": pygltflib.Image, "samplers": pygltflib.Sampler,
                "cameras": pygltflib.Camera}


def _typed_document(document: dict, source: str) -> pygltflib.GLTF2:
    gltf = pygltflib.GLTF2()
    gltf.scene = document.get("scene")
    for key, cls in _COLLECTIONS.items():
        items = document.get(key, [])
        if not isinstance(items, list):
            raise TesseraError(source, f"'{key}' is not a list")
        if len(items) > MAX_ELEMENTS:
            raise TesseraError(source, f"glTF has {len(items)} {key}, more than the {MAX_ELEMENTS} supported")
        names = {f.name for f in dataclasses.fields(cls)}
        typed = []
        for number, item in enumerate(items):
            if not isinstance(item, dict):
                raise TesseraError(source, f"{key}[{number}] is not an object")
            typed.append(cls(**{k: v for k, v in item.items() if k in names}))
        setattr(gltf, key, typed)
    return gltf


def _decode_data_uri(uri: str, source: str, what: str) -> bytes:
    header, comma, payload = uri.partition(",")
    if not comma or not header.endswith(";base64"):
        raise TesseraError(source, f"{what}: data uri is not base64")
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise TesseraError(source, f"{what}: bad base64 in data uri") from None


def load_gltf(path: Path, data: bytes, budget: MeshBudget) -> LoadedModel:
    document = _Document(path, data, budget)
    meshes = document.items("meshes")
    model = LoadedModel(path.stem, [], [], source_meshes=len(meshes))
    model.materials = _materials(document, model)
    in_materials = {what for m in model.materials for what in m.unsupported}
    for extension in document.json.get("extensionsUsed", []):
        if extension not in READ_EXTENSIONS and extension not in in_materials:  # those are listed per material
            model.note_unsupported(f"glTF extension {extension}")
    default_material = None
    totals = [0, 0]
    cache: dict[int, list[Part]] = {}
    unplaced: dict[int, list[int | None]] = {}  # mesh -> its parts' indices in model.unplaced
    instance = 0
    for node_number, world in _scene_nodes(document):
        node = document.items("nodes")[node_number]
        _place_camera_and_light(document, model, node, node_number, world)
        if _get(node, "mesh") is None:
            continue
        instance += 1
        budget.check_instances(document.source, instance)
        mesh_number = document.index(_get(node, "mesh"), "meshes", f"node {node_number}")
        if mesh_number not in cache:
            cache[mesh_number] = _mesh_parts(document, mesh_number, model)
        placed = unplaced.setdefault(mesh_number, [None] * len(cache[mesh_number]))
        for number, part in enumerate(cache[mesh_number]):
            totals[0] += len(part.positions)
            totals[1] += len(part.indices) // 3
            budget.check_counts(document.source, *totals)
            if part.material < 0:
                if default_material is None:
                    default_material = len(model.materials)
                    model.materials.append(SurfaceMaterial(name="default", shading="metallic_roughness"))
                part = cache[mesh_number][number] = dataclasses.replace(part, material=default_material)
            placed[number] = model.place(part, world, placed[number])  # a mesh used again is shared
    return model


def _place_camera_and_light(document: _Document, model: LoadedModel, node, number: int, world: np.ndarray) -> None:
    """A node's camera and KHR_lights_punctual light, placed by its world matrix: both look
    down the node's -Z axis."""
    position = tuple(float(v) for v in world[:3, 3])
    forward = -world[:3, 2]
    length = float(np.linalg.norm(forward))
    direction = tuple(float(v) for v in forward / length) if length > 1e-12 else (0.0, 0.0, -1.0)
    if _get(node, "camera") is not None:
        camera_number = document.index(_get(node, "camera"), "cameras", f"node {number}")
        camera = document.json["cameras"][camera_number]
        perspective = camera.get("perspective") if isinstance(camera, dict) else None
        if camera.get("type") == "perspective" and isinstance(perspective, dict):
            label = f"camera {camera_number}"
            yfov = _float(document, perspective.get("yfov"), f"{label} yfov", 1e-6, 3.14)
            near = _float(document, perspective.get("znear"), f"{label} znear", 1e-9, 1e12)
            far = perspective.get("zfar")
            far = None if far is None else _float(document, far, f"{label} zfar", near * (1 + 1e-6), 1e15)
            target = tuple(p + d for p, d in zip(position, direction))
            model.cameras.append(FileCamera(str(_get(node, "name", f"camera{camera_number}")), position, target,
                                            float(np.degrees(yfov)), near, far))
        else:
            model.note_unsupported(f"{camera.get('type', 'unknown') if isinstance(camera, dict) else 'bad'} camera "
                                   f"{camera_number} (only perspective cameras are used)")
    extensions = _get(node, "extensions", {})
    punctual = extensions.get("KHR_lights_punctual") if isinstance(extensions, dict) else None
    if isinstance(punctual, dict) and "light" in punctual:
        model.lights.append(_punctual_light(document, punctual["light"], position, direction))


def _punctual_light(document: _Document, number, position, direction) -> FileLight:
    lights = document.json.get("extensions", {}).get("KHR_lights_punctual", {})
    lights = lights.get("lights", []) if isinstance(lights, dict) else []
    if not isinstance(lights, list) or not _is_int(number) or not 0 <= number < len(lights) \
            or not isinstance(lights[number], dict):
        document.fail(f"KHR_lights_punctual light {number!r} does not exist")
    light, label = lights[number], f"KHR_lights_punctual light {number}"
    kind = light.get("type")
    if kind not in ("directional", "point", "spot"):
        document.fail(f"{label}: type {kind!r} is not directional, point or spot")
    color = tuple(_floats(document, light.get("color", [1.0, 1.0, 1.0]), 3, f"{label} color", 0.0, 1.0))
    intensity = _float(document, light.get("intensity", 1.0), f"{label} intensity", 0.0, 1e9)
    light_range = light.get("range")
    light_range = None if light_range is None else _float(document, light_range, f"{label} range", 1e-9, 1e12)
    inner, outer = 0.0, 45.0
    if kind == "spot":
        spot = light.get("spot", {})
        if not isinstance(spot, dict):
            document.fail(f"{label}: spot is not an object")
        outer = float(np.degrees(_float(document, spot.get("outerConeAngle", np.pi / 4), f"{label} outerConeAngle",
                                        1e-6, np.pi / 2)))
        inner = float(np.degrees(_float(document, spot.get("innerConeAngle", 0.0), f"{label} innerConeAngle",
                                        0.0, np.radians(outer))))
    return FileLight(str(light.get("name", f"light{number}")), kind, position, direction, color, intensity,
                     light_range, inner, outer)


def _scene_nodes(document: _Document):
    """(node, world matrix) for every node of the scene, refusing cycles and nodes with two
    parents (glTF requires a forest; a DAG could also blow up the work)."""
    nodes = document.items("nodes")
    roots = _scene_roots(document)
    parent_of: dict[int, int] = {}
    stack = [(root, np.eye(4), None) for root in reversed(roots)]
    seen: set[int] = set()
    while stack:
        number, parent_world, parent = stack.pop()
        if number in seen:
            why = "cycle" if parent is not None and _is_ancestor(number, parent, parent_of) else "second parent"
            document.fail(f"node graph: node {number} is reached twice ({why} via node {parent})")
        seen.add(number)
        if parent is not None:
            parent_of[number] = parent
        node = nodes[number]
        world = parent_world @ _local_matrix(document, node, number)
        yield number, world
        children = _get(node, "children", [])
        if not isinstance(children, list):
            document.fail(f"node {number}: children is not a list")
        for child in reversed(children):
            stack.append((document.index(child, "nodes", f"node {number} child"), world, number))


def _is_ancestor(candidate: int, node: int, parent_of: dict[int, int]) -> bool:
    steps = 0
    while node is not None and steps <= len(parent_of) + 1:
        if node == candidate:
            return True
        node, steps = parent_of.get(node), steps + 1
    return False


def _scene_roots(document: _Document) -> list[int]:
    scenes = document.items("scenes")
    if scenes:
        chosen = _get(document.gltf, "scene", 0)
        number = document.index(chosen, "scenes", "scene")
        roots = _get(scenes[number], "nodes", [])
        if not isinstance(roots, list):
            document.fail(f"scene {number}: nodes is not a list")
        return [document.index(r, "nodes", f"scene {number}") for r in roots]
    nodes = document.items("nodes")
    children = set()
    for node in nodes:
        kids = _get(node, "children", [])
        if isinstance(kids, list):
            children.update(k for k in kids if _is_int(k))
    return [n for n in range(len(nodes)) if n not in children]


def _local_matrix(document: _Document, node, number: int) -> np.ndarray:
    matrix = _get(node, "matrix")
    if matrix is not None:
        values = _numbers(document, matrix, 16, f"node {number} matrix")
        return values.reshape(4, 4).T  # glTF stores column-major
    translation = _numbers(document, _get(node, "translation", [0, 0, 0]), 3, f"node {number} translation")
    rotation = _numbers(document, _get(node, "rotation", [0, 0, 0, 1]), 4, f"node {number} rotation")
    scale = _numbers(document, _get(node, "scale", [1, 1, 1]), 3, f"node {number} scale")
    return trs_matrix(translation, rotation, scale)


def _numbers(document: _Document, values, count: int, what: str) -> np.ndarray:
    if not isinstance(values, list) or len(values) != count or \
            not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        document.fail(f"{what}: expected {count} numbers")
    array = np.array(values, np.float64)
    if not np.isfinite(array).all():
        document.fail(f"{what}: non-finite number")
    return array


def _mesh_parts(document: _Document, mesh_number: int, model: LoadedModel) -> list[Part]:
    mesh = document.items("meshes")[mesh_number]
    primitives = _get(mesh, "primitives", [])
    if not isinstance(primitives, list):
        document.fail(f"mesh {mesh_number}: primitives is not a list")
    document.primitive_total += len(primitives)
    if document.primitive_total > MAX_ELEMENTS:
        document.fail(f"more than {MAX_ELEMENTS} mesh primitives")
    name = _get(mesh, "name", f"mesh{mesh_number}")
    parts = []
    for number, primitive in enumerate(primitives):
        part = _primitive_part(document, primitive, f"{name}[{number}]" if len(primitives) > 1 else str(name),
                               f"mesh {mesh_number} primitive {number}", model)
        if part is not None:
            model.attributes.add(part)
            parts.append(part)
    return parts


def _primitive_part(document: _Document, primitive, name: str, label: str, model: LoadedModel) -> Part | None:
    mode = _get(primitive, "mode", MODE_TRIANGLES)
    if mode not in (0, 1, 2, 3, MODE_TRIANGLES, MODE_STRIP, MODE_FAN):
        document.fail(f"{label}: unknown mode {mode!r}")
    attrs = _get(primitive, "attributes")
    if mode < MODE_TRIANGLES:
        # Points and lines have no surface to light: tessera's techniques shade triangles.
        model.note_unsupported(f"primitive mode {LINE_AND_POINT_MODES[mode]} (not drawn: tessera draws surfaces)")
        return None
    if attrs is None or _get(attrs, "POSITION") is None:
        return None
    for key in attrs if isinstance(attrs, dict) else ():
        if key not in READ_ATTRIBUTES and not key.startswith("_"):
            model.note_unsupported(f"vertex attribute {key}")
    if _get(primitive, "targets"):
        model.note_unsupported("morph targets (the base shape is drawn)")
    positions = document.accessor(_get(attrs, "POSITION"), f"{label} POSITION", (3,))
    count = len(positions)
    normals = _optional(document, attrs, "NORMAL", (3,), count, label)
    tangents = _optional(document, attrs, "TANGENT", (4,), count, label)
    uvs = _flip_v(_optional(document, attrs, "TEXCOORD_0", (2,), count, label))
    uvs1 = _flip_v(_optional(document, attrs, "TEXCOORD_1", (2,), count, label))
    colors = _optional(document, attrs, "COLOR_0", (3, 4), count, label)
    if colors is not None and colors.shape[1] == 3:
        colors = np.column_stack([colors, np.ones(len(colors))])
    if _get(primitive, "indices") is not None:
        indices = document.accessor(_get(primitive, "indices"), f"{label} indices", (1,)).ravel()
        if indices.dtype.kind == "f":
            document.fail(f"{label}: indices accessor holds floats")
    else:
        indices = np.arange(count, dtype=np.int64)
    indices = _triangle_list(indices.astype(np.int64), mode)
    material = _get(primitive, "material")
    material = -1 if material is None else document.index(material, "materials", label)
    return Part(name, positions, indices, normals, uvs, tangents, material, uvs1, colors)


def _flip_v(uvs: np.ndarray | None) -> np.ndarray | None:
    """glTF's UV origin is top-left; tessera's bottom-left."""
    return None if uvs is None else np.column_stack([uvs[:, 0], 1.0 - uvs[:, 1]])


def _optional(document, attrs, key, widths, count, label):
    number = _get(attrs, key)
    if number is None:
        return None
    values = document.accessor(number, f"{label} {key}", widths)
    if len(values) != count:
        document.fail(f"{label}: {key} has {len(values)} elements but POSITION has {count}")
    return values


def _triangle_list(indices: np.ndarray, mode: int) -> np.ndarray:
    """Strips and fans become plain triangles (strip winding alternates, so odd ones swap)."""
    if mode == MODE_TRIANGLES:
        return indices[: len(indices) - len(indices) % 3]
    if len(indices) < 3:
        return np.zeros(0, np.int64)
    i = np.arange(len(indices) - 2)
    if mode == MODE_FAN:
        return np.stack([np.full_like(i, indices[0]), indices[i + 1], indices[i + 2]], axis=1).ravel()
    even = (i % 2) == 0
    a = np.where(even, indices[i], indices[i + 1])
    b = np.where(even, indices[i + 1], indices[i])
    return np.stack([a, b, indices[i + 2]], axis=1).ravel()


# --------------------------------------------------------------------------------------------
# Materials, textures and images


# Extensions tessera reads; any other one a file uses is listed as unsupported (once).
READ_EXTENSIONS = {"KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_lights_punctual",
                   "KHR_mesh_quantization"}
_WRAPS = {10497: "repeat", 33071: "clamp", 33648: "mirror"}
_FILTERS = {9728: "nearest", 9729: "linear", 9984: "nearest_mipmap_nearest", 9985: "linear_mipmap_nearest",
            9986: "nearest_mipmap_linear", 9987: "linear_mipmap_linear"}
_IMAGE_TYPES = ("image/png", "image/jpeg")  # the glTF core image formats (KTX2, WebP come by extension)


def _materials(document: _Document, model: LoadedModel) -> list[SurfaceMaterial]:
    return [_material(document, model, number, material)
            for number, material in enumerate(document.items("materials"))]


def _material(document: _Document, model: LoadedModel, number: int, material) -> SurfaceMaterial:
    """One glTF material in tessera's vocabulary (scene/material.py), every value checked."""
    name = str(_get(material, "name", f"material{number}"))
    label = f"material {number} ({name})"
    unsupported: list[str] = []
    pbr = _get(material, "pbrMetallicRoughness", {})
    if not isinstance(pbr, (dict, pygltflib.PbrMetallicRoughness)):
        document.fail(f"{label}: pbrMetallicRoughness is not an object")
    factor = _floats(document, _get(pbr, "baseColorFactor", [1.0, 1.0, 1.0, 1.0]), 4, f"{label} baseColorFactor", 0.0, 1.0)
    emissive = _floats(document, _get(material, "emissiveFactor", [0.0, 0.0, 0.0]), 3, f"{label} emissiveFactor", 0.0, 1.0)
    extensions = _get(material, "extensions", {})
    if not isinstance(extensions, dict):
        document.fail(f"{label}: extensions is not an object")
    strength = 1.0
    for extension, content in extensions.items():
        if extension == "KHR_materials_emissive_strength" and isinstance(content, dict):
            strength = _float(document, content.get("emissiveStrength", 1.0), f"{label} emissiveStrength", 0.0, 1e6)
        else:
            unsupported.append(str(extension))
    mode = _get(material, "alphaMode", "OPAQUE")
    if mode not in ("OPAQUE", "MASK", "BLEND"):
        document.fail(f"{label}: alphaMode {mode!r} is not OPAQUE, MASK or BLEND")
    texture = _TextureReader(document, model, label, unsupported)
    normal_info, occlusion_info = _get(material, "normalTexture"), _get(material, "occlusionTexture")
    return SurfaceMaterial(
        name=name,
        albedo=texture.read(_get(pbr, "baseColorTexture"), "baseColorTexture"),
        albedo_color=tuple(factor[:3]), opacity=factor[3],
        normal=texture.read(normal_info, "normalTexture"),
        normal_scale=_float(document, _get(normal_info, "scale", 1.0), f"{label} normalTexture scale", -1e6, 1e6)
        if normal_info is not None else 1.0,
        occlusion=texture.read(occlusion_info, "occlusionTexture"),
        occlusion_strength=_float(document, _get(occlusion_info, "strength", 1.0), f"{label} occlusion strength", 0.0, 1.0)
        if occlusion_info is not None else 1.0,
        emissive=texture.read(_get(material, "emissiveTexture"), "emissiveTexture"),
        emissive_color=tuple(c * strength for c in emissive),
        metallic=_float(document, _get(pbr, "metallicFactor", 1.0), f"{label} metallicFactor", 0.0, 1.0),
        roughness=_float(document, _get(pbr, "roughnessFactor", 1.0), f"{label} roughnessFactor", 0.0, 1.0),
        metallic_roughness=texture.read(_get(pbr, "metallicRoughnessTexture"), "metallicRoughnessTexture"),
        alpha_mode=mode.lower(),
        alpha_cutoff=_float(document, _get(material, "alphaCutoff", 0.5), f"{label} alphaCutoff", 0.0, 1e6),
        double_sided=_get(material, "doubleSided", False) is True,
        shading="metallic_roughness",
        unsupported=tuple(unsupported),
    )


class _TextureReader:
    """textureInfo objects of one material -> TextureRefs; images become files or the model's
    embedded images (a bufferView or a data: uri), each decoded from the file once."""

    def __init__(self, document: _Document, model: LoadedModel, label: str, unsupported: list[str]):
        self.document, self.model, self.label, self.unsupported = document, model, label, unsupported

    def read(self, info, slot: str) -> TextureRef | None:
        if info is None:
            return None
        document = self.document
        if not isinstance(info, dict):
            document.fail(f"{self.label}: {slot} is not an object")
        number = document.index(info.get("index"), "textures", f"{self.label} {slot}")
        texcoord = document.integer(info.get("texCoord", 0), f"{self.label} {slot} texCoord", 0, 2**31)
        transform = UvTransform()
        extensions = info.get("extensions", {})
        if not isinstance(extensions, dict):
            document.fail(f"{self.label}: {slot} extensions is not an object")
        for name, content in extensions.items():
            if name == "KHR_texture_transform" and isinstance(content, dict):
                transform = self._transform(content, slot)
                texcoord = document.integer(content.get("texCoord", texcoord), f"{self.label} {slot} texCoord",
                                            0, 2**31)
            else:
                self._note(f"{name} on {slot}")
        if texcoord > 1:
            self._note(f"TEXCOORD_{texcoord} on {slot} (TEXCOORD_0 is used: tessera reads two UV sets)")
            texcoord = 0
        texture = document.items("textures")[number]
        source = _get(texture, "source")
        texture_extensions = _get(texture, "extensions", {})
        if not isinstance(texture_extensions, dict):
            document.fail(f"texture {number}: extensions is not an object")
        for name in texture_extensions:
            self._note(f"{name} (texture {number})")
        if source is None:
            self._note(f"texture {number} without a core image source ({slot} left out)")
            return None
        image_number = document.index(source, "images", f"texture {number}")
        sampler = self._sampler(_get(texture, "sampler"), number)
        location = self._image(image_number)
        if location is None:
            return None
        path, embedded, stated = location
        return TextureRef(path=path, embedded=embedded, stated=stated, texcoord=texcoord, transform=transform,
                          sampler=sampler)

    def _note(self, what: str) -> None:
        if what not in self.unsupported:
            self.unsupported.append(what)

    def _transform(self, content: dict, slot: str) -> UvTransform:
        label = f"{self.label} {slot} KHR_texture_transform"
        offset = _floats(self.document, content.get("offset", [0.0, 0.0]), 2, f"{label} offset", -1e6, 1e6)
        scale = _floats(self.document, content.get("scale", [1.0, 1.0]), 2, f"{label} scale", -1e6, 1e6)
        rotation = _float(self.document, content.get("rotation", 0.0), f"{label} rotation", -1e6, 1e6)
        return UvTransform(offset=tuple(offset), rotation=rotation, scale=tuple(scale))

    def _sampler(self, number, texture_number: int) -> Sampler:
        if number is None:
            return Sampler()
        document = self.document
        number = document.index(number, "samplers", f"texture {texture_number}")
        sampler = document.json["samplers"][number]
        if not isinstance(sampler, dict):
            document.fail(f"sampler {number} is not an object")
        codes = {key: sampler.get(key) for key in ("wrapS", "wrapT", "minFilter", "magFilter")}
        for key, table in (("wrapS", _WRAPS), ("wrapT", _WRAPS), ("minFilter", _FILTERS), ("magFilter", _FILTERS)):
            if codes[key] is not None and (not isinstance(codes[key], int) or codes[key] not in table):
                document.fail(f"sampler {number}: {key} {codes[key]!r} is not a glTF value")
        magnify = _FILTERS.get(codes["magFilter"], "linear")
        if magnify not in ("nearest", "linear"):
            document.fail(f"sampler {number}: magFilter {codes['magFilter']} is a mipmap filter")
        return Sampler(wrap_s=_WRAPS.get(codes["wrapS"], "repeat"), wrap_t=_WRAPS.get(codes["wrapT"], "repeat"),
                       min_filter=_FILTERS.get(codes["minFilter"], "linear_mipmap_linear"), mag_filter=magnify)

    def _image(self, number: int):
        """(path, embedded name, stated) of image `number`; None (and listed) if tessera
        cannot decode its type."""
        document, model = self.document, self.model
        image = document.items("images")[number]
        uri, view, mime = _get(image, "uri"), _get(image, "bufferView"), _get(image, "mimeType")
        if mime is not None and mime not in _IMAGE_TYPES:
            self._note(f"image {number} of type {mime}")
            return None
        if isinstance(uri, str) and not uri.startswith("data:"):
            relative = urllib.parse.unquote(uri)
            if "://" in relative:
                document.fail(f"image {number}: only relative file uris are allowed, not {uri!r}")
            return resolve_texture_path(document.path.parent, relative), None, relative
        name = _embedded_name(document, image, number)
        if name not in model.images:
            if isinstance(uri, str):
                data = _decode_data_uri(uri, document.source, f"image {number}")
            elif view is not None:
                data = document.view_bytes(view, f"image {number}")
            else:
                document.fail(f"image {number} has neither a uri nor a bufferView")
            model.images[name] = EmbeddedImage(name, data, mime)
        return None, name, f"embedded:{name}"


def _embedded_name(document: _Document, image, number: int) -> str:
    """An image's name if the file gives it one no other image has, else image<N>."""
    name = _get(image, "name")
    if isinstance(name, str) and name and "\0" not in name:
        same = [i for i, other in enumerate(document.items("images")) if _get(other, "name") == name]
        if same == [number]:
            return name
    return f"image{number}"


def _float(document: _Document, value, what: str, low: float, high: float) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not low <= value <= high:
        document.fail(f"{what}: {value!r} is not a number in {low:g}..{high:g}")
    return float(value)


def _floats(document: _Document, values, count: int, what: str, low: float, high: float) -> list[float]:
    if not isinstance(values, list) or len(values) != count:
        document.fail(f"{what}: expected {count} numbers")
    return [_float(document, v, what, low, high) for v in values]
