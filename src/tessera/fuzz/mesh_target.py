"""Atheris target for the model loaders and the mesh validator: only TesseraError may escape.

An input that starts like a model file (binary or ASCII FBX, GLB, a JSON object) is that file,
so real files serve as seeds as they are (`python -m tessera.fuzz` copies ../shared/testdata
in); any other input's first byte picks the format (0 OBJ, 1 glTF JSON, 2 GLB, 3 FBX, modulo
4) and the rest is the file. The loaders read paths (ufbx has no working in-memory loader in pyufbx 0.0.7),
so each input is written to one scratch file in a private temporary folder. A load that
succeeds is checked again against what validate_mesh promises.

Run:  python -m tessera.fuzz.mesh_target --seeds CORPUS [TESTDATA]   (write seed inputs)
      python -m tessera.fuzz.mesh_target -max_total_time=120 CORPUS  (libFuzzer flags pass through)
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError

SUFFIXES = (".obj", ".gltf", ".glb", ".fbx")
# Small budgets keep one execution fast whatever counts a mutated header claims.
FUZZ_MAX_VERTICES = 200_000
FUZZ_MAX_TRIANGLES = 400_000

_scratch = Path(tempfile.mkdtemp(prefix="tessera-mesh-fuzz-"))


def fuzz_one(data: bytes) -> None:
    from tessera.assets.models import load_model

    if not data:
        return
    suffix, body = _choose_format(data)
    path = _scratch / f"input{suffix}"
    path.write_bytes(body)
    try:
        mesh = load_model(path, max_vertices=FUZZ_MAX_VERTICES, max_triangles=FUZZ_MAX_TRIANGLES)
    except TesseraError as error:
        assert str(error).startswith(str(path)), str(error)
        return
    finally:
        path.unlink(missing_ok=True)
    _check_invariants(mesh)
    _decode_embedded_maps(mesh, path)


def _decode_embedded_maps(mesh, path: Path) -> None:
    """Every map naming an image the file embeds decodes, or fails as one line about the file."""
    from tessera.assets.maps import map_error, read_map

    for material in mesh.materials:
        for key, ref in material.maps().items():
            if ref.embedded is None:
                continue  # files beside a fuzz input do not exist
            try:
                read_map(ref, mesh.images)
            except TesseraError as error:
                assert map_error(path, material.name, key, ref, error).one_line().startswith(str(path))


_MAGIC_SUFFIXES = ((b"Kaydara FBX Binary", ".fbx"), (b"; FBX", ".fbx"), (b"glTF", ".glb"), (b"{", ".gltf"))


def _choose_format(data: bytes) -> tuple[str, bytes]:
    for magic, suffix in _MAGIC_SUFFIXES:
        if data.startswith(magic):
            return suffix, data
    return SUFFIXES[data[0] % len(SUFFIXES)], data[1:]


def _check_invariants(mesh) -> None:
    """What a successful load promises the renderer (checked independently of validate)."""
    count = mesh.vertex_count
    assert count <= FUZZ_MAX_VERTICES and mesh.triangle_count <= FUZZ_MAX_TRIANGLES
    for array, width in ((mesh.positions, 3), (mesh.normals, 3), (mesh.uvs, 2), (mesh.tangents, 4)):
        assert array.dtype == np.float32 and array.shape == (count, width)
        assert np.isfinite(array).all()
    assert mesh.indices.dtype == np.uint32 and len(mesh.indices) % 3 == 0
    assert len(mesh.indices) == 0 or int(mesh.indices.max()) < count
    for sub in mesh.submeshes:
        assert 0 <= sub.first <= sub.first + sub.count <= len(mesh.indices)
        assert 0 <= sub.material < len(mesh.materials)
    for array, width in ((mesh.uvs1, 2), (mesh.colors, 4)):
        assert array is None or (array.dtype == np.float32 and array.shape == (count, width) and np.isfinite(array).all())


def write_seeds(folder: Path, testdata: Path | None) -> int:
    """Seed inputs: small files of each format, plus the real test files when given."""
    folder.mkdir(parents=True, exist_ok=True)
    seeds = {
        "cube.obj": bytes([0]) + (b"v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nvt 0 0\nvt 1 1\nvn 0 0 -1\n"
                                  b"o a\nusemtl m\nf 1/1/1 -1/2/1 3/1/1 2/2/1\nf -4 -3 -2\n"),
        "quad.gltf": _tiny_gltf(),
    }
    if testdata is not None:
        for relative in ("gltf/BoxTextured.glb", "fbx/box.fbx", "fbx/boxWithCompressedCTypeArray.FBX",
                         "fbx/embedded_ascii_box.FBX", "fbx/spider.fbx", "fbx/box_orphant_embedded_texture.fbx",
                         "gltf/BoxTextured-embedded/BoxTextured.gltf",
                         "obj/concave_polygon.obj"):
            source = testdata / relative
            if source.is_file():  # recognised by their magic; OBJ has none: its format byte first
                seeds[source.name] = (bytes([0]) if source.suffix == ".obj" else b"") + source.read_bytes()
    for name, data in seeds.items():
        (folder / name).write_bytes(data)
    return len(seeds)


def _tiny_gltf() -> bytes:
    import base64
    import json

    positions = np.float32([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]).tobytes()
    indices = np.uint16([0, 1, 2, 0, 2, 3]).tobytes()
    blob = positions + indices
    document = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [1, 0, 0], "children": [1]}, {"mesh": 0, "scale": [-1, 1, 1]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(positions)},
                        {"buffer": 0, "byteOffset": len(positions), "byteLength": len(indices)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    }
    return json.dumps(document).encode()


def main(argv: list[str] | None = None) -> None:
    argv = list(sys.argv if argv is None else argv)
    if len(argv) >= 3 and argv[1] == "--seeds":
        testdata = Path(argv[3]) if len(argv) > 3 else None
        print(f"wrote {write_seeds(Path(argv[2]), testdata)} seeds to {argv[2]}")
        return
    from tessera.fuzz import fuzz

    fuzz(fuzz_one, ["tessera.assets.models", *(f"tessera.assets.models.{m}" for m in
                                               ("common", "fbx", "fbx_document", "gltf", "obj", "triangulate")),
                    "tessera.assets.validate", "tessera.assets.maps", "tessera.scene.mesh_ops"], argv)


if __name__ == "__main__":
    main()
