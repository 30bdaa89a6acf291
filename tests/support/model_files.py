"""Model files the tests write: glTF (every map kind, many materials), OBJ + MTL, FBX with an
embedded texture, and the images they use. Shared by tests/unit and tests/gl (tests/conftest.py
puts this folder on sys.path)."""

from __future__ import annotations

import base64
import io
import json
import struct

import numpy as np


class GltfWriter:
    """Builds a tiny glTF document with one buffer from numpy arrays."""

    def __init__(self):
        self.blob = bytearray()
        self.doc = {"asset": {"version": "2.0"}, "buffers": [], "bufferViews": [], "accessors": [],
                    "meshes": [], "nodes": [], "scenes": [{"nodes": []}], "scene": 0}

    def view(self, raw: bytes, stride: int | None = None) -> int:
        self.blob += bytes(-len(self.blob) % 4)
        view = {"buffer": 0, "byteOffset": len(self.blob), "byteLength": len(raw)}
        if stride:
            view["byteStride"] = stride
        self.blob += raw
        self.doc["bufferViews"].append(view)
        return len(self.doc["bufferViews"]) - 1

    def accessor(self, array, kind: str, component: int = 5126, **extra) -> int:
        array = np.asarray(array)
        assert array.dtype == {5126: np.float32, 5123: np.uint16}.get(component, array.dtype)
        view = self.view(array.tobytes())
        count = len(array)
        self.doc["accessors"].append({"bufferView": view, "componentType": component, "count": count,
                                      "type": kind, **extra})
        return len(self.doc["accessors"]) - 1

    def mesh(self, attributes: dict, indices=None, mode=None, material=None) -> int:
        primitive = {"attributes": attributes}
        if indices is not None:
            primitive["indices"] = self.accessor(np.asarray(indices, np.uint16), "SCALAR", 5123)
        if mode is not None:
            primitive["mode"] = mode
        if material is not None:
            primitive["material"] = material
        self.doc["meshes"].append({"primitives": [primitive]})
        return len(self.doc["meshes"]) - 1

    def node(self, root=True, **fields) -> int:
        self.doc["nodes"].append(fields)
        number = len(self.doc["nodes"]) - 1
        if root:
            self.doc["scenes"][0]["nodes"].append(number)
        return number

    def finish(self, uri=None) -> dict:
        self.doc["buffers"] = [{"byteLength": len(self.blob)}]
        if uri is not None:
            self.doc["buffers"][0]["uri"] = uri
        return self.doc

    def write_gltf(self, path, embed=True):
        if embed:
            uri = "data:application/octet-stream;base64," + base64.b64encode(bytes(self.blob)).decode()
        else:
            uri = path.stem + ".bin"
            (path.parent / uri).write_bytes(bytes(self.blob))
        path.write_text(json.dumps(self.finish(uri)))
        return path

    def write_glb(self, path):
        text = json.dumps(self.finish()).encode()
        text += b" " * (-len(text) % 4)
        blob = bytes(self.blob) + bytes(-len(self.blob) % 4)
        body = struct.pack("<II", len(text), 0x4E4F534A) + text + struct.pack("<II", len(blob), 0x004E4942) + blob
        path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)
        return path


QUAD_POSITIONS = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
QUAD_UVS = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32)  # glTF: v points down the image
QUAD_INDICES = [0, 1, 2, 0, 2, 3]


def quad_writer(**node_fields) -> GltfWriter:
    writer = GltfWriter()
    attributes = {"POSITION": writer.accessor(QUAD_POSITIONS, "VEC3"),
                  "NORMAL": writer.accessor(np.tile(np.float32([0, 0, 1]), (4, 1)), "VEC3"),
                  "TEXCOORD_0": writer.accessor(QUAD_UVS, "VEC2")}
    writer.node(mesh=writer.mesh(attributes, QUAD_INDICES), **node_fields)
    return writer




# ---------------------------------------------------------------- images


def png_bytes(pixels: np.ndarray) -> bytes:
    """A PNG of (H, W, 3 or 4) uint8 pixels, row 0 at the top."""
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels, np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def quadrants(size: int = 16, colours=((230, 40, 30), (40, 200, 60), (30, 60, 220), (240, 220, 40))) -> np.ndarray:
    """An image of four flat quadrants (top-left, top-right, bottom-left, bottom-right): its
    texels can be told apart on screen and predicted exactly."""
    image = np.zeros((size, size, 3), np.uint8)
    half = size // 2
    for number, (rows, columns) in enumerate(((slice(0, half), slice(0, half)), (slice(0, half), slice(half, size)),
                                              (slice(half, size), slice(0, half)),
                                              (slice(half, size), slice(half, size)))):
        image[rows, columns] = colours[number]
    return image


# ---------------------------------------------------------------- glTF with every map kind


def every_map_gltf(folder) -> "Path":
    """A quad whose one material uses every glTF material feature tessera reads, with its images
    in every place a glTF can keep them: a bufferView (base colour), a data: uri (normal),
    external files (occlusion; emissive, with a space in its name; metallic-roughness), plus an
    extension tessera does not read (KHR_materials_sheen) that must be listed."""
    writer = quad_writer()
    primitive = writer.doc["meshes"][0]["primitives"][0]
    primitive["attributes"]["TEXCOORD_1"] = writer.accessor(QUAD_UVS * np.float32(0.5), "VEC2")
    colours = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.5]], np.float32)
    primitive["attributes"]["COLOR_0"] = writer.accessor(colours, "VEC4")
    primitive["material"] = 0
    flat_normal = np.full((4, 4, 3), (128, 128, 255), np.uint8)
    base_view = writer.view(png_bytes(quadrants()))
    (folder / "occlusion.png").write_bytes(png_bytes(np.full((4, 4, 3), 200, np.uint8)))
    (folder / "emissive map.png").write_bytes(png_bytes(np.full((4, 4, 3), (255, 128, 0), np.uint8)))
    (folder / "mr.png").write_bytes(png_bytes(np.full((4, 4, 3), (0, 128, 255), np.uint8)))
    writer.doc["images"] = [
        {"bufferView": base_view, "mimeType": "image/png", "name": "base"},
        {"uri": "data:image/png;base64," + base64.b64encode(png_bytes(flat_normal)).decode()},
        {"uri": "occlusion.png"}, {"uri": "emissive%20map.png"}, {"uri": "mr.png"}]
    writer.doc["samplers"] = [{"wrapS": 33071, "wrapT": 33648, "minFilter": 9728, "magFilter": 9728}]
    writer.doc["textures"] = [{"source": 0, "sampler": 0}] + [{"source": n} for n in range(1, 5)]
    writer.doc["extensionsUsed"] = ["KHR_texture_transform", "KHR_materials_emissive_strength", "KHR_materials_sheen"]
    writer.doc["materials"] = [{
        "name": "everything",
        "pbrMetallicRoughness": {
            "baseColorFactor": [0.9, 0.8, 0.7, 0.6],
            "baseColorTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                "offset": [0.25, 0.0], "rotation": 0.5, "scale": [0.5, 2.0]}}},
            "metallicFactor": 0.3, "roughnessFactor": 0.6,
            "metallicRoughnessTexture": {"index": 4, "texCoord": 1}},
        "normalTexture": {"index": 1, "scale": 0.7},
        "occlusionTexture": {"index": 2, "strength": 0.6},
        "emissiveTexture": {"index": 3}, "emissiveFactor": [1.0, 0.5, 0.25],
        "alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True,
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 3.0},
                       "KHR_materials_sheen": {"sheenColorFactor": [1, 1, 1]}}}]
    return writer.write_glb(folder / "every_map.glb")


# ---------------------------------------------------------------- many materials


def many_materials_gltf(folder, parts: int = 115, materials: int = 34, columns: int = 23,
                        cells_per_side: int = 1) -> "Path":
    """Like the 121k-triangle 2CylinderEngine.glb (115 meshes, 34 base-colour-factor materials):
    `parts` quads in a grid facing +Z, one mesh and node each (placed by the node's
    translation), part k drawn with material k % materials, whose colour is `part_colour(k)`.
    `cells_per_side` subdivides each quad (2 * cells^2 triangles a part) to reach any size."""
    writer = GltfWriter()
    n = cells_per_side
    grid = np.linspace(0.0, 0.9, n + 1, dtype=np.float32)
    xs, ys = np.meshgrid(grid, grid)
    positions = np.stack([xs.ravel(), ys.ravel(), np.zeros(xs.size, np.float32)], axis=1)
    normals = np.tile(np.float32([0, 0, 1]), (len(positions), 1))
    a = (np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]).ravel()
    indices = np.stack([a, a + 1, a + n + 2, a, a + n + 2, a + n + 1], axis=1).ravel()
    position_view = writer.accessor(positions, "VEC3", min=[0, 0, 0], max=[0.9, 0.9, 0])
    normal_view = writer.accessor(normals, "VEC3")
    writer.doc["materials"] = [{"name": f"paint{m}", "pbrMetallicRoughness": {
        "baseColorFactor": [*material_colour(m), 1.0], "metallicFactor": 0.0}} for m in range(materials)]
    for part in range(parts):
        mesh = writer.mesh({"POSITION": position_view, "NORMAL": normal_view}, indices, material=part % materials)
        row, column = divmod(part, columns)
        writer.node(mesh=mesh, name=f"part{part}", translation=[float(column), float(-row), 0.0])
    return writer.write_glb(folder / "many_materials.glb")


def material_colour(number: int) -> tuple[float, float, float]:
    """34 and more colours far apart: hue steps of the golden angle, two brightness levels."""
    import colorsys

    hue = (number * 0.618033988749895) % 1.0
    return colorsys.hsv_to_rgb(hue, 0.85, 0.9 if number % 2 == 0 else 0.6)


# ---------------------------------------------------------------- OBJ + MTL as real files write them


def obj_with_mtl(folder) -> "Path":
    """Two quads side by side with materials whose textures are named the way real exporters
    name them: a Windows path with a space and another letter case than on disk, quotes, and
    texture options; the MTL sets every key tessera reads."""
    textures = folder / "Textures"
    textures.mkdir(exist_ok=True)
    (textures / "wood grain.png").write_bytes(png_bytes(quadrants()))
    (folder / "Normal.PNG").write_bytes(png_bytes(np.full((4, 4, 3), (128, 128, 255), np.uint8)))
    (folder / "glow.png").write_bytes(png_bytes(np.full((4, 4, 3), (255, 200, 0), np.uint8)))
    (folder / "quads.mtl").write_text(
        "newmtl wood\nKa 0.2 0.2 0.2\nKd 0.8 0.7 0.6\nKs 0.5 0.4 0.3\nNs 64\nillum 2\n"
        "map_Kd .\\TEXTURES\\Wood Grain.PNG\nmap_Bump -bm 0.8 \"normal.png\"\nd 0.75\n"
        "newmtl lamp\nKd 1 1 1\nKe 0.9 0.8 0.1\nmap_Ke -o 0.5 0 -s 2 2 glow.png\nTr 0.25\n")
    (folder / "quads.obj").write_text(
        "mtllib quads.mtl\n"
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 1.1 0 0\nv 2.1 0 0\nv 2.1 1 0\nv 1.1 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
        "usemtl wood\nf 1/1/1 2/2/1 3/3/1 4/4/1\nusemtl lamp\nf 5/1/1 6/2/1 7/3/1 8/4/1\n")
    return folder / "quads.obj"


# ---------------------------------------------------------------- FBX with an embedded texture


def fbx_with_embedded_texture(folder, image: np.ndarray | None = None) -> "Path":
    """A 1 x 1 quad facing +Z (tessera's own FBX writer) whose material's diffuse texture is
    embedded in the file, named as if it had lived on the author's drive."""
    from tessera.assets.bake.fbx_writer import write_fbx
    from tessera.scene import primitives

    mesh = primitives.box((1.0, 1.0, 0.01), name="panel")
    image = quadrants() if image is None else image
    return write_fbx(folder / "embedded.fbx", [mesh], {0: ("C:\\art\\panel colour.png", png_bytes(image))})


# ---------------------------------------------------------------- glTF with the five PBR maps


FIVE_MAPS = ("baseColorTexture", "normalTexture", "occlusionTexture", "emissiveTexture", "metallicRoughnessTexture")


def five_maps_gltf(folder, leave_out: str | None = None, size: int = 64) -> "Path":
    """A 2 x 2 m quad facing +Z (x, y in -1..1, glTF u along +x, v down) whose material uses
    every map of the metallic-roughness model, each with a pattern of its own, so a test can see
    each applied where it should be: base colour in four quadrants; a normal map of vertical
    ridges over the whole quad; an occlusion map darkening a disc in the middle; an emissive
    square in the top-right corner; metalness on the left half (B) and roughness 0.3 at the top,
    0.8 at the bottom (G). `leave_out` (one of FIVE_MAPS) writes the same file without that map."""
    writer = GltfWriter()
    positions = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    attributes = {"POSITION": writer.accessor(positions, "VEC3", min=[-1, -1, 0], max=[1, 1, 0]),
                  "NORMAL": writer.accessor(np.tile(np.float32([0, 0, 1]), (4, 1)), "VEC3"),
                  "TEXCOORD_0": writer.accessor(QUAD_UVS, "VEC2")}
    writer.node(mesh=writer.mesh(attributes, QUAD_INDICES, material=0), name="panel")
    v, u = (np.mgrid[0:size, 0:size] + 0.5) / size  # image rows run down, as glTF's v does
    ridge = np.sin(2 * np.pi * 4 * u) * 0.55
    normal = np.stack([ridge, np.zeros_like(u), np.sqrt(1 - ridge ** 2)], axis=2)
    occlusion = np.where((u - 0.5) ** 2 + (v - 0.5) ** 2 < 0.2 ** 2, 0.15, 1.0)
    emissive = np.where((u > 0.75) & (v < 0.25), 1.0, 0.0)
    metal_rough = np.stack([np.zeros_like(u), np.where(v < 0.5, 0.3, 0.8), np.where(u < 0.5, 1.0, 0.0)], axis=2)
    images = {"baseColorTexture": quadrants(size), "normalTexture": (normal * 0.5 + 0.5) * 255,
              "occlusionTexture": np.repeat(occlusion[..., None], 3, axis=2) * 255,
              "emissiveTexture": np.repeat(emissive[..., None], 3, axis=2) * 255,
              "metallicRoughnessTexture": metal_rough * 255}
    material = {"name": "five maps", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1],
                                                              "metallicFactor": 1.0, "roughnessFactor": 1.0},
                "emissiveFactor": [1.0, 0.8, 0.3]}
    writer.doc["images"], writer.doc["textures"] = [], []
    for slot in FIVE_MAPS:
        if slot == leave_out:
            continue
        name = f"{slot}.png"
        (folder / name).write_bytes(png_bytes(np.round(images[slot]).astype(np.uint8)))
        writer.doc["images"].append({"uri": name})
        writer.doc["textures"].append({"source": len(writer.doc["images"]) - 1})
        info = {"index": len(writer.doc["textures"]) - 1}
        if slot in ("baseColorTexture", "metallicRoughnessTexture"):
            material["pbrMetallicRoughness"][slot] = info
        else:
            material[slot] = info
    if leave_out == "metallicRoughnessTexture":  # the factors alone: a rough dielectric
        material["pbrMetallicRoughness"]["metallicFactor"] = 0.0
    if leave_out == "emissiveTexture":  # the factor alone would make all of it glow
        del material["emissiveFactor"]
    writer.doc["materials"] = [material]
    return writer.write_gltf(folder / f"five_maps{'_without_' + leave_out if leave_out else ''}.gltf")


# ---------------------------------------------------------------- ASCII FBX


def _fbx_array(name, values, indent="\t\t"):
    values = list(values)
    return f"{indent}{name}: *{len(values)} {{\n{indent}\ta: {','.join(repr(float(v)) if isinstance(v, float) else str(v) for v in values)}\n{indent}}}\n"


def _fbx_layer(element, number, name, mapping, reference, values_name, values, index_name=None, index=None) -> str:
    """One LayerElement* record; `index` None writes no index array (even for IndexToDirect)."""
    return (f'\t\t{element}: {number} {{\n\t\t\tVersion: 101\n\t\t\tName: "{name}"\n'
            f'\t\t\tMappingInformationType: "{mapping}"\n\t\t\tReferenceInformationType: "{reference}"\n'
            + _fbx_array(values_name, np.ravel(values).tolist(), "\t\t\t")
            + (_fbx_array(index_name, index, "\t\t\t") if index is not None else "") + "\t\t}\n")


def ascii_fbx(vertices, polygon_vertex_index, translation=(0, 0, 0), rotation=(0, 0, 0), scaling=(1, 1, 1),
              unit_scale=100.0, up_axis=1, up_sign=1, front_axis=2, front_sign=1, uvs=None, uv_index=None,
              normals=None, uvs1=None, uv1_index=None, colors=None, color_index=None,
              color_mapping="ByPolygonVertex", texture_uv_set=None) -> str:
    """A minimal ASCII FBX 7.4 file: one geometry, one model node, connected to the root.
    `uvs1` is a second UV layer ("map2", layer 1); `colors` a LayerElementColor (IndexToDirect
    with `color_index`, Direct without); `texture_uv_set` adds a material whose diffuse colour
    is a texture naming that UV set."""
    array = _fbx_array
    layers = ""
    if normals is not None:
        layers += _fbx_layer("LayerElementNormal", 0, "", "ByPolygonVertex", "Direct", "Normals", normals)
    if uvs is not None:
        layers += _fbx_layer("LayerElementUV", 0, "map1", "ByPolygonVertex", "IndexToDirect", "UV", uvs,
                             "UVIndex", uv_index)
    if uvs1 is not None:
        layers += _fbx_layer("LayerElementUV", 1, "map2", "ByPolygonVertex", "IndexToDirect", "UV", uvs1,
                             "UVIndex", uv1_index)
    if colors is not None:
        layers += _fbx_layer("LayerElementColor", 0, "colorSet1", color_mapping,
                             "Direct" if color_index is None else "IndexToDirect", "Colors", colors,
                             "ColorIndex", color_index)
    material, material_links = "", ""
    if texture_uv_set is not None:
        material = f"""	Material: 300, "Material::painted", "" {{
		Version: 102
		ShadingModel: "lambert"
		Properties70:  {{
			P: "DiffuseColor", "Color", "", "A",1,1,1
		}}
	}}
	Texture: 400, "Texture::checker", "" {{
		Type: "TextureVideoClip"
		Version: 202
		TextureName: "Texture::checker"
		Properties70:  {{
			P: "UVSet", "KString", "", "", "{texture_uv_set}"
		}}
		FileName: "checker.png"
		RelativeFilename: "checker.png"
	}}
"""
        material_links = '\tC: "OO",300,200\n\tC: "OP",400,300, "DiffuseColor"\n'
    vec = lambda v: ",".join(str(float(x)) for x in v)  # noqa: E731
    return f"""; FBX 7.4.0 project file
FBXHeaderExtension:  {{
	FBXHeaderVersion: 1003
	FBXVersion: 7400
}}
GlobalSettings:  {{
	Version: 1000
	Properties70:  {{
		P: "UpAxis", "int", "Integer", "",{up_axis}
		P: "UpAxisSign", "int", "Integer", "",{up_sign}
		P: "FrontAxis", "int", "Integer", "",{front_axis}
		P: "FrontAxisSign", "int", "Integer", "",{front_sign}
		P: "CoordAxis", "int", "Integer", "",0
		P: "CoordAxisSign", "int", "Integer", "",1
		P: "UnitScaleFactor", "double", "Number", "",{unit_scale}
	}}
}}
Objects:  {{
	Geometry: 100, "Geometry::quad", "Mesh" {{
{array("Vertices", np.ravel(vertices).tolist())}{array("PolygonVertexIndex", polygon_vertex_index)}		GeometryVersion: 124
{layers}		Layer: 0 {{
			Version: 100
		}}
	}}
	Model: 200, "Model::quad", "Mesh" {{
		Version: 232
		Properties70:  {{
			P: "Lcl Translation", "Lcl Translation", "", "A",{vec(translation)}
			P: "Lcl Rotation", "Lcl Rotation", "", "A",{vec(rotation)}
			P: "Lcl Scaling", "Lcl Scaling", "", "A",{vec(scaling)}
		}}
	}}
{material}}}
Connections:  {{
	C: "OO",200,0
	C: "OO",100,200
{material_links}}}
"""


QUAD_FBX = dict(vertices=[[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], polygon_vertex_index=[0, 1, 2, -4])
