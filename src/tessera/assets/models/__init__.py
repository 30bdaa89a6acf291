"""Model files (FBX, glTF 2.0, OBJ) -> one validated `Mesh` per file.

All mesh nodes of a file are merged with their world transforms applied, in the convention of
`tessera.scene.mesh` (+Y up, metres, CCW front faces, bottom-left UV origin). There is one
SubMesh per (mesh part, material); materials carry texture references as the file states them
(embedded images as ``embedded:<name>``). Missing normals and tangents are generated, missing
UVs are zeros. Model files are untrusted: anything wrong ends in TesseraError(file, reason).
"""

from __future__ import annotations

import gc
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from tessera.assets.models.common import LoadedModel, assemble, read_regular_file
from tessera.assets.validate import DEFAULT_BUDGET, MeshBudget
from tessera.errors import TesseraError
from tessera.scene.mesh import Mesh

MODEL_SUFFIXES = (".fbx", ".gltf", ".glb", ".obj")


def load_model(path: str | os.PathLike, *, max_vertices: int = DEFAULT_BUDGET.max_vertices,
               max_triangles: int = DEFAULT_BUDGET.max_triangles) -> Mesh:
    """Load any supported model file as one Mesh (always validated)."""
    budget = MeshBudget(max_vertices, max_triangles, DEFAULT_BUDGET.max_bytes, DEFAULT_BUDGET.max_instances)
    path = Path(path)
    model = read_model(path, budget)
    return assemble(model, str(path), budget)


def inspect_model(path: str | os.PathLike) -> dict:
    """What `tessera inspect` shows for a model: counts and bounds of the loaded mesh, the
    attributes the *file* holds (before generation), its materials with every map and whether
    it loads (decoded for real, no GL), the images it embeds, its cameras and lights, and what
    it asks for that tessera does not draw."""
    from tessera.scene import orientation

    path = Path(path)
    model = read_model(path, DEFAULT_BUDGET)
    mesh = assemble(model, str(path), DEFAULT_BUDGET)
    low, high = mesh.bounds()
    materials = [_material_summary(m, mesh, path) for m in mesh.materials]
    unsupported = list(mesh.unsupported) + sorted({f"{what} (material {m.name})" for m in mesh.materials
                                                   for what in m.unsupported})
    return {
        "meshes": model.source_meshes,
        "submeshes": len(mesh.submeshes),
        "vertices": mesh.vertex_count,
        "triangles": mesh.triangle_count,
        "bounds": [[float(v) for v in low], [float(v) for v in high]],
        "attributes": model.attributes.as_dict(),
        "material_count": len(mesh.materials),
        "materials": materials,
        "textures": list(model.textures),
        "orientation": orientation.summary(mesh),  # an inside-out model lights plausibly and shows its inside
        "embedded_images": [f"embedded:{name}" for name in mesh.images],
        "cameras": [c.name for c in mesh.cameras],
        "lights": [f"{light.kind} '{light.name}'" for light in mesh.lights],
        "unsupported": unsupported,
        "files": [entry for m in materials for entry in m["maps"].values()],
        **model.details,
    }


def _material_summary(material, mesh: Mesh, path: Path) -> dict:
    from tessera.assets.maps import map_error, read_map

    maps = {}
    for key, ref in material.maps().items():
        entry = {"path": ref.shown, "role": key, "used_by": [material.name], "texcoord": ref.texcoord}
        if not ref.transform.is_identity:
            entry["transform"] = {"offset": list(ref.transform.offset), "rotation": ref.transform.rotation,
                                  "scale": list(ref.transform.scale)}
        try:
            image = read_map(ref, mesh.images)
            entry["ok"], entry["detail"] = True, f"{image.width}x{image.height}"
        except TesseraError as error:
            entry["ok"], entry["error"] = False, map_error(path, material.name, key, ref, error).one_line()
        maps[key] = entry
    return {"name": material.name, "albedo_color": list(material.albedo_color), "opacity": material.opacity,
            "metallic": material.metallic, "roughness": material.roughness,
            "emissive_color": list(material.emissive_color), "specular_color": list(material.specular_color),
            "shininess": material.shininess, "alpha_mode": material.alpha_mode,
            "double_sided": material.double_sided, "shading": material.shading, "maps": maps}


def read_model(path: Path, budget: MeshBudget) -> LoadedModel:
    """Parse a model file into parts (not yet merged or validated)."""
    from tessera.assets.models import fbx, gltf, obj  # imported here: ufbx is only needed for FBX

    data = _read_bytes(path, budget)
    kind = _format_of(path, data[:64])
    loaders = {"fbx": fbx.load_fbx, "gltf": gltf.load_gltf, "glb": gltf.load_gltf, "obj": obj.load_obj}
    with np.errstate(all="ignore"), _collector_paused():  # overflow to inf is caught later
        model = loaders[kind](path, data, budget)
    model.details = {"format": kind, **model.details}
    return model


@contextmanager
def _collector_paused():
    """Text parsers make millions of small lists; with the cyclic collector running, its
    repeated full passes over them took most of the time (2.4 s of a 3 s OBJ face parse)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def _read_bytes(path: Path, budget: MeshBudget) -> bytes:
    return read_regular_file(path, budget.max_bytes, str(path), "model file")


def _format_of(path: Path, head: bytes) -> str:
    """By content first (a misnamed file still loads), then by suffix."""
    from tessera.assets.models.fbx_document import BINARY_MAGIC

    if head.startswith(b"glTF"):
        return "glb"
    if head.startswith(BINARY_MAGIC):
        return "fbx"
    suffix = path.suffix.lower()
    if suffix in MODEL_SUFFIXES:
        return suffix[1:]
    if head.lstrip().startswith(b"; FBX"):
        return "fbx"
    raise TesseraError(path, f"unknown model format '{suffix}' (supported: {', '.join(MODEL_SUFFIXES)})")
