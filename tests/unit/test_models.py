"""Model loading: real files from ../shared/testdata and small OBJ / glTF / FBX files written here.

Expected figures for the real files are computed independently of the loader where possible:
glTF accessor counts and min/max from the GLB's JSON chunk, FBX properties read from the raw
file text/bytes, and control points decoded by ufbx itself.
"""

from __future__ import annotations

import base64
import ctypes
import json
import re
import struct
import zlib

import numpy as np
import pytest
import ufbx

from model_files import QUAD_FBX, QUAD_INDICES, QUAD_POSITIONS, QUAD_UVS, GltfWriter, ascii_fbx
from model_files import quad_writer as _quad_writer
from tessera.assets.models import inspect_model, load_model
from tessera.errors import TesseraError


# ---------------------------------------------------------------- helpers for the real files


def _glb_json(path):
    data = path.read_bytes()
    length, kind = struct.unpack_from("<II", data, 12)
    assert kind == 0x4E4F534A
    return json.loads(data[20:20 + length])


def _ufbx_points(mesh) -> np.ndarray:
    """ufbx's control points as the doubles ufbx stores (the binding mislabels them float32)."""
    view = mesh.vertex_positions
    address = view.__array_interface__["data"][0]
    count = view.shape[0]
    return np.ctypeslib.as_array((ctypes.c_double * (count * 3)).from_address(address)).reshape(-1, 3).copy()


def _ufbx_uvs(mesh) -> np.ndarray:
    view = mesh.vertex_uvs
    address = view.__array_interface__["data"][0]
    return np.ctypeslib.as_array((ctypes.c_double * (view.shape[0] * 2)).from_address(address)).reshape(-1, 2).copy()


def _binary_p70_doubles(data: bytes, name: str) -> tuple[float, float, float]:
    """The three doubles of a binary FBX `P: "<name>", type, label, flags, x, y, z` record."""
    position = data.rfind(struct.pack("<I", len(name)) + name.encode())  # the object, not the template
    assert position > 0, name
    position += 4 + len(name)
    for _ in range(3):  # the type, label and flags strings
        assert data[position:position + 1] == b"S"
        (length,) = struct.unpack_from("<I", data, position + 1)
        position += 5 + length
    values = []
    for _ in range(3):
        assert data[position:position + 1] == b"D"
        values.append(struct.unpack_from("<d", data, position + 1)[0])
        position += 9
    return tuple(values)


def _euler_xyz(degrees) -> np.ndarray:
    """FBX eEulerXYZ: rotate about X, then Y, then Z (column vectors: Rz @ Ry @ Rx)."""
    x, y, z = np.radians(degrees)
    rx = np.array([[1, 0, 0], [0, np.cos(x), -np.sin(x)], [0, np.sin(x), np.cos(x)]])
    ry = np.array([[np.cos(y), 0, np.sin(y)], [0, 1, 0], [-np.sin(y), 0, np.cos(y)]])
    rz = np.array([[np.cos(z), -np.sin(z), 0], [np.sin(z), np.cos(z), 0], [0, 0, 1]])
    return rz @ ry @ rx


def _assert_cube_corner_normals(mesh):
    """Smooth normals generated on a centred 8-corner cube: unit length, pointing out of the
    corner's octant (area weighting makes the exact direction depend on the triangulation)."""
    np.testing.assert_allclose(np.linalg.norm(mesh.normals, axis=1), 1.0, atol=1e-6)
    assert (np.sign(mesh.normals) == np.sign(mesh.positions)).all()


def _assert_winding_matches_normals(mesh, share=1.0):
    """Counter-clockwise front faces: each triangle's geometric normal agrees with its vertex
    normals (for a real, smooth-shaded mesh: at least `share` of the non-degenerate ones)."""
    tri = mesh.indices.reshape(-1, 3)
    p = mesh.positions.astype(np.float64)
    face = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]])
    area = np.linalg.norm(face, axis=1)
    solid = area > 1e-9 * area.max()
    agree = np.sum(face * mesh.normals[tri].sum(axis=1), axis=1) > 0
    assert agree[solid].mean() >= share


# ---------------------------------------------------------------- real files


def test_box_textured_glb_matches_its_accessors(testdata):
    path = testdata / "gltf" / "BoxTextured.glb"
    document = _glb_json(path)
    primitive = document["meshes"][0]["primitives"][0]
    position = document["accessors"][primitive["attributes"]["POSITION"]]
    index_count = document["accessors"][primitive["indices"]]["count"]
    root_matrix = np.array(document["nodes"][0]["matrix"], np.float64).reshape(4, 4).T
    corners = np.array([[x, y, z, 1.0] for x in (position["min"][0], position["max"][0])
                        for y in (position["min"][1], position["max"][1])
                        for z in (position["min"][2], position["max"][2])])
    placed = (corners @ root_matrix.T)[:, :3]

    mesh = load_model(path)
    info = inspect_model(path)

    assert mesh.vertex_count == position["count"] == info["vertices"]
    assert mesh.triangle_count == index_count // 3 == info["triangles"]
    np.testing.assert_allclose(info["bounds"], [placed.min(axis=0), placed.max(axis=0)], atol=1e-6)
    assert info["meshes"] == len(document["meshes"])
    assert info["attributes"] == {"normals": True, "uvs": True, "tangents": False, "uvs1": False, "colors": False}
    assert [m["name"] for m in info["materials"]] == [document["materials"][0]["name"]]
    image = document["images"][document["textures"][0]["source"]]
    assert "bufferView" in image and mesh.materials[0].albedo.shown == "embedded:image0"
    assert info["textures"] == ["embedded:image0"]
    _assert_winding_matches_normals(mesh)
    assert np.allclose(np.linalg.norm(mesh.tangents[:, :3], axis=1), 1.0, atol=1e-5)


def test_box_fbx_is_a_cube_placed_by_its_geometric_transform(testdata):
    path = testdata / "fbx" / "box.fbx"
    data = path.read_bytes()
    translation = np.array(_binary_p70_doubles(data, "GeometricTranslation"))
    rotation = _euler_xyz(_binary_p70_doubles(data, "GeometricRotation"))
    scale = np.array(_binary_p70_doubles(data, "GeometricScaling"))
    with ufbx.load_file(str(path)) as scene:
        points = _ufbx_points(scene.meshes[0])
        unit = scene.settings.unit_meters
    expected = (points * scale) @ rotation.T * unit + translation * unit

    mesh = load_model(path)
    info = inspect_model(path)

    assert (info["meshes"], mesh.triangle_count, mesh.vertex_count) == (1, 12, 24)
    np.testing.assert_allclose(info["bounds"], [expected.min(axis=0), expected.max(axis=0)], atol=1e-6)
    np.testing.assert_allclose(mesh.positions.mean(axis=0), translation * unit, atol=1e-6)
    assert info["attributes"] == {"normals": True, "uvs": False, "tangents": False, "uvs1": False, "colors": True}
    assert [m["name"] for m in info["materials"]] == ["Material_50"]
    _assert_winding_matches_normals(mesh)
    # Flat file normals on a cube: each one is perpendicular to the four edges of its face.
    for face in range(6):
        tri = mesh.indices[face * 6:face * 6 + 6]
        normal = mesh.normals[tri[0]]
        assert np.allclose(mesh.normals[tri], normal, atol=1e-5)


def _binary_double_array(data: bytes, name: str) -> np.ndarray:
    """The doubles of the first binary FBX record `name` holding one array property ('d')."""
    position = data.find(bytes([len(name)]) + name.encode())
    assert position > 0, name
    position += 1 + len(name)
    assert data[position:position + 1] == b"d"
    count, encoding, length = struct.unpack_from("<III", data, position + 1)
    payload = data[position + 13:position + 13 + length]
    values = np.frombuffer(zlib.decompress(payload) if encoding else payload, "<f8")
    assert len(values) == count
    return values


def _srgb_decoded(values) -> np.ndarray:
    """IEC 61966-2-1's decoding, written out here rather than taken from the loader."""
    c = np.asarray(values, np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def test_box_fbx_vertex_colours_are_its_one_colour_decoded_from_srgb(testdata):
    """assimp's box.fbx paints every corner (250, 215, 99)/255, alpha 1, in a ByVertice colour
    layer that says IndexToDirect and has no ColorIndex (read directly, as assimp does). Every
    vertex carries that colour, RGB decoded from sRGB (three.js' FBXLoader, Blender's default)."""
    path = testdata / "fbx" / "box.fbx"
    stored = _binary_double_array(path.read_bytes(), "Colors").reshape(-1, 4)
    np.testing.assert_allclose(stored, np.tile([250 / 255, 215 / 255, 99 / 255, 1.0], (24, 1)), atol=1e-12)
    mesh = load_model(path)
    assert mesh.colors is not None and mesh.colors.shape == (mesh.vertex_count, 4)
    expected = [*_srgb_decoded([250 / 255, 215 / 255, 99 / 255]), 1.0]  # about (0.956, 0.680, 0.125, 1)
    np.testing.assert_allclose(mesh.colors, np.tile(expected, (mesh.vertex_count, 1)), atol=1e-6)
    assert mesh.uvs1 is None


@pytest.mark.parametrize("name", ["fbx/spider.fbx", "fbx/embedded_ascii_box.FBX", "fbx/boxWithCompressedCTypeArray.FBX",
                                  "fbx/box_orphant_embedded_texture.fbx"])
def test_fbx_files_without_a_colour_layer_have_no_colours(testdata, name):
    mesh = load_model(testdata / name)
    assert mesh.colors is None
    assert inspect_model(testdata / name)["attributes"]["colors"] is False


def test_compressed_array_box_has_generated_normals(testdata):
    path = testdata / "fbx" / "boxWithCompressedCTypeArray.FBX"
    with ufbx.load_file(str(path)) as scene:
        points = _ufbx_points(scene.meshes[0])
        unit = scene.settings.unit_meters
        faces = scene.meshes[0].num_faces
    mesh = load_model(path)
    info = inspect_model(path)
    assert (faces, mesh.vertex_count, mesh.triangle_count) == (6, 8, 12)
    np.testing.assert_allclose(info["bounds"], [points.min(axis=0) * unit, points.max(axis=0) * unit], atol=1e-7)
    assert info["attributes"] == {"normals": False, "uvs": False, "tangents": False, "uvs1": False, "colors": False}
    _assert_cube_corner_normals(mesh)
    _assert_winding_matches_normals(mesh)


def test_spider_merges_19_meshes_with_their_node_transforms(testdata):
    path = testdata / "fbx" / "spider.fbx"
    placed, triangles, uv_values = [], 0, []
    with ufbx.load_file(str(path)) as scene:
        unit = scene.settings.unit_meters
        file_textures = sorted(t.relative_filename.replace("\\", "/") for t in scene.textures)
        for node in scene.nodes:
            if node.mesh is not None:
                world = node.world_transform.T
                points = _ufbx_points(node.mesh)
                placed.append((points @ world[:3, :3].T + world[:3, 3]) * unit)
                triangles += node.mesh.num_triangles
                uv_values.append(_ufbx_uvs(node.mesh))
        mesh_count = len(scene.meshes)
    placed = np.concatenate(placed)

    mesh = load_model(path)
    info = inspect_model(path)

    assert mesh_count == info["meshes"] == 19
    assert mesh.triangle_count == triangles == info["triangles"]
    np.testing.assert_allclose(info["bounds"], [placed.min(axis=0), placed.max(axis=0)], rtol=1e-5, atol=1e-4)
    assert info["attributes"] == {"normals": True, "uvs": True, "tangents": False, "uvs1": False, "colors": False}
    assert len(mesh.submeshes) == 19 and info["material_count"] == 4
    # As the file states them (Windows paths from the author's machine, shown as written).
    assert [t.replace("\\", "/") for t in info["textures"]] == file_textures
    assert all(t.endswith(".jpg") for t in file_textures)
    # IndexToDirect UVs: every UV in the mesh is one the file holds (FBX v is already bottom-up).
    known = {tuple(np.round(uv, 5)) for uv in np.concatenate(uv_values)}
    assert {tuple(np.round(uv, 5)) for uv in mesh.uvs.astype(np.float64)} <= known
    _assert_winding_matches_normals(mesh, share=0.97)


def test_ascii_fbx_box_is_converted_from_z_up_inches(testdata):
    path = testdata / "fbx" / "embedded_ascii_box.FBX"
    text = path.read_text(errors="replace")
    raw = np.array(re.search(r"Vertices: \*\d+ \{\s*a: ([^}]*)\}", text).group(1).split(","), float).reshape(-1, 3)
    model = text[text.index('"Model::Box001"'):]
    scale = float(re.search(r'"Lcl Scaling".*?"A",([-\d.e]+)', model).group(1))
    offset = float(re.search(r'"Lcl Translation".*?"A",([-\d.e]+)', model).group(1))
    unit = float(re.search(r'"UnitScaleFactor".*?"",([-\d.e]+)', text).group(1)) / 100.0
    assert re.search(r'"UpAxis".*?"",2', text) and re.search(r'"FrontAxisSign".*?"",-1', text)
    local = raw * scale + [offset, 0, 0]
    expected = np.column_stack([local[:, 0], local[:, 2], -local[:, 1]]) * unit  # Z-up, front -Y

    mesh = load_model(path)
    info = inspect_model(path)

    assert (mesh.vertex_count, mesh.triangle_count, info["meshes"]) == (24, 12, 1)
    np.testing.assert_allclose(info["bounds"], [expected.min(axis=0), expected.max(axis=0)], atol=1e-6)
    assert info["ascii"] is True and info["fbx_version"] == 7400
    assert info["attributes"] == {"normals": True, "uvs": True, "tangents": True, "uvs1": False, "colors": False}
    assert mesh.materials[0].albedo.shown == "embedded:uv_test.png"
    assert info["textures"] == ["embedded:uv_test.png"]
    _assert_winding_matches_normals(mesh)
    # The box stands on the ground after the Z-up -> Y-up turn: its top face normal is +Y.
    tri = mesh.indices.reshape(-1, 3)
    top = (mesh.positions[tri, 1] > mesh.positions[:, 1].max() - 1e-6).all(axis=1)
    assert top.sum() == 2
    np.testing.assert_allclose(mesh.normals[tri[top].ravel()], np.tile([0, 1, 0], (6, 1)), atol=1e-5)


# ---------------------------------------------------------------- OBJ written here


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return path


CUBE_V = "".join(f"v {x} {y} {z}\n" for x in (-1, 1) for y in (-1, 1) for z in (-1, 1))
# Faces of the cube above (vertex k = 4*(x>0) + 2*(y>0) + (z>0) + 1), counter-clockwise outside.
CUBE_F = "f 1 2 4 3\nf 5 7 8 6\nf 1 5 6 2\nf 3 4 8 7\nf 1 3 7 5\nf 2 6 8 4\n"


def test_obj_quad_is_fan_triangulated_with_generated_normals(tmp_path):
    path = _write(tmp_path, "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")
    mesh = load_model(path)
    assert mesh.indices.tolist() == [0, 1, 2, 0, 2, 3]
    np.testing.assert_array_equal(mesh.positions, [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]])
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (4, 1)))
    np.testing.assert_array_equal(mesh.uvs, np.zeros((4, 2)))
    assert np.isfinite(mesh.tangents).all() and np.allclose(np.abs(mesh.tangents[:, 3]), 1)
    assert inspect_model(path)["attributes"] == {"normals": False, "uvs": False, "tangents": False, "uvs1": False, "colors": False}


def test_obj_cube_without_normals(tmp_path):
    mesh = load_model(_write(tmp_path, "cube.obj", CUBE_V + CUBE_F))
    assert (mesh.vertex_count, mesh.triangle_count) == (8, 12)
    _assert_cube_corner_normals(mesh)
    _assert_winding_matches_normals(mesh)


def test_obj_generated_normals_of_a_plane_point_up(tmp_path):
    grid = "".join(f"v {x} 0 {z}\n" for z in range(3) for x in range(3))
    faces = "".join(f"f {r * 3 + c + 1} {r * 3 + c + 4} {r * 3 + c + 5} {r * 3 + c + 2}\n"
                    for r in range(2) for c in range(2))
    mesh = load_model(_write(tmp_path, "plane.obj", grid + faces))
    np.testing.assert_allclose(mesh.normals, np.tile([0, 1, 0], (9, 1)), atol=1e-7)
    assert mesh.triangle_count == 8


def test_obj_negative_indices_equal_positive_ones(tmp_path):
    body = "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
    positive = load_model(_write(tmp_path, "p.obj", body + "f 1/1/1 2/2/1 3/3/1\n"))
    negative = load_model(_write(tmp_path, "n.obj", body + "f -3/-3/-1 -2/-2/-1 -1/-1/-1\n"))
    for name in ("positions", "normals", "uvs", "tangents", "indices"):
        np.testing.assert_array_equal(getattr(positive, name), getattr(negative, name))
    np.testing.assert_array_equal(positive.uvs, [[0, 0], [1, 0], [1, 1]])
    np.testing.assert_allclose(positive.tangents, [[1, 0, 0, 1]] * 3, atol=1e-7)


def test_obj_pentagon_and_groups_with_materials(tmp_path):
    _write(tmp_path, "m.mtl", "newmtl red\nKd 1 0 0\nmap_Kd textures\\red.png\n"
                              "map_Bump -bm 0.5 red_n.png\ndisp -mm 0 1 red_h.png\nnewmtl blue\nKd 0 0 1\n")
    text = ("mtllib m.mtl\nv 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\n"
            "o first\nusemtl red\nf 1 2 3 4 5\no second\nusemtl blue\nf 1 2 3\n")
    path = _write(tmp_path, "groups.obj", text)
    mesh = load_model(path)
    assert [(s.first, s.count, s.material) for s in mesh.submeshes] == [(0, 9, 0), (9, 3, 1)]
    assert mesh.indices[:9].tolist() == [0, 1, 2, 0, 2, 3, 0, 3, 4]
    red, blue = mesh.materials
    assert (red.name, red.albedo.shown, red.normal.shown, red.height.shown, red.albedo_color) == \
        ("red", "textures\\red.png", "red_n.png", "red_h.png", (1.0, 0.0, 0.0))
    # Resolved beside the .mtl, separators made '/' (the files need not exist to be named).
    assert red.albedo.path == tmp_path / "textures" / "red.png" and red.normal_scale == 0.5
    assert (blue.name, blue.albedo, blue.albedo_color) == ("blue", None, (0.0, 0.0, 1.0))
    info = inspect_model(path)
    assert info["meshes"] == 2 and info["textures"] == ["red_h.png", "red_n.png", "textures\\red.png"]


# ---------------------------------------------------------------- glTF written here


@pytest.mark.parametrize("form", ["data-uri", "external", "glb"])
def test_gltf_quad_in_every_container(tmp_path, form):
    writer = _quad_writer()
    if form == "glb":
        path = writer.write_glb(tmp_path / "quad.glb")
    else:
        path = writer.write_gltf(tmp_path / "quad.gltf", embed=form == "data-uri")
    mesh = load_model(path)
    np.testing.assert_array_equal(mesh.positions, QUAD_POSITIONS)
    assert mesh.indices.tolist() == QUAD_INDICES
    np.testing.assert_allclose(mesh.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]])  # flipped to bottom-left
    np.testing.assert_allclose(mesh.tangents, np.tile([1, 0, 0, 1], (4, 1)), atol=1e-6)


def test_gltf_node_hierarchy_transforms_positions_and_normals(tmp_path):
    writer = GltfWriter()
    normal = (np.float32([1, 1, 0]) / np.sqrt(2)).astype(np.float32)
    attributes = {"POSITION": writer.accessor(QUAD_POSITIONS, "VEC3"),
                  "NORMAL": writer.accessor(np.tile(normal, (4, 1)), "VEC3")}
    mesh_number = writer.mesh(attributes, QUAD_INDICES)
    child = writer.node(root=False, mesh=mesh_number, scale=[2, 1, 1])
    writer.node(children=[child], translation=[10, 0, 0])
    mesh = load_model(writer.write_gltf(tmp_path / "tree.gltf"))
    np.testing.assert_allclose(mesh.positions, QUAD_POSITIONS * [2, 1, 1] + [10, 0, 0])
    expected = np.array([0.5, 1, 0]) / np.linalg.norm([0.5, 1, 0])  # inverse-transpose of the scale
    np.testing.assert_allclose(mesh.normals, np.tile(expected, (4, 1)), atol=1e-6)


def test_gltf_mirroring_node_flips_winding_and_handedness(tmp_path):
    plain = load_model(_quad_writer().write_gltf(tmp_path / "plain.gltf"))
    mirrored = load_model(_quad_writer(scale=[-1, 1, 1]).write_gltf(tmp_path / "mirror.gltf"))
    np.testing.assert_allclose(mirrored.positions, plain.positions * [-1, 1, 1])
    assert mirrored.indices.tolist() == [2, 1, 0, 3, 2, 0]
    np.testing.assert_allclose(mirrored.normals, plain.normals)  # a quad in XY keeps its +Z normal
    assert (mirrored.tangents[:, 3] == -plain.tangents[:, 3]).all()
    _assert_winding_matches_normals(mirrored)


def test_gltf_matrix_rotation_and_quaternion_agree(tmp_path):
    half = np.sqrt(0.5)  # 90 degrees about +Y
    by_quaternion = load_model(_quad_writer(rotation=[0, half, 0, half]).write_gltf(tmp_path / "q.gltf"))
    matrix = [0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1]  # column-major
    by_matrix = load_model(_quad_writer(matrix=matrix).write_gltf(tmp_path / "m.gltf"))
    np.testing.assert_allclose(by_quaternion.positions, by_matrix.positions, atol=1e-6)
    np.testing.assert_allclose(by_matrix.positions[1], [0, 0, -1], atol=1e-7)
    np.testing.assert_allclose(by_matrix.normals, np.tile([1, 0, 0], (4, 1)), atol=1e-6)


def test_gltf_interleaved_normalized_and_sparse_accessors(tmp_path):
    writer = GltfWriter()
    interleaved = np.zeros(4, dtype=[("p", "<f4", 3), ("uv", "<u2", 2)])
    interleaved["p"] = QUAD_POSITIONS
    interleaved["uv"] = (QUAD_UVS * 65535).astype(np.uint16)
    view = writer.view(interleaved.tobytes(), stride=interleaved.itemsize)
    writer.doc["accessors"] += [
        {"bufferView": view, "byteOffset": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
        {"bufferView": view, "byteOffset": 12, "componentType": 5123, "normalized": True, "count": 4,
         "type": "VEC2"},
    ]
    sparse_indices = writer.view(np.array([2], np.uint8).tobytes())
    sparse_values = writer.view(np.float32([[5, 5, 0]]).tobytes())
    writer.doc["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": sparse_indices,
                                                                    "componentType": 5121},
                                            "values": {"bufferView": sparse_values}}
    writer.node(mesh=writer.mesh({"POSITION": 0, "TEXCOORD_0": 1}, QUAD_INDICES))
    mesh = load_model(writer.write_glb(tmp_path / "packed.glb"))
    np.testing.assert_allclose(mesh.positions, [[0, 0, 0], [1, 0, 0], [5, 5, 0], [0, 1, 0]])
    np.testing.assert_allclose(mesh.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]], atol=1e-6)


def test_gltf_triangle_strip_and_unindexed(tmp_path):
    writer = GltfWriter()
    strip = np.float32([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]])
    writer.node(mesh=writer.mesh({"POSITION": writer.accessor(strip, "VEC3")}, mode=5))
    mesh = load_model(writer.write_gltf(tmp_path / "strip.gltf"))
    assert mesh.indices.tolist() == [0, 1, 2, 2, 1, 3]
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (4, 1)), atol=1e-7)


def test_gltf_material_texture_uri_is_reported(tmp_path):
    writer = _quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    writer.doc["materials"] = [{"name": "brick", "pbrMetallicRoughness": {"baseColorTexture": {"index": 0},
                                                                        "baseColorFactor": [0.5, 0.25, 1, 1]},
                                "normalTexture": {"index": 1}}]
    writer.doc["textures"] = [{"source": 0}, {"source": 1}]
    writer.doc["images"] = [{"uri": "tex/brick%20albedo.png"}, {"uri": "brick_n.png"}]
    info = inspect_model(writer.write_gltf(tmp_path / "material.gltf"))
    assert [m["name"] for m in info["materials"]] == ["brick"]
    assert info["textures"] == ["brick_n.png", "tex/brick albedo.png"]


# ---------------------------------------------------------------- ASCII FBX 7.4 written here




def test_ascii_fbx_quad_loads_with_index_to_direct_uvs(tmp_path):
    path = _write(tmp_path, "quad.fbx", ascii_fbx(**QUAD_FBX, uvs=[[0, 0], [1, 0], [1, 1], [0, 1]],
                                                  uv_index=[0, 1, 2, 3], normals=[[0, 0, 1]] * 4))
    mesh = load_model(path)
    np.testing.assert_allclose(mesh.positions, QUAD_FBX["vertices"], atol=1e-7)
    assert mesh.indices.tolist() == [0, 1, 2, 0, 2, 3]
    np.testing.assert_allclose(mesh.uvs, [[0, 0], [1, 0], [1, 1], [0, 1]])
    np.testing.assert_allclose(mesh.normals, np.tile([0, 0, 1], (4, 1)))
    np.testing.assert_allclose(mesh.tangents, np.tile([1, 0, 0, 1], (4, 1)), atol=1e-6)
    info = inspect_model(path)
    assert info["attributes"] == {"normals": True, "uvs": True, "tangents": False, "uvs1": False, "colors": False}
    assert info["ascii"] and info["fbx_version"] == 7400


COLOURED_QUAD = dict(uvs=[[0, 0], [1, 0], [1, 1], [0, 1]], uv_index=[0, 1, 2, 3],
                     uvs1=[[0.5, 0.5], [0.25, 0.75], [0.0, 0.125]], uv1_index=[2, 1, 0, 1],
                     colors=[[1, 0, 0, 1], [0, 0.5, 1, 0.25], [0.2, 0.2, 0.2, 0.5]], color_index=[1, 0, 2, 0])


def test_ascii_fbx_by_polygon_vertex_colours_and_a_second_uv_set(tmp_path):
    """ByPolygonVertex + IndexToDirect colours and two UV layers: each corner gets its own
    entry (corner 3 shares colour 0 with corner 1 and the second set's uv 1, but not its
    position, so no vertex is welded away)."""
    path = _write(tmp_path, "painted.fbx", ascii_fbx(**QUAD_FBX, **COLOURED_QUAD))
    mesh = load_model(path)
    np.testing.assert_allclose(mesh.positions, QUAD_FBX["vertices"], atol=1e-7)
    colours = np.array(COLOURED_QUAD["colors"], float)[COLOURED_QUAD["color_index"]]
    np.testing.assert_allclose(mesh.colors[:, :3], _srgb_decoded(colours[:, :3]), atol=1e-6)
    np.testing.assert_allclose(mesh.colors[:, 3], colours[:, 3], atol=1e-7)  # alpha is linear
    np.testing.assert_allclose(mesh.uvs1, np.array(COLOURED_QUAD["uvs1"])[COLOURED_QUAD["uv1_index"]], atol=1e-7)
    np.testing.assert_allclose(mesh.uvs, COLOURED_QUAD["uvs"], atol=1e-7)  # the first set stays the first
    assert inspect_model(path)["attributes"] == {"normals": False, "uvs": True, "tangents": False, "uvs1": True,
                                                 "colors": True}


@pytest.mark.parametrize("mapping, index, expected", [
    ("ByVertice", None, [0, 1, 2, 1]),  # per control point, read directly
    ("ByPolygon", [2], [2, 2, 2, 2]),  # one polygon, through ColorIndex
    ("AllSame", None, [0, 0, 0, 0]),
])
def test_ascii_fbx_colour_mappings(tmp_path, mapping, index, expected):
    colours = [[0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 0.0], [0.5, 0.25, 0.75, 1.0]]
    if mapping == "ByVertice":
        colours = colours + [colours[1]]  # four control points
    path = _write(tmp_path, "mapped.fbx", ascii_fbx(**QUAD_FBX, colors=colours, color_index=index,
                                                    color_mapping=mapping))
    mesh = load_model(path)
    wanted = np.array(colours, float)[expected]
    np.testing.assert_allclose(mesh.colors, np.column_stack([_srgb_decoded(wanted[:, :3]), wanted[:, 3]]),
                               atol=1e-6)


def test_ascii_fbx_colours_outside_0_1_are_clamped(tmp_path):
    """Maya writes colours above 1 (and below 0); as albedo factors they would make a surface
    return more light than it receives, so they are clamped (as assimp's viewer does)."""
    path = _write(tmp_path, "bright.fbx", ascii_fbx(**QUAD_FBX, colors=[[1.5, -0.25, 0.5, 2.0]],
                                                    color_mapping="AllSame"))
    mesh = load_model(path)
    np.testing.assert_allclose(mesh.colors, np.tile([1.0, 0.0, _srgb_decoded(0.5), 1.0], (4, 1)), atol=1e-6)


@pytest.mark.parametrize("uv_set, texcoord", [("map2", 1), ("map1", 0), ("", 0), ("no such set", 0)])
def test_fbx_texture_reads_the_uv_set_it_names(tmp_path, uv_set, texcoord):
    """A texture's UVSet names a UV layer of the mesh; the second layer's name reads uvs1,
    anything else the first set."""
    path = _write(tmp_path, "named.fbx", ascii_fbx(**QUAD_FBX, **COLOURED_QUAD, texture_uv_set=uv_set))
    mesh = load_model(path)
    assert mesh.materials[0].albedo is not None and mesh.materials[0].albedo.texcoord == texcoord
    assert inspect_model(path)["materials"][0]["maps"]["albedo"]["texcoord"] == texcoord


def test_box_orphant_fbx_second_uv_layer_is_uvs1(testdata):
    """3ds Max wrote two UV channels (UVChannel_1, UVChannel_3); the texture names the first."""
    path = testdata / "fbx" / "box_orphant_embedded_texture.fbx"
    second_layer = _fbx_layer_values(path, "LayerElementUV", 1, "UV", 2)
    mesh = load_model(path)
    assert mesh.uvs1 is not None
    assert {tuple(np.round(uv, 5)) for uv in mesh.uvs1.astype(np.float64)} <= \
        {tuple(np.round(uv, 5)) for uv in second_layer}
    assert not np.allclose(mesh.uvs1, mesh.uvs)
    assert mesh.materials[0].albedo.texcoord == 0


def _fbx_layer_values(path, element: str, number: int, values: str, width: int) -> np.ndarray:
    from tessera.assets.models.fbx_document import FbxDocument
    from tessera.assets.validate import DEFAULT_BUDGET

    document = FbxDocument(path.read_bytes(), str(path), DEFAULT_BUDGET)
    layer = next(n for n in document.walk() if n.name == element and n.props and n.props[0] == number)
    return document.array(layer.child(values), values).reshape(-1, width)


def test_ascii_fbx_node_transform_units_and_axes(tmp_path):
    # 90 degrees about Y, then moved by (1, 2, 3) centimetres, in a Z-up file.
    path = _write(tmp_path, "moved.fbx", ascii_fbx(**QUAD_FBX, translation=(1, 2, 3), rotation=(0, 90, 0),
                                                   unit_scale=1.0, up_axis=2, front_axis=1, front_sign=-1))
    mesh = load_model(path)
    local = np.array(QUAD_FBX["vertices"], float) @ _euler_xyz((0, 90, 0)).T + [1, 2, 3]
    expected = np.column_stack([local[:, 0], local[:, 2], -local[:, 1]]) * 0.01
    np.testing.assert_allclose(mesh.positions, expected, atol=1e-7)
    _assert_winding_matches_normals(mesh)


def test_ascii_fbx_uv_index_out_of_range_is_an_error(tmp_path):
    path = _write(tmp_path, "bad_uv.fbx", ascii_fbx(**QUAD_FBX, uvs=[[0, 0]], uv_index=[0, 0, 7, 0]))
    with pytest.raises(TesseraError, match=r"bad_uv\.fbx: .*UV entry 7, it has 1"):
        load_model(path)


FBX_61_QUAD = """; FBX 6.1.0 project file
; ----------------------------------------------------

FBXHeaderExtension:  {
	FBXHeaderVersion: 1003
	FBXVersion: 6100
}

Definitions:  {
	Version: 100
	Count: 2
	ObjectType: "Model" {
		Count: 1
	}
}

Objects:  {
	Model: "Model::quad", "Mesh" {
		Version: 232
		Properties60:  {
			Property: "Lcl Translation", "Lcl Translation", "A+",1,2,3
			Property: "Lcl Rotation", "Lcl Rotation", "A+",0,0,0
			Property: "Lcl Scaling", "Lcl Scaling", "A+",1,1,1
		}
		MultiLayer: 0
		MultiTake: 1
		Shading: Y
		Culling: "CullingOff"
		Vertices: 0,0,0,1,0,0,1,1,0
,0,1,0
		PolygonVertexIndex: 0,1,2,-4
		GeometryVersion: 124
		LayerElementUV: 0 {
			Version: 101
			Name: "UVTex"
			MappingInformationType: "ByPolygonVertex"
			ReferenceInformationType: "IndexToDirect"
			UV: 0,0,1,0,1,1,0,1
			UVIndex: 3,2,1,0
		}
		Layer: 0 {
			Version: 100
			LayerElement:  {
				Type: "LayerElementUV"
				TypedIndex: 0
			}
		}
	}
}

Connections:  {
	Connect: "OO", "Model::quad", "Model::Scene"
}
"""


def test_ascii_fbx_6_1_with_geometry_inside_the_model(tmp_path):
    """FBX 6.x keeps the geometry in the Model record, names objects instead of ids and has
    no axis settings (so the FBX default, centimetres with Y up, applies)."""
    mesh = load_model(_write(tmp_path, "quad61.fbx", FBX_61_QUAD))
    np.testing.assert_allclose(mesh.positions, (np.array(QUAD_FBX["vertices"]) + [1, 2, 3]) * 0.01, atol=1e-8)
    np.testing.assert_allclose(mesh.uvs, [[0, 1], [1, 1], [1, 0], [0, 0]])  # UVIndex 3, 2, 1, 0
    assert mesh.indices.tolist() == [0, 1, 2, 0, 2, 3]
    assert inspect_model(tmp_path / "quad61.fbx")["fbx_version"] == 6100


def test_unknown_suffix_is_refused(tmp_path):
    with pytest.raises(TesseraError, match=r"unknown model format '\.stl'"):
        load_model(_write(tmp_path, "thing.stl", "solid x\n"))


def test_missing_file_is_an_error(tmp_path):
    with pytest.raises(TesseraError, match=r"nothing\.obj: cannot read model file"):
        load_model(tmp_path / "nothing.obj")


def test_budget_is_enforced(tmp_path):
    path = _write(tmp_path, "cube.obj", CUBE_V + CUBE_F)
    with pytest.raises(TesseraError, match="over the limit of 5"):
        load_model(path, max_triangles=5)


def test_obj_part_with_some_corners_lacking_uvs_drops_them(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\nf 1 3 4\n"
    path = _write(tmp_path, "mixed.obj", text)
    mesh = load_model(path)
    np.testing.assert_array_equal(mesh.uvs, np.zeros((4, 2)))
    assert mesh.indices.tolist() == [0, 1, 2, 0, 2, 3]
    assert inspect_model(path)["attributes"]["uvs"] is False
