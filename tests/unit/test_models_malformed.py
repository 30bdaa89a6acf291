"""Malformed model files, all generated here: only TesseraError comes out, and quickly.

The real files are copied into tmp_path and damaged there (truncated, bit-flipped, counts
overwritten); the originals are hashed before and after to prove they are never touched.
"""

from __future__ import annotations

import hashlib
import json
import os
import random
import signal
import struct
import time
import zlib
from contextlib import contextmanager

import numpy as np
import pytest

from tessera.assets.models import load_model, read_model
from tessera.assets.validate import MeshBudget
from tessera.errors import TesseraError
from test_models import CUBE_F, CUBE_V, GltfWriter, QUAD_FBX, _quad_writer, ascii_fbx

REAL_FILES = ["fbx/box.fbx", "fbx/boxWithCompressedCTypeArray.FBX", "fbx/spider.fbx",
              "fbx/embedded_ascii_box.FBX", "gltf/BoxTextured.glb"]
SECONDS_PER_FILE = 5.0


class Hang(BaseException):  # not an Exception: no `except Exception` may swallow it
    pass


@contextmanager
def time_bound(seconds: float):
    """Fail instead of hanging (Python-level loops are interrupted by the alarm)."""
    def on_alarm(*_):
        raise Hang(f"took longer than {seconds} s")

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    started = time.perf_counter()
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert time.perf_counter() - started < seconds


def load_or_clean_error(path) -> str:
    """'ok' if the damage still leaves a valid file, else the (one-line) error text."""
    with time_bound(SECONDS_PER_FILE):
        try:
            load_model(path)
        except TesseraError as error:
            text = str(error)
            assert text.startswith(str(path)), text
            assert "\n" not in text
            return text
    return "ok"


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.fixture
def damaged(tmp_path, testdata):
    """Writes damaged copies of a real file into tmp_path; checks the original is untouched."""
    originals = {name: _digest(testdata / name) for name in REAL_FILES}

    def write(name: str, data: bytes, tag: str):
        target = tmp_path / f"{tag}{(testdata / name).suffix}"
        target.write_bytes(data)
        return target

    yield write
    assert originals == {name: _digest(testdata / name) for name in REAL_FILES}


@pytest.mark.parametrize("name", REAL_FILES)
def test_truncated_real_files(name, testdata, damaged):
    data = (testdata / name).read_bytes()
    cuts = sorted({0, 1, 4, 12, 20, 26, 27, 30, 64, 100} | set(np.linspace(0, len(data) - 1, 30).astype(int)))
    results = [load_or_clean_error(damaged(name, data[:cut], f"cut{cut}")) for cut in cuts]
    assert results.count("ok") < len(results)  # most cuts must be noticed


@pytest.mark.parametrize("name", REAL_FILES)
def test_bit_flipped_real_files(name, testdata, damaged):
    data = (testdata / name).read_bytes()
    rng = random.Random(name)
    for trial in range(40):
        corrupted = bytearray(data)
        for _ in range(1 + trial % 3):
            position = rng.randrange(len(data))
            corrupted[position] ^= 1 << rng.randrange(8)
        load_or_clean_error(damaged(name, bytes(corrupted), f"flip{trial}"))


@pytest.mark.parametrize("name", REAL_FILES)
def test_absurd_counts_written_over_real_files(name, testdata, damaged):
    """0xFFFFFFFF / 0x7FFFFFFF over 4 bytes at many places: lengths, counts, offsets."""
    data = (testdata / name).read_bytes()
    rng = random.Random(f"absurd {name}")
    for trial in range(30):
        corrupted = bytearray(data)
        position = rng.randrange(len(data) - 4)
        corrupted[position:position + 4] = struct.pack("<I", rng.choice([0xFFFFFFFF, 0x7FFFFFFF, 0x10000000]))
        load_or_clean_error(damaged(name, bytes(corrupted), f"absurd{trial}"))


def test_devices_and_pipes_are_refused_not_read(tmp_path):
    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero"):
        with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match="is not a regular file"):
            load_model(path)


def test_wrong_magic_and_empty_files(tmp_path):
    for name, data in [("empty.fbx", b""), ("text.fbx", b"hello world"), ("zero.glb", bytes(64)),
                       ("junk.gltf", b"\x89PNG\r\n"), ("empty.obj", b""), ("nul.obj", b"v 0 0 0\x00\n")]:
        path = tmp_path / name
        path.write_bytes(data)
        assert load_or_clean_error(path) != "ok"


# ---------------------------------------------------------------- OBJ


@pytest.mark.parametrize("text, message", [
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", r"bad\.obj:4: vertex index 9 out of range \(3 defined\)"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", r"vertex index -4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", r"vertex index 0 out of range"),
    ("v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", r"bad\.obj:1: non-finite number"),
    ("v 1e999 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", r"non-finite number"),
    ("v 1 2\n", r"expected 3 to 7 numbers, got 2"),
    ("v a b c\n", r"not a number"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", r"a face needs at least 3 corners"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1 2/1 3/1\n", r"texture index 1 out of range \(0 defined\)"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/a 2 3\n", r"bad texture index 'a'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/1/1/1 2 3\n", r"bad face corner"),
    ("v 0 0 0\n", r"no faces"),
    ("# just a comment\n", r"no faces"),
])
def test_obj_garbage(tmp_path, text, message):
    path = tmp_path / "bad.obj"
    path.write_text(text)
    with pytest.raises(TesseraError, match=message):
        load_model(path)


def test_random_bytes_as_obj(tmp_path):
    rng = random.Random(7)
    for trial in range(30):
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        path = tmp_path / f"random{trial}.obj"
        path.write_bytes(data)
        load_or_clean_error(path)


def test_damaged_obj_cube(tmp_path):
    text = (CUBE_V + CUBE_F).encode()
    rng = random.Random(3)
    for trial in range(60):
        corrupted = bytearray(text)
        corrupted[rng.randrange(len(text))] = rng.choice(b"-/0123456789 .e\nfvx")
        path = tmp_path / f"cube{trial}.obj"
        path.write_bytes(bytes(corrupted))
        load_or_clean_error(path)


# ---------------------------------------------------------------- glTF


def _gltf(tmp_path, writer: GltfWriter, name="bad.gltf", edit=None):
    path = writer.write_gltf(tmp_path / name)
    if edit is not None:
        document = json.loads(path.read_text())
        edit(document)
        path.write_text(json.dumps(document))
    return path


def _edit_cycle(doc):
    doc["nodes"].append({"children": [2]})
    doc["nodes"].append({"children": [1]})
    doc["nodes"][0]["children"] = [1]


GLTF_CASES = {
    "self cycle": (lambda d: d["nodes"][0].update(children=[0]), r"node 0 is reached twice \(cycle"),
    "long cycle": (_edit_cycle, r"is reached twice \(cycle"),
    "two parents": (lambda d: d["nodes"].extend([{"children": [0]}]) or d["scenes"][0]["nodes"].append(1),
                    r"node 0 is reached twice"),
    "child out of range": (lambda d: d["nodes"][0].update(children=[5]), r"nodes index 5 out of range"),
    "accessor past view": (lambda d: d["accessors"][0].update(count=1000),
                           r"accessor 0 \(.*POSITION\): needs 12000 bytes but bufferView 0 has 48"),
    "view past buffer": (lambda d: d["bufferViews"][0].update(byteOffset=10**6),
                         r"bufferView 0: bytes 1000000\.\.1000048 are past the end of buffer 0"),
    "buffer shorter than declared": (lambda d: d["buffers"][0].update(byteLength=10**6),
                                     r"buffer 0 declares 1000000 bytes but has"),
    "absurd count": (lambda d: d["accessors"][0].update(count=2**40), r"over the limit"),
    "negative offset": (lambda d: d["accessors"][0].update(byteOffset=-4), r"byteOffset: -4 is not an integer"),
    "stride too small": (lambda d: d["bufferViews"][0].update(byteStride=4), r"byteStride 4 is smaller"),
    "bad component type": (lambda d: d["accessors"][0].update(componentType=9999), r"unknown componentType 9999"),
    "wrong type": (lambda d: d["accessors"][0].update(type="MAT4"), r"type 'MAT4' where VEC3 is needed"),
    "string count": (lambda d: d["accessors"][0].update(count="many"), r"count: 'many' is not an integer"),
    "index out of range": (lambda d: d["meshes"][0]["primitives"][0].update(indices=1),
                           r"index 3 out of range|type 'VEC3'"),
    "unknown extension": (lambda d: d.update(extensionsRequired=["KHR_draco_mesh_compression"]),
                          r"requires unsupported glTF extension KHR_draco_mesh_compression"),
    "version 1": (lambda d: d["asset"].update(version="1.0"), r"not a glTF 2\.0 file"),
    "absolute uri": (lambda d: d["buffers"][0].update(uri="/etc/passwd"), r"only relative file uris"),
    "web uri": (lambda d: d["buffers"][0].update(uri="https://example.com/x.bin"), r"only relative file uris"),
    "missing file": (lambda d: d["buffers"][0].update(uri="gone.bin"), r"cannot read buffer 0 file 'gone\.bin' \(No such file"),
    "device uri": (lambda d: d["buffers"][0].update(uri="../" * 30 + "dev/zero"), r"is not a regular file"),
    "bad base64": (lambda d: d["buffers"][0].update(uri="data:application/octet-stream;base64,@@@"),
                   r"bad base64"),
    "bad mode": (lambda d: d["meshes"][0]["primitives"][0].update(mode=42), r"unknown mode 42"),
    "bad matrix": (lambda d: d["nodes"][0].update(matrix=[1, 2]), r"node 0 matrix: expected 16 numbers"),
    "material out of range": (lambda d: d["meshes"][0]["primitives"][0].update(material=3),
                              r"materials index 3 out of range"),
    "scene out of range": (lambda d: d.update(scene=4), r"scenes index 4 out of range"),
    "nodes not a list": (lambda d: d.update(nodes={"a": 1}), r"'nodes' is not a list"),
    "node not an object": (lambda d: d["nodes"].append(3), r"nodes\[1\] is not an object"),
}


@pytest.mark.parametrize("case", sorted(GLTF_CASES))
def test_malformed_gltf(tmp_path, case):
    edit, message = GLTF_CASES[case]
    path = _gltf(tmp_path, _quad_writer(), edit=edit)
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match=message):
        load_model(path)


def test_gltf_index_beyond_vertices(tmp_path):
    writer = GltfWriter()
    positions = writer.accessor(np.zeros((3, 3), np.float32), "VEC3")
    writer.node(mesh=writer.mesh({"POSITION": positions}, [0, 1, 7]))
    with pytest.raises(TesseraError, match=r"index 7 out of range \(3 vertices\) in triangle 0"):
        load_model(writer.write_gltf(tmp_path / "idx.gltf"))


def test_gltf_non_finite_positions(tmp_path):
    writer = GltfWriter()
    positions = writer.accessor(np.float32([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]]), "VEC3")
    writer.node(mesh=writer.mesh({"POSITION": positions}, [0, 1, 2]))
    with pytest.raises(TesseraError, match=r"non-finite value in positions of vertex 1"):
        load_model(writer.write_gltf(tmp_path / "inf.gltf"))


def test_gltf_deep_json_and_garbage(tmp_path):
    for name, data in [("deep.gltf", b"[" * 100000 + b"]" * 100000), ("text.gltf", b"{not json"),
                       ("list.gltf", b"[1, 2]"), ("latin.gltf", b"{\"asset\": \"\xff\xfe\"}")]:
        path = tmp_path / name
        path.write_bytes(data)
        with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError):
            load_model(path)


def test_glb_container_lies(tmp_path):
    good = _quad_writer().write_glb(tmp_path / "good.glb").read_bytes()
    variants = {
        "version": good[:4] + struct.pack("<I", 1) + good[8:],
        "length": good[:8] + struct.pack("<I", 10**9) + good[12:],
        "chunk": good[:12] + struct.pack("<I", 10**9) + good[16:],
        "order": good[:16] + struct.pack("<I", 0x004E4942) + good[20:],
    }
    for tag, data in variants.items():
        path = tmp_path / f"{tag}.glb"
        path.write_bytes(data)
        assert load_or_clean_error(path) != "ok", tag


def _instances_of_quad(tmp_path, count: int):
    path = _gltf(tmp_path, _quad_writer())
    document = json.loads(path.read_text())
    document["nodes"] = [{"mesh": 0} for _ in range(count)]
    document["scenes"][0]["nodes"] = list(range(count))
    path.write_text(json.dumps(document))
    return path


def test_many_instances_are_bounded_by_the_vertex_budget(tmp_path):
    path = _instances_of_quad(tmp_path, 3000)
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match="10004 vertices is over the limit of 10000"):
        load_model(path, max_vertices=10_000)


def test_many_instances_are_bounded_by_the_instance_budget(tmp_path):
    """A tiny mesh instanced many times fits the vertex budget but not the instance one."""
    path = _instances_of_quad(tmp_path, 500)
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match="more than 100 mesh instances"):
        read_model(path, MeshBudget(max_instances=100))
    assert MeshBudget().max_instances == 20_000


def test_obj_with_a_part_per_face_is_bounded(tmp_path):
    path = tmp_path / "parts.obj"
    path.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n" + "".join(f"o p{i}\nf 1 2 3\n" for i in range(200)))
    with pytest.raises(TesseraError, match="more than 100 mesh instances"):
        read_model(path, MeshBudget(max_instances=100))
    assert len(load_model(path).submeshes) == 200


def test_gltf_primitives_are_bounded(tmp_path):
    path = _gltf(tmp_path, _quad_writer(), edit=lambda d: d["meshes"][0].update(
        primitives=d["meshes"][0]["primitives"] * 100_001))
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match="more than 100000 mesh primitives"):
        load_model(path)


def test_huge_collections_are_refused_before_building_them(tmp_path):
    path = _instances_of_quad(tmp_path, 150_000)
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError,
                                                     match="glTF has 150000 nodes, more than the 100000 supported"):
        load_model(path)


# ---------------------------------------------------------------- FBX written here


@pytest.mark.parametrize("change, message", [
    (dict(polygon_vertex_index=[0, 1, 9, -4]), r"vertex index 9 out of range \(4 vertices\)"),
    (dict(vertices=[0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1]), r"not a multiple of 3"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], ["nan", 1, 0], [0, 1, 0]]), r"non-finite value in positions"),
])
def test_malformed_ascii_fbx(tmp_path, change, message):
    fields = {**QUAD_FBX, **change}
    path = tmp_path / "bad.fbx"
    path.write_text(ascii_fbx(**fields))
    with pytest.raises(TesseraError, match=message):
        load_model(path)


THREE_COLOURS = [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1]]


@pytest.mark.parametrize("change, message", [
    (dict(colors=[1, 0, 0, 1, 0, 1, 0]), r"mesh 'quad' LayerElementColor: 7 numbers is not a multiple of 4$"),
    (dict(colors=THREE_COLOURS), r"mesh 'quad' LayerElementColor: Colors entry 3, it has 3$"),
    (dict(colors=THREE_COLOURS, color_index=[0, 1, 5, 0]), r"LayerElementColor: Colors entry 5, it has 3$"),
    (dict(colors=THREE_COLOURS, color_index=[0, -1, 2, 0]), r"LayerElementColor: Colors entry -1, it has 3$"),
    (dict(colors=THREE_COLOURS, color_index=[0, 1]),
     r"LayerElementColor: ByPolygonVertex needs ColorIndex entry 3, it has 2$"),
    (dict(colors=[[1, 0, "nan", 1]], color_mapping="AllSame"),
     r"LayerElementColor: non-finite colour \[1.0, 0.0, nan, 1.0\] at polygon corner 0$"),
    (dict(colors=[[1, 0, 0, "1e999"]], color_mapping="AllSame"), r"LayerElementColor: non-finite colour"),
    (dict(uvs=[[0, 0]] * 4, uv_index=[0, 1, 2, 3], uvs1=[[0, 0]] * 3, uv1_index=[0, 1, 7, 0]),
     r"mesh 'quad' LayerElementUV 1: UV entry 7, it has 3$"),
])
def test_malformed_fbx_colour_and_second_uv_layers(tmp_path, change, message):
    """A colour layer (or second UV layer) that does not fit its mesh is one line naming the
    mesh, the layer and what is wrong; never a silently wrong colour or an IndexError."""
    path = tmp_path / "bad.fbx"
    path.write_text(ascii_fbx(**QUAD_FBX, **change))
    with pytest.raises(TesseraError, match=message) as raised:
        load_model(path)
    assert "\n" not in raised.value.one_line()


def test_ascii_fbx_syntax_errors(tmp_path):
    good = ascii_fbx(**QUAD_FBX)
    for tag, text in {"unclosed": good[:good.rindex("}")], "stray": good.replace("Objects:  {", "Objects: } {"),
                      "noheader": good.replace("FBXHeaderExtension", "Header"),
                      "nesting": "; FBX 7.4.0 project file\n" + "A: {" * 200 + "}" * 200}.items():
        path = tmp_path / f"{tag}.fbx"
        path.write_text(text)
        assert load_or_clean_error(path) != "ok", tag


def _record(name: bytes, props: bytes, prop_count: int, start: int, children: bytes = b"") -> bytes:
    """One FBX 7.4 binary node record starting at byte `start` of the file."""
    body = bytes([len(name)]) + name + props + children + (bytes(13) if children else b"")
    end = start + 12 + len(body)
    return struct.pack("<III", end, prop_count, len(props)) + body


def _binary_fbx_with_vertices(count: int, payload: bytes, encoding: int) -> bytes:
    head = b"Kaydara FBX Binary  \x00\x1a\x00" + struct.pack("<I", 7400)
    array = b"d" + struct.pack("<III", count, encoding, len(payload)) + payload
    geometry_start = len(head) + 12 + 1 + len(b"Objects")
    vertices = _record(b"Vertices", array, 1, geometry_start + 12 + 1 + len(b"Geometry"))
    polygon = b"i" + struct.pack("<III", 3, 0, 12) + struct.pack("<3i", 0, 1, -3)
    vertices += _record(b"PolygonVertexIndex", polygon, 1, geometry_start + 12 + 1 + len(b"Geometry") + len(vertices))
    geometry = _record(b"Geometry", b"", 0, geometry_start, vertices)
    objects = _record(b"Objects", b"", 0, len(head), geometry)
    return head + objects + bytes(13)


def test_binary_fbx_compressed_array_bomb(tmp_path):
    """A compressed array whose declared length is absurd is refused before inflating it."""
    path = tmp_path / "bomb.fbx"
    path.write_bytes(_binary_fbx_with_vertices(0x7FFFFFFF, zlib.compress(bytes(10**6)), 1))
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match=r"FBX arrays of \d+ bytes is over"):
        load_model(path)


def test_binary_fbx_array_that_inflates_past_its_count(tmp_path):
    """Inflating stops one byte past the declared size: a 1 MB payload for 3 doubles is refused."""
    path = tmp_path / "liar.fbx"
    path.write_bytes(_binary_fbx_with_vertices(3, zlib.compress(bytes(10**6)), 1))
    with time_bound(SECONDS_PER_FILE), pytest.raises(TesseraError, match=r"declares 3 values but holds 25 bytes"):
        load_model(path)


def test_binary_fbx_bad_encoding_and_corrupt_zlib(tmp_path):
    for tag, data, message in [("enc", _binary_fbx_with_vertices(3, bytes(24), 7), "unknown FBX array encoding 7"),
                               ("zlib", _binary_fbx_with_vertices(3, b"\x78\x9c garbage", 1), "corrupt compressed"),
                               ("raw", _binary_fbx_with_vertices(3, bytes(20), 0), "3 values in 20 bytes")]:
        path = tmp_path / f"{tag}.fbx"
        path.write_bytes(data)
        with pytest.raises(TesseraError, match=message):
            load_model(path)


def test_fbx_geometry_records_are_bounded(tmp_path):
    text = ascii_fbx(**QUAD_FBX)
    block = text[text.index("\tGeometry: 100"):text.index("\tModel: 200")]
    path = tmp_path / "many.fbx"
    path.write_text(text.replace(block, block * 3))
    with pytest.raises(TesseraError, match="3 geometry records, more than 2"):
        read_model(path, MeshBudget(max_instances=2))
