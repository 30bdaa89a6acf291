"""The malformed-input matrix: every format tessera reads x the damage real files suffer.

Formats: DDS, PNG, JPEG, TGA, binary FBX, ASCII FBX, glTF, GLB, OBJ, scene TOML and the font
metrics JSON a scene may point at. Damage: truncation, bit flips, absurd sizes, wrong magic,
cycles (glTF node graphs; the scene format has no includes, so a scene naming itself as a
model stands in), non-finite values and out-of-range indices, wherever the format has them.

Each case runs `tessera inspect FILE` (scene files also `tessera render --scene FILE`) and
asserts what a user sees: exit status 2, exactly one line on stderr naming the file, no
traceback, no Python warning (that would be a second stderr line), within a time bound, and
every file in the folder unchanged with nothing written beside them. Most cases run in process
through `tessera.cli.main` (the same code path without an interpreter start each); a handful run
as real subprocesses. The generators are the ones the per-format tests already use, imported.
"""

from __future__ import annotations

import hashlib
import io
import json
import struct
import subprocess
import sys
import time
import warnings
import zlib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from test_cli_errors import GLB_TRIANGLE, glb, patch, png_chunk, valid_dds, valid_fbx, valid_png
from test_dds_malformed import legacy_bc1
from test_images import pattern, png_claiming
from test_models import QUAD_FBX, GltfWriter, _quad_writer, ascii_fbx
from test_models_malformed import _binary_fbx_with_vertices, _edit_cycle, time_bound

SECONDS_PER_CASE = 10.0  # generous for a loaded 2-core CI machine; healthy cases take milliseconds
SUBPROCESS_SECONDS = 30.0


# --------------------------------------------------------------------------------------------
# Seeds: small valid files of each format (damaged copies are made from them)


def jpeg_bytes() -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pattern(16, 24)[..., :3], "RGB").save(buffer, format="JPEG", quality=85)
    return buffer.getvalue()


def tga_bytes(**options) -> bytes:
    buffer = io.BytesIO()
    Image.fromarray(pattern(8, 12), "RGBA").save(buffer, format="TGA", **options)
    return buffer.getvalue()


def binary_fbx(testdata: Path) -> bytes:
    return (testdata / "fbx" / "box.fbx").read_bytes()


def quad_glb() -> bytes:
    writer = _quad_writer()
    text = json.dumps(writer.finish()).encode()
    return _glb_with(text, bytes(writer.blob))


def _glb_with(json_text: bytes, blob: bytes) -> bytes:
    json_text += b" " * (-len(json_text) % 4)
    blob += bytes(-len(blob) % 4)
    body = struct.pack("<II", len(json_text), 0x4E4F534A) + json_text + struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def quad_gltf_document() -> dict:
    """The quad as a self-contained (.gltf, embedded buffer) document, for edits."""
    import base64

    writer = _quad_writer()
    return writer.finish("data:application/octet-stream;base64," + base64.b64encode(bytes(writer.blob)).decode())


def edited_gltf(edit) -> bytes:
    document = quad_gltf_document()
    edit(document)
    return json.dumps(document).encode()


def edited_glb(edit) -> bytes:
    writer = _quad_writer()
    document = writer.finish()
    edit(document)
    return _glb_with(json.dumps(document).encode(), bytes(writer.blob))


def gltf_with_positions(positions, indices) -> bytes:
    import base64

    writer = GltfWriter()
    writer.node(mesh=writer.mesh({"POSITION": writer.accessor(np.float32(positions), "VEC3")}, indices))
    return json.dumps(writer.finish("data:application/octet-stream;base64,"
                                    + base64.b64encode(bytes(writer.blob)).decode())).encode()


OBJ_TRIANGLE = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n"
SCENE_HEAD = 'format = "tessera.scene/1"\n'
SCENE_BOX = SCENE_HEAD + '[[object]]\nprimitive = "box"\n'


def font_metrics() -> dict:
    """A complete, valid metrics document (the baker's own), built without writing the atlas."""
    from tessera.assets.bake.font import FIRST_CHAR, LAST_CHAR, METRICS_FORMAT

    glyphs = {str(code): {"x": (code - FIRST_CHAR) * 8 % 128, "y": (code - FIRST_CHAR) * 8 // 128 * 12, "w": 8,
                          "h": 12, "bearing_x": 0.0, "bearing_y": 10.0, "advance": 8.0}
              for code in range(FIRST_CHAR, LAST_CHAR + 1)}
    return {"format": METRICS_FORMAT, "atlas_size": [128, 128], "line_height": 14.0, "ascent": 10.0, "glyphs": glyphs}


def edited_metrics(edit) -> bytes:
    document = font_metrics()
    edit(document)
    return json.dumps(document).encode()


def flip(data: bytes, offset: int, bit: int = 0) -> bytes:
    out = bytearray(data)
    out[offset] ^= 1 << bit
    return bytes(out)


def _set(path_keys, value):
    def edit(document):
        target = document
        for key in path_keys[:-1]:
            target = target[key]
        target[path_keys[-1]] = value
    return edit


# --------------------------------------------------------------------------------------------
# The matrix: case id -> (file name, bytes), or for scenes the extra files they reference.
# `testdata` is passed to the few builders that start from a real file.


def _dds_cases(testdata):
    good, bc1 = valid_dds(), legacy_bc1()
    return {
        "dds/truncated-empty": ("t.dds", b""),
        "dds/truncated-magic": ("t.dds", good[:3]),
        "dds/truncated-header": ("t.dds", good[:127]),
        "dds/truncated-pixels": ("t.dds", good[:-1]),
        "dds/truncated-bc1-mips": ("t.dds", bc1[:len(bc1) - 8]),
        "dds/wrong-magic": ("m.dds", b"DDX " + good[4:]),
        "dds/bitflip-magic": ("f.dds", flip(good, 0, 1)),
        "dds/bitflip-header-size": ("f.dds", flip(good, 4, 7)),
        "dds/bitflip-pixel-format-size": ("f.dds", flip(good, 76, 6)),
        "dds/absurd-size": ("a.dds", patch(patch(good, 12, "<I", 0x7FFFFFFF), 16, "<I", 0x7FFFFFFF)),
        "dds/absurd-mip-count": ("a.dds", patch(bc1, 28, "<I", 0xFFFFFFFF)),
        "dds/zero-width": ("z.dds", patch(good, 16, "<I", 0)),
        "dds/out-of-range-dxgi-format": ("r.dds", _dx10(good, dxgi=9999)),
        "dds/out-of-range-resource-dimension": ("r.dds", _dx10(good, dxgi=28, dimension=7)),
        "dds/absurd-array-size": ("r.dds", _dx10(good, dxgi=28, array_size=0x7FFFFFFF)),
        "dds/astc-unsupported": ("astc.dds", (testdata / "dds" / "texture_compression_astc_4x4.dds").read_bytes()),
    }


def _dx10(legacy: bytes, dxgi: int, dimension: int = 3, array_size: int = 1) -> bytes:
    """The legacy RGBA8 file turned into a DX10 one with the given extension header."""
    head = bytearray(legacy[:128])
    struct.pack_into("<I", head, 80, 0x4)  # DDPF_FOURCC
    head[84:88] = b"DX10"
    return bytes(head) + struct.pack("<5I", dxgi, dimension, 0, array_size, 0) + legacy[128:]


def _png_cases(testdata):
    good = valid_png()
    ihdr_end = 8 + 8 + 13 + 4
    return {
        "png/truncated-signature": ("t.png", good[:5]),
        "png/truncated-ihdr": ("t.png", good[:20]),
        "png/truncated-idat": ("t.png", good[:ihdr_end + 12]),
        "png/wrong-magic": ("m.png", b"\x89PNX" + good[4:]),
        "png/bitflip-signature": ("f.png", flip(good, 1, 2)),
        "png/bitflip-ihdr-crc": ("f.png", flip(good, 8 + 8 + 4, 0)),  # width changed: the CRC no longer matches
        "png/absurd-size": ("a.png", png_claiming(100_000, 100_000)),
        "png/absurd-one-side": ("a.png", png_claiming(70_000, 2)),
        "png/zero-size": ("z.png", png_claiming(0, 16)),
        "png/bad-bit-depth": ("b.png", b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 8, 7, 2, 0, 0, 0))
                              + png_chunk(b"IDAT", zlib.compress(bytes(8 * 25))) + png_chunk(b"IEND", b"")),
    }


def _jpeg_cases(testdata):
    good = jpeg_bytes()
    sof = good.index(b"\xff\xc0")
    return {
        "jpeg/truncated-soi": ("t.jpg", good[:2]),
        "jpeg/truncated-headers": ("t.jpg", good[:sof + 4]),
        "jpeg/wrong-magic": ("m.jpg", b"\xff\xd9" + good[2:]),
        "jpeg/bitflip-soi": ("f.jpg", flip(good, 1, 0)),
        "jpeg/absurd-size": ("a.jpg", patch(patch(good, sof + 5, ">H", 65500), sof + 7, ">H", 65500)),
        "jpeg/zero-width": ("z.jpg", patch(good, sof + 7, ">H", 0)),
    }


def _tga_cases(testdata):
    good = tga_bytes()
    return {
        "tga/truncated-header": ("t.tga", good[:10]),
        "tga/truncated-pixels": ("t.tga", good[:18 + 20]),
        "tga/wrong-magic-image-type": ("m.tga", patch(good, 2, "<B", 99)),
        "tga/bitflip-depth": ("f.tga", flip(good, 16, 0)),  # 32 -> 33 bits per pixel
        "tga/absurd-size": ("a.tga", patch(patch(good, 12, "<H", 65535), 14, "<H", 65535)),
        "tga/zero-size": ("z.tga", patch(good, 12, "<H", 0)),
        "tga/truncated-rle": ("t.tga", tga_bytes(compression="tga_rle")[:30]),
    }


def _fbx_binary_cases(testdata):
    good = binary_fbx(testdata)
    first_end = struct.unpack_from("<I", good, 27)[0]
    return {
        "fbx-binary/truncated-magic": ("t.fbx", good[:12]),
        "fbx-binary/truncated-version": ("t.fbx", good[:25]),
        "fbx-binary/truncated-half": ("t.fbx", good[:len(good) // 2]),
        "fbx-binary/wrong-magic": ("m.fbx", b"Kaydara FBX Binarz" + good[18:]),
        "fbx-binary/bitflip-magic": ("f.fbx", flip(good, 3, 5)),
        "fbx-binary/record-end-past-the-file": ("r.fbx", patch(good, 27, "<I", 0xFFFFFFF0)),
        "fbx-binary/record-end-before-its-start": ("r.fbx", patch(good, 27, "<I", 20)),
        "fbx-binary/record-end-inside-its-header": ("r.fbx", patch(good, 27, "<I", 27 + 5)),
        "fbx-binary/absurd-compressed-array": ("a.fbx", _binary_fbx_with_vertices(0x7FFFFFFF, zlib.compress(bytes(10**5)), 1)),
        "fbx-binary/array-inflates-past-its-count": ("a.fbx", _binary_fbx_with_vertices(3, zlib.compress(bytes(10**5)), 1)),
        "fbx-binary/bad-array-encoding": ("a.fbx", _binary_fbx_with_vertices(3, bytes(24), 7)),
        "fbx-binary/non-finite-vertex": ("n.fbx", _binary_fbx_with_vertices(3, struct.pack("<9d", float("nan"), *range(8)), 0)),
        "fbx-binary/first-record-shrunk": ("r.fbx", patch(good, 27, "<I", first_end - 1)),
    }


def _fbx_ascii_cases(testdata):
    text = valid_fbx().decode()
    return {
        "fbx-ascii/truncated-half": ("t.fbx", text[:len(text) // 2].encode()),
        "fbx-ascii/truncated-in-array": ("t.fbx", text[:text.index("Vertices: *72") + 40].encode()),
        "fbx-ascii/wrong-magic": ("m.fbx", b"\x00\x01\x02 not an FBX file"),
        "fbx-ascii/index-out-of-range": ("i.fbx", text.replace("a: 0,1,-3,", "a: 0,999,-3,", 1).encode()),
        "fbx-ascii/non-finite-vertex": ("n.fbx", _ascii_first_vertex(text, "nan")),
        "fbx-ascii/infinite-vertex": ("n.fbx", _ascii_first_vertex(text, "1e999")),
        "fbx-ascii/absurd-index-beyond-int64": ("a.fbx", text.replace("a: 0,1,-3,", "a: 0,99999999999999999999999,-3,", 1).encode()),
        "fbx-ascii/absurd-index-int32": ("a.fbx", text.replace("a: 0,1,-3,", "a: 0,2147483647,-3,", 1).encode()),
        "fbx-ascii/bitflip-brace": ("f.fbx", text.replace("{", "[", 1).encode()),
        "fbx-ascii/colour-index-out-of-range": ("c.fbx", _painted_quad(color_index=[0, 1, 9, 0])),
        "fbx-ascii/colour-count-not-whole-colours": ("c.fbx", _painted_quad(colors=[1, 0, 0, 1, 0, 1])),
        "fbx-ascii/non-finite-colour": ("c.fbx", _painted_quad(colors=[[1, 0, 0, "nan"]], color_mapping="AllSame")),
    }


def _painted_quad(**change) -> bytes:
    """A quad with a ByPolygonVertex colour layer, damaged by `change`."""
    layer = dict(colors=[[1, 0, 0, 1], [0, 1, 0, 1]], color_index=[0, 1, 1, 0])
    return ascii_fbx(**QUAD_FBX, **{**layer, **change}).encode()


def _ascii_first_vertex(text: str, value: str) -> bytes:
    head, rest = text.split("Vertices: *72 {\n\t\t\ta: ", 1)
    return (head + "Vertices: *72 {\n\t\t\ta: " + value + "," + rest.split(",", 1)[1]).encode()


def _gltf_cases(testdata):
    text = json.dumps(quad_gltf_document()).encode()
    return {
        "gltf/truncated-half": ("t.gltf", text[:len(text) // 2]),
        "gltf/truncated-one-byte": ("t.gltf", text[:-1]),
        "gltf/wrong-magic": ("m.gltf", b"\x00\x01binary" + text),
        "gltf/not-an-object": ("m.gltf", b"[1, 2, 3]"),
        "gltf/deep-nesting": ("d.gltf", b"[" * 100_000 + b"]" * 100_000),
        "gltf/cycle-self": ("c.gltf", edited_gltf(lambda d: d["nodes"][0].update(children=[0]))),
        "gltf/cycle-long": ("c.gltf", edited_gltf(_edit_cycle)),
        "gltf/out-of-range-child": ("r.gltf", edited_gltf(lambda d: d["nodes"][0].update(children=[5]))),
        "gltf/out-of-range-material": ("r.gltf", edited_gltf(lambda d: d["meshes"][0]["primitives"][0].update(material=3))),
        "gltf/out-of-range-accessor": ("r.gltf", edited_gltf(lambda d: d["meshes"][0]["primitives"][0]["attributes"].update(POSITION=40))),
        "gltf/out-of-range-vertex-index": ("r.gltf", gltf_with_positions([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [0, 1, 7])),
        "gltf/non-finite-position": ("n.gltf", gltf_with_positions([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]], [0, 1, 2])),
        "gltf/nan-position": ("n.gltf", gltf_with_positions([[0, 0, 0], [np.nan, 0, 0], [0, 1, 0]], [0, 1, 2])),
        "gltf/non-finite-matrix": ("n.gltf", edited_gltf(lambda d: d["nodes"][0].update(
            matrix=[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e400, 0, 0, 1]))),
        "gltf/absurd-count": ("a.gltf", edited_gltf(lambda d: d["accessors"][0].update(count=2**40))),
        "gltf/absurd-buffer-length": ("a.gltf", edited_gltf(lambda d: d["buffers"][0].update(byteLength=10**12))),
        "gltf/bitflip-type": ("f.gltf", edited_gltf(lambda d: d["accessors"][0].update(type="VEC2"))),
        # found by the mesh fuzz target: JSON lists where a name or a number belongs (unhashable)
        "gltf/wrong-magic-type-is-a-list": ("f.gltf", edited_gltf(lambda d: d["accessors"][0].update(type=["VEC3"]))),
        "gltf/out-of-range-component-type-list": ("f.gltf", edited_gltf(lambda d: d["accessors"][0].update(componentType=[5126]))),
        "gltf/out-of-range-extension-name-list": ("f.gltf", edited_gltf(lambda d: d.update(extensionsRequired=[["KHR"]]))),
    }


def _glb_cases(testdata):
    good = quad_glb()
    real = (testdata / "gltf" / "BoxTextured.glb").read_bytes()
    return {
        "glb/truncated-header": ("t.glb", good[:10]),
        "glb/truncated-json-chunk": ("t.glb", good[:30]),
        "glb/truncated-bin-chunk": ("t.glb", good[:-8]),
        "glb/truncated-real-file": ("t.glb", real[:len(real) // 2]),
        "glb/wrong-magic": ("m.glb", b"glTX" + good[4:]),
        "glb/bitflip-version": ("f.glb", flip(good, 4, 0)),  # version 2 -> 3
        "glb/absurd-length": ("a.glb", patch(good, 8, "<I", 0x7FFFFFF0)),
        "glb/absurd-chunk-length": ("a.glb", patch(good, 12, "<I", 0x7FFFFFF0)),
        "glb/chunk-type-wrong": ("f.glb", patch(good, 16, "<I", 0x004E4942)),
        "glb/json-not-json": ("m.glb", glb(b"{not json")),
        "glb/missing-bin-chunk": ("r.glb", glb(GLB_TRIANGLE)),
        "glb/cycle": ("c.glb", edited_glb(lambda d: d["nodes"][0].update(children=[0]))),
        "glb/out-of-range-node": ("r.glb", edited_glb(lambda d: d["scenes"][0].update(nodes=[9]))),
    }


def _obj_cases(testdata):
    return {
        "obj/truncated-face": ("t.obj", OBJ_TRIANGLE[:OBJ_TRIANGLE.rindex(b" ")]),
        "obj/truncated-to-vertices": ("t.obj", OBJ_TRIANGLE[:OBJ_TRIANGLE.index(b"vt")]),
        "obj/wrong-magic-binary": ("m.obj", bytes(range(256)) * 8),
        "obj/out-of-range-index": ("r.obj", OBJ_TRIANGLE.replace(b"f 1/1/1 2/1/1 3/1/1", b"f 1 2 9")),
        "obj/out-of-range-negative": ("r.obj", OBJ_TRIANGLE.replace(b"f 1/1/1 2/1/1 3/1/1", b"f -1 -2 -9")),
        "obj/zero-index": ("r.obj", OBJ_TRIANGLE.replace(b"f 1/1/1 2/1/1 3/1/1", b"f 0 1 2")),
        "obj/out-of-range-uv": ("r.obj", OBJ_TRIANGLE.replace(b"2/1/1", b"2/7/1")),
        "obj/absurd-index": ("a.obj", OBJ_TRIANGLE.replace(b"f 1/1/1 2/1/1 3/1/1", b"f 1 2 99999999999999999999999")),
        "obj/nan": ("n.obj", OBJ_TRIANGLE.replace(b"v 1 0 0", b"v nan 0 0")),
        "obj/overflow": ("n.obj", OBJ_TRIANGLE.replace(b"v 1 0 0", b"v 1e999 0 0")),
        "obj/bitflip-number": ("f.obj", OBJ_TRIANGLE.replace(b"v 0 1 0", b"v 0 1 p")),
    }


# Scene files: (name, text) plus the files they reference, written beside them.
def _scene_cases(testdata):
    baked = _baked_scene_text()
    return {
        "scene/truncated-baked": ("scene.toml", baked[:len(baked) // 2].rsplit(b"\n", 1)[0][:-3], {}),
        "scene/truncated-in-a-string": ("scene.toml", SCENE_BOX.encode()[:-3], {}),
        "scene/wrong-magic": ("scene.toml", b'format = "tessera.scene/9"\n' + SCENE_BOX.encode()[len(SCENE_HEAD):], {}),
        "scene/binary": ("scene.toml", bytes(range(256)), {}),
        "scene/bitflip-key": ("scene.toml", SCENE_BOX.replace("primitive", "primitivf").encode(), {}),
        "scene/non-finite-translation": ("scene.toml", (SCENE_BOX + "translation = [nan, 0, 0]\n").encode(), {}),
        "scene/infinite-fov": ("scene.toml", (SCENE_BOX + "[camera]\nfov_deg = inf\n").encode(), {}),
        "scene/out-of-range-fov": ("scene.toml", (SCENE_BOX + "[camera]\nfov_deg = 500.0\n").encode(), {}),
        "scene/absurd-shadow-map": ("scene.toml", (SCENE_BOX + "[shadows]\nmap_size = 1099511627776\n").encode(), {}),
        "scene/deep-nesting": ("scene.toml", b"a = " + b"[" * 50_000 + b"]" * 50_000 + b"\n", {}),
        "scene/self-reference-as-model": ("scene.toml", (SCENE_HEAD + '[[object]]\nmodel = "scene.toml"\n').encode(), {}),
        "scene/missing-reference": ("scene.toml", (SCENE_HEAD + '[[object]]\nmodel = "gone.fbx"\n').encode(), {}),
        "scene/broken-texture": ("scene.toml", (SCENE_BOX + '[object.material]\nalbedo = "bad.dds"\n').encode(),
                                 {"bad.dds": valid_dds()[:100]}),
        "scene/broken-model": ("scene.toml", (SCENE_HEAD + '[[object]]\nmodel = "bad.obj"\n').encode(),
                               {"bad.obj": b"v 0 0 0\nf 1 2 3\n"}),
    }


def _baked_scene_text() -> bytes:
    from tessera.assets.bake.default_scene import default_scene_path

    return default_scene_path(bake_if_missing=True).read_bytes()


def _font_cases(testdata):
    """The metrics JSON a scene's [font] names, damaged; the atlas beside it is valid."""
    good = json.dumps(font_metrics()).encode()
    cases = {
        "font-json/truncated": good[:len(good) // 2],
        "font-json/wrong-magic": edited_metrics(_set(["format"], "tessera.font/9")),
        "font-json/not-json": b"\xff\xfe\x00garbage",
        "font-json/deep-nesting": b"[" * 100_000 + b"]" * 100_000,
        "font-json/missing-glyph": edited_metrics(lambda d: d["glyphs"].pop("65")),
        "font-json/out-of-range-rect": edited_metrics(_set(["glyphs", "65", "x"], 125)),
        "font-json/negative-rect": edited_metrics(_set(["glyphs", "65", "w"], -8)),
        "font-json/non-finite-advance": edited_metrics(_set(["glyphs", "65", "advance"], float("nan"))),
        "font-json/infinite-rect": edited_metrics(_set(["glyphs", "65", "x"], float("inf"))),
        "font-json/absurd-advance": good.replace(b'"advance": 8.0', b'"advance": 1' + b"0" * 400, 1),
        "font-json/absurd-atlas-size": edited_metrics(_set(["atlas_size"], [1e400, 128])),
        "font-json/bitflip-glyphs-type": edited_metrics(_set(["glyphs"], [1, 2, 3])),
    }
    scene = (SCENE_BOX + '[font]\natlas = "font.png"\nmetrics = "font.json"\n').encode()
    return {case: ("scene.toml", scene, {"font.png": valid_png(), "font.json": data}) for case, data in cases.items()}


FAMILIES = (_dds_cases, _png_cases, _jpeg_cases, _tga_cases, _fbx_binary_cases, _fbx_ascii_cases, _gltf_cases,
            _glb_cases, _obj_cases, _scene_cases, _font_cases)


def all_cases(testdata) -> dict:
    cases = {}
    for family in FAMILIES:
        for case, spec in family(testdata).items():
            cases[case] = spec if len(spec) == 3 else (*spec, {})
    return cases


# Where tests/conftest.py's `testdata` fixture points (case ids are needed at collection time).
TESTDATA = Path(__file__).resolve().parents[2].parent / "shared" / "testdata"


def case_ids() -> list[str]:
    return sorted(all_cases(TESTDATA))


# --------------------------------------------------------------------------------------------
# What the user sees


def write_case(folder: Path, spec) -> Path:
    name, data, extra = spec
    for other, content in extra.items():
        (folder / other).write_bytes(content)
    path = folder / name
    path.write_bytes(data)
    return path


def snapshot(folder: Path) -> dict[str, str]:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted(folder.iterdir())}


def assert_user_sees_one_line(code: int, out: str, err: str, path: Path, case: str) -> None:
    assert code == 2, (case, code, err)
    lines = err.splitlines()
    assert len(lines) == 1, (case, err)
    assert "Traceback" not in err and "Traceback" not in out, case
    assert path.name in lines[0], (case, lines[0])


@pytest.fixture
def no_gl(monkeypatch):
    """Parsing and loading fail before any GL: a case that reaches a context is a test bug."""
    import tessera.gl.context as context

    def refuse(*_, **__):
        raise AssertionError("a malformed-input case reached GL context creation")

    monkeypatch.setattr(context, "create_headless", refuse)


@pytest.mark.parametrize("case", case_ids())
def test_inspect_refuses_in_one_line_and_leaves_files_alone(case, testdata, tmp_path, capsys, no_gl):
    from tessera.cli import main

    path = write_case(tmp_path, all_cases(testdata)[case])
    before = snapshot(tmp_path)
    start = time.perf_counter()
    with warnings.catch_warnings(record=True) as caught, time_bound(SECONDS_PER_CASE):
        warnings.simplefilter("always")
        code = main(["inspect", str(path)])
    elapsed = time.perf_counter() - start
    captured = capsys.readouterr()
    assert_user_sees_one_line(code, captured.out, captured.err, path, case)
    assert not [str(w.message) for w in caught], case  # each would be one more line on stderr
    assert snapshot(tmp_path) == before, "a file was changed, removed or written beside the input"
    assert elapsed < SECONDS_PER_CASE


SCENE_CASES = [c for c in case_ids() if c.startswith("scene/") and c not in
               ("scene/broken-texture", "scene/broken-model")] + []


@pytest.mark.parametrize("case", SCENE_CASES)
def test_render_refuses_a_malformed_scene_before_any_gl(case, testdata, tmp_path, capsys, no_gl):
    """`render --scene` parses (and checks the references exist) before making a context."""
    from tessera.cli import main

    path = write_case(tmp_path, all_cases(testdata)[case])
    out = tmp_path / "out.png"
    before = snapshot(tmp_path)
    with time_bound(SECONDS_PER_CASE):
        code = main(["render", "--scene", str(path), "--size", "32x18", "--out", str(out)])
    captured = capsys.readouterr()
    assert_user_sees_one_line(code, captured.out, captured.err, path, case)
    assert snapshot(tmp_path) == before and not out.exists()


def test_the_matrix_covers_every_format_and_kind_of_damage(testdata):
    """The matrix itself: each format has its damage kinds, so a format cannot silently drop out."""
    cases = all_cases(testdata)
    formats = {c.split("/")[0] for c in cases}
    assert formats == {"dds", "png", "jpeg", "tga", "fbx-binary", "fbx-ascii", "gltf", "glb", "obj", "scene",
                       "font-json"}
    kinds = {"truncated", "bitflip", "absurd", "wrong-magic"}
    for fmt in formats:
        damage = {c.split("/")[1] for c in cases if c.startswith(fmt + "/")}
        missing = {k for k in kinds if not any(d.startswith(k) for d in damage)}
        assert not missing, (fmt, missing)
    for fmt in ("gltf", "glb"):
        assert any(c.startswith(f"{fmt}/cycle") for c in cases)
    for fmt in ("fbx-binary", "fbx-ascii", "gltf", "obj", "scene", "font-json"):
        assert any("non-finite" in c or "nan" in c or "infinite" in c for c in cases if c.startswith(fmt + "/")), fmt
    for fmt in ("dds", "fbx-ascii", "gltf", "glb", "obj", "font-json"):
        assert any("out-of-range" in c for c in cases if c.startswith(fmt + "/")), fmt


# --------------------------------------------------------------------------------------------
# A handful as real processes: the interpreter start, logging setup and stderr as users get them

SUBPROCESS_CASES = [("dds/truncated-header", "inspect"), ("png/absurd-size", "inspect"),
                    ("jpeg/truncated-headers", "inspect"), ("fbx-binary/truncated-half", "inspect"),
                    ("glb/cycle", "inspect"), ("obj/nan", "inspect"), ("font-json/deep-nesting", "inspect"),
                    ("scene/non-finite-translation", "inspect"), ("scene/non-finite-translation", "render"),
                    ("scene/missing-reference", "render")]


@pytest.mark.parametrize("case, command", SUBPROCESS_CASES)
def test_as_a_subprocess(case, command, testdata, tmp_path):
    path = write_case(tmp_path, all_cases(testdata)[case])
    before = snapshot(tmp_path)
    argv = ["inspect", str(path)] if command == "inspect" else \
        ["render", "--scene", str(path), "--size", "32x18", "--out", str(tmp_path / "out.png")]
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "tessera", *argv], capture_output=True, text=True,
                          timeout=SUBPROCESS_SECONDS * 2)
    elapsed = time.perf_counter() - start
    assert_user_sees_one_line(done.returncode, done.stdout, done.stderr, path, case)
    assert done.stderr.startswith("tessera: ")
    assert elapsed < SUBPROCESS_SECONDS
    assert snapshot(tmp_path) == before
