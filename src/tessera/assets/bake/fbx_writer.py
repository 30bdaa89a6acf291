"""A small ASCII FBX 7.4 writer: triangle meshes with normals, UVs and one material each (with,
optionally, an embedded diffuse texture: the tests' FBX-with-embedded-texture file).

Only what the default scene needs, written the way Blender and the FBX SDK lay the file out,
so that the same loader path users' files take (ufbx) reads our columns. Axes and units are
declared explicitly (Y up, Z front, X right; 1 unit = 1 metre via UnitScaleFactor = 100 cm),
so a loader that converts to metres keeps our numbers unchanged.

Per-vertex data is written "ByVertice"/"Direct" (FBX's name for per-control-point), which maps
our indexed `Mesh` one to one: ufbx reports the same vertex and triangle counts we wrote.
Numbers are formatted with a fixed rule (float32 -> shortest round-trip repr), so the bytes are
the same on every run.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from tessera.io import atomic_write
from tessera.scene.mesh import Mesh

FBX_VERSION = 7400
CREATOR = "tessera baker"


def fbx_text(meshes: list[Mesh], diffuse_textures: dict[int, tuple[str, bytes]] | None = None) -> str:
    """The whole file as text: one Model + Geometry + Material per mesh, all under the root.
    `diffuse_textures` (mesh number -> file name and image bytes) embeds a diffuse texture in
    that mesh's material, as an FBX Video's Content (how exporters embed media)."""
    objects, connections = [], []
    diffuse_textures = diffuse_textures or {}
    for i, mesh in enumerate(meshes):
        geometry_id, model_id, material_id = 1_000_000 + 10 * i, 2_000_000 + 10 * i, 3_000_000 + 10 * i
        objects += [_geometry(geometry_id, mesh), _model(model_id, mesh.name), _material(material_id, mesh)]
        connections += [f'\tC: "OO",{model_id},0', f'\tC: "OO",{geometry_id},{model_id}',
                        f'\tC: "OO",{material_id},{model_id}']
        if i in diffuse_textures:
            texture_id, video_id = 4_000_000 + 10 * i, 5_000_000 + 10 * i
            name, data = diffuse_textures[i]
            objects += [_video(video_id, name, data), _texture(texture_id, name)]
            connections += [f'\tC: "OP",{texture_id},{material_id}, "DiffuseColor"',
                            f'\tC: "OO",{video_id},{texture_id}']
    parts = [_header(), _global_settings(), _definitions(len(meshes), len(diffuse_textures)),
             "Objects:  {\n" + "".join(objects) + "}\n",
             "Connections:  {\n" + "\n".join(connections) + "\n}\n"]
    return "".join(parts)


def write_fbx(path: str | os.PathLike, meshes: list[Mesh],
              diffuse_textures: dict[int, tuple[str, bytes]] | None = None) -> Path:
    for mesh in meshes:
        assert mesh.indices.size % 3 == 0 and mesh.vertex_count > 0, mesh.name
    return atomic_write(path, fbx_text(meshes, diffuse_textures).encode("ascii"))


def _header() -> str:
    return (f"; FBX 7.4.0 project file\n; Created by {CREATOR}\n\n"
            "FBXHeaderExtension:  {\n\tFBXHeaderVersion: 1003\n"
            f"\tFBXVersion: {FBX_VERSION}\n\tCreator: \"{CREATOR}\"\n}}\n")


def _global_settings() -> str:
    settings = [("UpAxis", 1), ("UpAxisSign", 1), ("FrontAxis", 2), ("FrontAxisSign", 1), ("CoordAxis", 0),
                ("CoordAxisSign", 1), ("OriginalUpAxis", 1), ("OriginalUpAxisSign", 1)]
    lines = [f'\t\tP: "{name}", "int", "Integer", "",{value}' for name, value in settings]
    lines += ['\t\tP: "UnitScaleFactor", "double", "Number", "",100',
              '\t\tP: "OriginalUnitScaleFactor", "double", "Number", "",100']
    return "GlobalSettings:  {\n\tVersion: 1000\n\tProperties70:  {\n" + "\n".join(lines) + "\n\t}\n}\n"


def _definitions(count: int, textures: int = 0) -> str:
    types = [("GlobalSettings", 1), ("Model", count), ("Geometry", count), ("Material", count)]
    types += [("Texture", textures), ("Video", textures)] if textures else []
    body = "".join(f'\tObjectType: "{name}" {{\n\t\tCount: {n}\n\t}}\n' for name, n in types)
    return f"Definitions:  {{\n\tVersion: 100\n\tCount: {sum(n for _, n in types)}\n{body}}}\n"


def _geometry(object_id: int, mesh: Mesh) -> str:
    polygon_index = mesh.indices.astype(np.int64).reshape(-1, 3).copy()
    polygon_index[:, 2] = -polygon_index[:, 2] - 1  # FBX marks a polygon's last vertex as -(i + 1)
    return (f'\tGeometry: {object_id}, "Geometry::{mesh.name}", "Mesh" {{\n'
            + _array("Vertices", mesh.positions, 2)
            + _array("PolygonVertexIndex", polygon_index, 2)
            + "\t\tGeometryVersion: 124\n"
            + _layer_element("LayerElementNormal", "Normals", mesh.normals, name="")
            + _layer_element("LayerElementUV", "UV", mesh.uvs, name="UVMap")
            + "\t\tLayerElementMaterial: 0 {\n\t\t\tVersion: 101\n\t\t\tName: \"\"\n"
              "\t\t\tMappingInformationType: \"AllSame\"\n\t\t\tReferenceInformationType: \"IndexToDirect\"\n"
              "\t\t\tMaterials: *1 {\n\t\t\t\ta: 0\n\t\t\t}\n\t\t}\n"
            + "\t\tLayer: 0 {\n\t\t\tVersion: 100\n"
            + "".join(f'\t\t\tLayerElement:  {{\n\t\t\t\tType: "{kind}"\n\t\t\t\tTypedIndex: 0\n\t\t\t}}\n'
                      for kind in ("LayerElementNormal", "LayerElementMaterial", "LayerElementUV"))
            + "\t\t}\n\t}\n")


def _layer_element(element: str, array_name: str, values: np.ndarray, name: str) -> str:
    return (f"\t\t{element}: 0 {{\n\t\t\tVersion: 101\n\t\t\tName: \"{name}\"\n"
            "\t\t\tMappingInformationType: \"ByVertice\"\n\t\t\tReferenceInformationType: \"Direct\"\n"
            + _array(array_name, values, 3) + "\t\t}\n")


def _model(object_id: int, name: str) -> str:
    return (f'\tModel: {object_id}, "Model::{name}", "Mesh" {{\n\t\tVersion: 232\n\t\tProperties70:  {{\n'
            '\t\t\tP: "Lcl Translation", "Lcl Translation", "", "A",0,0,0\n'
            '\t\t\tP: "Lcl Rotation", "Lcl Rotation", "", "A",0,0,0\n'
            '\t\t\tP: "Lcl Scaling", "Lcl Scaling", "", "A",1,1,1\n'
            '\t\t}\n\t\tShading: T\n\t\tCulling: "CullingOff"\n\t}\n')


def _material(object_id: int, mesh: Mesh) -> str:
    name = mesh.materials[0].name if mesh.materials and mesh.materials[0].name else mesh.name
    color = mesh.materials[0].albedo_color if mesh.materials else (0.8, 0.8, 0.8)
    rgb = ",".join(_number(c) for c in color)
    return (f'\tMaterial: {object_id}, "Material::{name}", "" {{\n\t\tVersion: 102\n\t\tShadingModel: "lambert"\n'
            f'\t\tMultiLayer: 0\n\t\tProperties70:  {{\n\t\t\tP: "DiffuseColor", "Color", "", "A",{rgb}\n'
            '\t\t}\n\t}\n')


def _video(object_id: int, name: str, data: bytes) -> str:
    import base64

    return (f'\tVideo: {object_id}, "Video::{name}", "Clip" {{\n\t\tType: "Clip"\n'
            f'\t\tFilename: "{name}"\n\t\tRelativeFilename: "{name}"\n'
            f'\t\tContent: ,\n "{base64.b64encode(data).decode("ascii")}"\n\t}}\n')


def _texture(object_id: int, name: str) -> str:
    return (f'\tTexture: {object_id}, "Texture::{name}", "" {{\n\t\tType: "TextureVideoClip"\n\t\tVersion: 202\n'
            f'\t\tTextureName: "Texture::{name}"\n\t\tMedia: "Video::{name}"\n'
            f'\t\tFileName: "{name}"\n\t\tRelativeFilename: "{name}"\n\t}}\n')


def _array(name: str, values: np.ndarray, depth: int, per_line: int = 24) -> str:
    flat = np.asarray(values).ravel()
    if flat.dtype.kind == "f":
        items = [_number(v) for v in flat.astype(np.float32)]
    else:
        items = [str(int(v)) for v in flat]
    tab = "\t" * depth
    rows = [",".join(items[i:i + per_line]) for i in range(0, len(items), per_line)]
    body = (",\n" + tab + "\t").join(rows)
    return f"{tab}{name}: *{len(items)} {{\n{tab}\ta: {body}\n{tab}}}\n"


def _number(value) -> str:
    """Shortest text that reads back as the same float32: stable bytes, no needless digits."""
    value = np.float32(value)
    if value != 0 and abs(value) < 1e-4:
        return np.format_float_scientific(value, unique=True, trim="-")
    text = np.format_float_positional(value, unique=True, trim="-")
    return "0" if text == "-0" else text
