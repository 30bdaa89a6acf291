"""`tessera inspect` as users run it (a subprocess) on broken files and on real-world ones.

A malformed file of any kind must end with exit status 2 and exactly one line on stderr that
names the file — no traceback, no hang, and the file left exactly as it was. The broken files
are made here, from small valid ones, by the kinds of damage real files suffer: truncation,
wrong magic, absurd sizes, out-of-range indices, non-finite numbers.
"""

from __future__ import annotations

import hashlib
import io
import json
import struct
import subprocess
import sys
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

TIME_LIMIT_S = 20.0  # generous for a loaded CI machine; a healthy run takes well under a second


def run_inspect(path: Path, *extra: str) -> tuple[int, str, str, float]:
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "tessera", "inspect", str(path), *extra], capture_output=True,
                          text=True, timeout=60)
    return done.returncode, done.stdout, done.stderr, time.perf_counter() - start


# --------------------------------------------------------------------------------------------
# Valid seeds for the damage


def valid_dds() -> bytes:
    from tessera.assets.dds import dds_header

    pixels = np.arange(8 * 8 * 4, dtype=np.uint8).reshape(8, 8, 4)
    return dds_header("RGBA8", 8, 8, 1) + pixels.tobytes()


def valid_png() -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.zeros((8, 8, 3), np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def png_chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def valid_fbx() -> bytes:
    from tessera.assets.bake.fbx_writer import fbx_text
    from tessera.scene.primitives import box

    return fbx_text([box()]).encode("ascii")


def glb(json_doc: dict | bytes, version: int = 2, declared_length: int | None = None) -> bytes:
    payload = json_doc if isinstance(json_doc, bytes) else json.dumps(json_doc).encode()
    payload += b" " * (-len(payload) % 4)
    body = struct.pack("<I4s", len(payload), b"JSON") + payload
    length = 12 + len(body) if declared_length is None else declared_length
    return struct.pack("<4sII", b"glTF", version, length) + body


def patch(data: bytes, offset: int, fmt: str, value) -> bytes:
    return data[:offset] + struct.pack(fmt, value) + data[offset + struct.calcsize(fmt):]


def _fbx_case(name: str) -> bytes:
    text = valid_fbx().decode()
    if name == "index out of range":
        return text.replace("a: 0,1,-3,", "a: 0,999,-3,", 1).encode()
    if name == "nan vertex":
        head, rest = text.split("Vertices: *72 {\n\t\t\ta: ", 1)
        first_number, tail = rest.split(",", 1)
        return (head + "Vertices: *72 {\n\t\t\ta: nan," + tail).encode()
    raise AssertionError(name)


GLB_TRIANGLE = {"asset": {"version": "2.0"}, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
                "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
                "buffers": [{"byteLength": 42}], "bufferViews": [{"buffer": 0, "byteLength": 42}],
                "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                              {"bufferView": 0, "componentType": 5123, "count": 3, "type": "SCALAR",
                               "byteOffset": 36}]}

MALFORMED = {
    "empty.dds": lambda: b"",
    "truncated.dds": lambda: valid_dds()[:100],
    "wrong-magic.dds": lambda: b"XDS " + valid_dds()[4:],
    "absurd-size.dds": lambda: patch(patch(valid_dds(), 12, "<I", 0x7FFFFFFF), 16, "<I", 0x7FFFFFFF),
    "zero-width.dds": lambda: patch(valid_dds(), 16, "<I", 0),
    "short-data.dds": lambda: valid_dds()[:-7],
    "header-size.dds": lambda: patch(valid_dds(), 4, "<I", 125),
    "empty.png": lambda: b"",
    "truncated.png": lambda: valid_png()[:40],
    "wrong-magic.png": lambda: b"\x89PNX" + valid_png()[4:],
    "bomb.png": lambda: (b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 200000, 200000, 8, 2, 0, 0, 0))
                         + png_chunk(b"IDAT", zlib.compress(b"\0" * 64)) + png_chunk(b"IEND", b"")),
    "empty.fbx": lambda: b"",
    "garbage.fbx": lambda: bytes(range(256)) * 4,
    "truncated-ascii.fbx": lambda: valid_fbx()[:len(valid_fbx()) // 2],
    "index-out-of-range.fbx": lambda: _fbx_case("index out of range"),
    "nan-vertex.fbx": lambda: _fbx_case("nan vertex"),
    "binary-truncated.fbx": lambda: b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400) + b"\x10\x00\x00",
    "empty.glb": lambda: b"",
    "wrong-version.glb": lambda: glb(GLB_TRIANGLE, version=99),
    "absurd-length.glb": lambda: glb(GLB_TRIANGLE, declared_length=0x7FFFFFF0),
    "bad-json.glb": lambda: glb(b"{not json"),
    "missing-buffer.glb": lambda: glb(GLB_TRIANGLE),  # declares 42 bytes of buffer, has no BIN chunk
    "missing-buffer-file.gltf": lambda: json.dumps(dict(GLB_TRIANGLE, buffers=[{"byteLength": 42,
                                                                            "uri": "nowhere.bin"}])).encode(),
    "not-json.gltf": lambda: b"\x00\x01binary",
    "truncated.jpg": lambda: b"\xff\xd8\xff\xe0\x00\x10JFIF\x00",
    "garbage.tga": lambda: b"\x00\x00\x63" + b"\xff" * 15,
    "empty.obj": lambda: b"",
    "index-out-of-range.obj": lambda: b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
    "zero-index.obj": lambda: b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
    "nan.obj": lambda: b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "overflow.obj": lambda: b"v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "syntax.toml": lambda: b'format = "tessera.scene/1"\n[camera\n',
    "unknown-key.toml": lambda: b'format = "tessera.scene/1"\n[[object]]\nprimitve = "box"\n',
    "missing-file.toml": lambda: b'format = "tessera.scene/1"\n[[object]]\nmodel = "nowhere.fbx"\n',
    "binary.toml": lambda: bytes(range(256)),
    "empty.toml": lambda: b"",
}


@pytest.mark.parametrize("name", sorted(MALFORMED))
def test_malformed_files_end_in_one_line_and_exit_2(tmp_path, name):
    path = tmp_path / name
    path.write_bytes(MALFORMED[name]())
    before = hashlib.sha256(path.read_bytes()).hexdigest()
    code, out, err, elapsed = run_inspect(path)
    assert code == 2, (code, out, err)
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert "Traceback" not in err and "Traceback" not in out
    assert path.name in lines[0], lines[0]
    assert elapsed < TIME_LIMIT_S
    assert hashlib.sha256(path.read_bytes()).hexdigest() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]  # nothing written beside it


def seeds(testdata: Path) -> dict[str, bytes]:
    """One valid file per format, to be damaged in memory (the real files stay where they are)."""
    return {"seed.dds": valid_dds(), "seed.png": valid_png(), "seed-ascii.fbx": valid_fbx(),
            "seed-binary.fbx": (testdata / "fbx" / "box.fbx").read_bytes(),
            "seed.glb": (testdata / "gltf" / "BoxTextured.glb").read_bytes(),
            "seed.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n",
            "seed.toml": b'format = "tessera.scene/1"\n[sun]\ndirection = [0, -1, 0]\n[[object]]\n'
                         b'primitive = "box"\nargs = { size = [1, 2, 3] }\n'}


@pytest.mark.parametrize("seed", ["seed.dds", "seed.png", "seed-ascii.fbx", "seed-binary.fbx", "seed.glb", "seed.obj",
                                  "seed.toml"])
def test_bit_flips_and_truncations_load_or_fail_in_one_line(testdata, tmp_path, capsys, seed):
    """In process (same code path as the command, without an interpreter start per case)."""
    from tessera.cli import main

    data = seeds(testdata)[seed]
    rng = np.random.default_rng(len(data))
    path = tmp_path / seed
    outcomes = set()
    for case in range(60):
        damaged = bytearray(data)
        if case % 4 == 3:
            damaged = damaged[:int(rng.integers(0, len(data)))]
        else:
            for _ in range(1 + case % 3):
                position = int(rng.integers(0, len(data)))
                damaged[position] ^= 1 << int(rng.integers(0, 8))
        path.write_bytes(bytes(damaged))
        code = main(["inspect", str(path), "--json"])
        captured = capsys.readouterr()
        assert code in (0, 2), (case, code)
        if code == 2:
            assert len(captured.err.splitlines()) == 1 and seed in captured.err, captured.err
        else:
            assert captured.err == "" and json.loads(captured.out)["file"] == str(path)
        assert path.read_bytes() == bytes(damaged)
        outcomes.add(code)
    assert 2 in outcomes  # the damage did reach the checks


def test_a_scene_whose_texture_is_broken_reports_it_and_exits_2(tmp_path):
    (tmp_path / "bad.dds").write_bytes(b"DDS " + b"\0" * 10)
    scene = tmp_path / "scene.toml"
    scene.write_text('format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n[object.material]\n'
                     'albedo = "bad.dds"\n')
    code, out, err, _ = run_inspect(scene, "--json")
    assert code == 2 and len(err.splitlines()) == 1
    assert "scene.toml: 1 of 1 referenced files do not load (first: bad.dds:" in err
    (entry,) = json.loads(out)["files"]
    assert entry["path"] == "bad.dds" and entry["ok"] is False and "bad.dds" in entry["error"]


def test_unknown_extension_and_missing_file(tmp_path):
    (tmp_path / "notes.txt").write_text("hello")
    code, _, err, _ = run_inspect(tmp_path / "notes.txt")
    assert code == 2 and "cannot inspect .txt files" in err and len(err.splitlines()) == 1
    code, _, err, _ = run_inspect(tmp_path / "gone.dds")
    assert code == 2 and "gone.dds: no such file" in err


# --------------------------------------------------------------------------------------------
# Real-world files (../shared/testdata): figures as the README and the files declare them

DDS_EXPECTED = {  # file -> (format or None for "any uncompressed", width, height, levels)
    "fieldstone-rgba.dds": ("BC2", 512, 512, 10),
    "fieldstone-n.dds": ("BC5", 512, 512, 10),
    "texture_compression_rgba8.dds": (None, 128, 128, 1),
    "pf_uv_filtering_test.dds": (None, 128, 128, 1),
}
MODEL_EXPECTED = {  # file -> (source meshes, triangles or None)
    "fbx/box.fbx": (1, 12),
    "fbx/boxWithCompressedCTypeArray.FBX": (1, 12),
    "fbx/spider.fbx": (19, None),
    "fbx/embedded_ascii_box.FBX": (1, 12),
    "gltf/BoxTextured.glb": (1, 12),
    "gltf/BoxTextured-external/BoxTextured.gltf": (1, 12),
    "gltf/BoxTextured-embedded/BoxTextured.gltf": (1, 12),
    "gltf/BoxTexcoords/boxTexcoords.gltf": (1, 12),
    "gltf/TextureTransformTest/TextureTransformTest.gltf": (9, 24),
    "gltf/ClearCoatTest/ClearCoatTest.gltf": (27, 37116),
    # The glTF-Asset-Generator's primitive modes: strips, fans and triangles are the same two
    # triangles; points and lines (00-03, 07-10) are listed, not drawn (docs/scene-format.md).
    **{f"gltf/Mesh_PrimitiveMode/Mesh_PrimitiveMode_{n:02d}.gltf": (1, 0 if n in (0, 1, 2, 3, 7, 8, 9, 10) else 2)
       for n in range(16)},
    "obj/spider/spider.obj": (19, 1368),
    "obj/concave_polygon.obj": (1, 64),  # one 66-corner polygon, ear-clipped
    "fbx/box_orphant_embedded_texture.fbx": (1, 12),
}
# The image files a model's materials name, each of which must resolve and load through the
# model (inspect decodes every map); embedded: images are checked the same way.
MODEL_TEXTURES = {
    "gltf/BoxTextured.glb": {"embedded:image0"},
    "gltf/BoxTextured-external/BoxTextured.gltf": {"gltf/BoxTextured-external/CesiumLogoFlat.png"},
    "gltf/BoxTextured-embedded/BoxTextured.gltf": {"embedded:image0"},
    "gltf/BoxTexcoords/boxTexcoords.gltf": {"gltf/BoxTexcoords/texture.png"},
    "gltf/TextureTransformTest/TextureTransformTest.gltf": {f"gltf/TextureTransformTest/{n}.png" for n in
                                                            ("UV", "Arrow", "Correct", "NotSupported", "Error")},
    "gltf/ClearCoatTest/ClearCoatTest.gltf": {f"gltf/ClearCoatTest/{n}" for n in
                                              ("RoughnessStripes.png", "RibsNormal.png", "PlasticWrap_normals.jpg",
                                               "ClearCoatLabels.png", "PartialCoating_Alpha.png")},
    "obj/spider/spider.obj": {f"obj/spider/{n}.jpg" for n in ("SpiderTex", "drkwood2", "engineflare1", "wal67ar_small")},
    "fbx/embedded_ascii_box.FBX": {"embedded:uv_test.png"},
    "fbx/box_orphant_embedded_texture.fbx": {"embedded:GridGrey.tga"},
}
# A PNG only a material extension tessera does not read names (KHR_materials_clearcoat's
# coating map): decoded as an image.
IMAGES_EXPECTED = {"gltf/ClearCoatTest/PartialCoating.png": (256, 256)}


@pytest.mark.parametrize("name", sorted(DDS_EXPECTED))
def test_inspect_real_dds_files(testdata, name):
    code, out, err, _ = run_inspect(testdata / "dds" / name, "--json")
    assert code == 0, err
    summary = json.loads(out)["summary"]
    fmt, width, height, levels = DDS_EXPECTED[name]
    assert (summary["width"], summary["height"], summary["levels"]) == (width, height, levels)
    assert summary["format"] == fmt if fmt else not summary["compressed"]


def test_inspect_refuses_astc_by_name(testdata):
    code, out, err, _ = run_inspect(testdata / "dds" / "texture_compression_astc_4x4.dds")
    assert code == 2 and len(err.splitlines()) == 1 and "ASTC" in err and "Traceback" not in err


# Files whose textures are named by a path on the author's machine (D:\projects\...\OBJ\x.jpg)
# that is nowhere beside them: inspect prints the report, then exits 2 naming the first.
MISSING_TEXTURES = {"fbx/spider.fbx": "drkwood2.jpg"}


@pytest.mark.parametrize("name", sorted(MODEL_EXPECTED))
def test_inspect_real_model_files(testdata, name):
    code, out, err, _ = run_inspect(testdata / name, "--json")
    if name in MISSING_TEXTURES:
        assert code == 2 and len(err.splitlines()) == 1 and MISSING_TEXTURES[name] in err and "no such file" in err
    else:
        assert code == 0, err
    summary = json.loads(out)["summary"]
    meshes, triangles = MODEL_EXPECTED[name]
    assert summary["meshes"] == meshes
    if triangles is not None:
        assert summary["triangles"] == triangles
    assert all(lo <= hi for lo, hi in zip(*summary["bounds"]))
    assert summary["vertices"] > 0 or triangles == 0
    report = json.loads(out)
    loaded = {_texture_name(testdata, testdata / name, f["path"]) for f in report["files"] if f["ok"]}
    assert loaded == MODEL_TEXTURES.get(name, set()), report["files"]


def _texture_name(testdata, model, shown: str) -> str:
    """A map as MODEL_TEXTURES names it: embedded:NAME, or the image's path in testdata."""
    if shown.startswith("embedded:"):
        return shown
    from tessera.assets.models.common import resolve_texture_path

    return resolve_texture_path(model.parent, shown).relative_to(testdata).as_posix()


@pytest.mark.parametrize("name", sorted(IMAGES_EXPECTED))
def test_real_images_no_material_reads_decode(testdata, name):
    code, out, err, _ = run_inspect(testdata / name, "--json")
    assert code == 0, err
    summary = json.loads(out)["summary"]
    assert (summary["width"], summary["height"]) == IMAGES_EXPECTED[name] and summary["levels"] == 9


def test_every_testdata_file_is_covered(testdata):
    files = {p.relative_to(testdata).as_posix() for p in testdata.rglob("*") if p.suffix.lower() in
             (".dds", ".fbx", ".glb", ".gltf", ".obj", ".png")}
    textures = {t for names in MODEL_TEXTURES.values() for t in names if not t.startswith("embedded:")}
    covered = ({f"dds/{n}" for n in DDS_EXPECTED} | set(MODEL_EXPECTED) | {"dds/texture_compression_astc_4x4.dds"}
               | {t for t in textures if t.endswith(".png")} | set(IMAGES_EXPECTED))
    assert files == covered
