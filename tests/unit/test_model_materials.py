"""Materials from model files (no GL): every glTF material feature, OBJ/MTL as real exporters
write it, FBX with embedded textures, the scene file's key-by-key override, KHR_texture_transform
in tessera's UV convention, and the texture paths of real files in ../shared/testdata."""

from __future__ import annotations

import math

import numpy as np
import pytest

from model_files import every_map_gltf, fbx_with_embedded_texture, many_materials_gltf, material_colour, obj_with_mtl
from tessera.assets.maps import read_map
from tessera.assets.models import inspect_model, load_model
from tessera.errors import TesseraError
from tessera.scene.material import SurfaceMaterial, TextureRef, UvTransform, resolve_material
from tessera.scene.scene import Material


# ---------------------------------------------------------------- glTF


def test_every_gltf_material_feature_is_read(tmp_path):
    mesh = load_model(every_map_gltf(tmp_path))
    (material,) = mesh.materials
    assert (material.albedo_color, material.opacity) == ((0.9, 0.8, 0.7), 0.6)
    assert material.albedo.embedded == "base" and material.albedo.texcoord == 0
    assert material.albedo.transform == UvTransform(offset=(0.25, 0.0), rotation=0.5, scale=(0.5, 2.0))
    assert (material.albedo.sampler.wrap_s, material.albedo.sampler.wrap_t) == ("clamp", "mirror")
    assert (material.albedo.sampler.min_filter, material.albedo.sampler.mag_filter) == ("nearest", "nearest")
    assert material.normal.embedded == "image1" and material.normal_scale == 0.7  # a data: uri
    assert material.occlusion.path == tmp_path / "occlusion.png" and material.occlusion_strength == 0.6
    assert material.emissive.path == tmp_path / "emissive map.png"  # the uri's %20 decoded
    assert material.emissive_color == (3.0, 1.5, 0.75)  # emissiveFactor x KHR_materials_emissive_strength
    assert (material.metallic, material.roughness) == (0.3, 0.6)
    assert material.metallic_roughness.path == tmp_path / "mr.png" and material.metallic_roughness.texcoord == 1
    assert (material.alpha_mode, material.alpha_cutoff, material.double_sided) == ("mask", 0.3, True)
    assert material.unsupported == ("KHR_materials_sheen",)
    # COLOR_0 as stored; TEXCOORD_1 with v turned bottom-up like TEXCOORD_0.
    np.testing.assert_allclose(mesh.colors, [[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.5]])
    np.testing.assert_allclose(mesh.uvs1, np.column_stack([mesh.uvs[:, 0] * 0.5, 1 - (1 - mesh.uvs[:, 1]) * 0.5]))
    # Every map loads, from each of the places a glTF keeps images.
    for key, ref in material.maps().items():
        image = read_map(ref, mesh.images)
        assert image.width > 0, key


def test_inspect_lists_each_map_whether_it_loads_and_what_is_unsupported(tmp_path):
    path = every_map_gltf(tmp_path)
    (tmp_path / "mr.png").unlink()
    info = inspect_model(path)
    maps = info["materials"][0]["maps"]
    assert set(maps) == {"albedo", "normal", "occlusion", "emissive", "metallic_roughness"}
    assert all(maps[k]["ok"] for k in ("albedo", "normal", "occlusion", "emissive"))
    assert not maps["metallic_roughness"]["ok"] and "material 'everything'" in maps["metallic_roughness"]["error"]
    assert "no such file" in maps["metallic_roughness"]["error"]
    assert maps["albedo"]["transform"] == {"offset": [0.25, 0.0], "rotation": 0.5, "scale": [0.5, 2.0]}
    assert info["embedded_images"] == ["embedded:base", "embedded:image1"]
    assert info["unsupported"] == ["KHR_materials_sheen (material everything)"]
    assert info["attributes"]["colors"] and info["attributes"]["uvs1"]


def test_many_material_model_keeps_a_material_per_part(tmp_path):
    mesh = load_model(many_materials_gltf(tmp_path))
    assert (len(mesh.submeshes), len(mesh.materials)) == (115, 34)
    assert [s.material for s in mesh.submeshes] == [k % 34 for k in range(115)]
    for number, material in enumerate(mesh.materials):
        np.testing.assert_allclose(material.albedo_color, material_colour(number))


def test_primitive_modes_of_the_asset_generator_files(testdata):
    """Triangles, strips and fans (with and without indices, every index type) are drawn: each
    file is the same unit square facing +Z. Points and lines have no surface to shade: they
    are listed by name, and a file with nothing else has nothing to draw."""
    folder = testdata / "gltf" / "Mesh_PrimitiveMode"
    lines_and_points = {0: "POINTS", 1: "LINES", 2: "LINE_LOOP", 3: "LINE_STRIP", 7: "POINTS", 8: "LINES",
                        9: "LINE_LOOP", 10: "LINE_STRIP"}
    for number in range(16):
        mesh = load_model(folder / f"Mesh_PrimitiveMode_{number:02d}.gltf")
        if number in lines_and_points:
            assert mesh.triangle_count == 0
            assert mesh.unsupported == (f"primitive mode {lines_and_points[number]} (not drawn: tessera draws surfaces)",)
            continue
        tri = mesh.indices.reshape(-1, 3)
        p = mesh.positions.astype(np.float64)
        area = np.cross(p[tri[:, 1]] - p[tri[:, 0]], p[tri[:, 2]] - p[tri[:, 0]]) * 0.5
        assert mesh.triangle_count == 2, number
        np.testing.assert_allclose(area.sum(axis=0), [0, 0, 1], atol=1e-6)  # facing +Z, no overlap
        assert (area[:, 2] > 0).all(), number
        np.testing.assert_allclose(mesh.bounds(), [[-0.5, -0.5, 0], [0.5, 0.5, 0]])


def test_texture_transform_in_tessera_uv_space_is_the_gltf_one_conjugated_by_the_flip():
    rng = np.random.default_rng(7)
    for _ in range(20):
        transform = UvTransform(offset=tuple(rng.uniform(-1, 1, 2)), rotation=float(rng.uniform(-3, 3)),
                                scale=tuple(rng.uniform(0.2, 3, 2)))
        (a, b, c), (d, e, f) = transform.gltf_matrix()
        ours = np.array(transform.matrix())
        for u, v in rng.uniform(-2, 2, (5, 2)):
            gu, gv = u, 1.0 - v  # ours -> glTF
            tu, tv = a * gu + b * gv + c, d * gu + e * gv + f
            np.testing.assert_allclose(ours @ [u, v, 1.0], [tu, 1.0 - tv], atol=1e-12)


def test_texture_transform_rotation_turns_the_uvs_counter_clockwise_in_gltf_space():
    """(1, 0) rotated by +90 degrees lands on (0, -1) in glTF's v-down UV space: the image is
    turned clockwise as seen, the direction Khronos' TextureTransformTest marks as correct."""
    (a, b, c), (d, e, f) = UvTransform(rotation=math.pi / 2).gltf_matrix()
    np.testing.assert_allclose([a * 1 + c, d * 1 + f], [0.0, -1.0], atol=1e-12)


def test_bad_material_values_are_one_line_errors(tmp_path):
    from model_files import quad_writer

    for material, expected in (({"alphaMode": "CUTOUT"}, "alphaMode 'CUTOUT'"),
                               ({"pbrMetallicRoughness": {"baseColorFactor": [2, 0, 0, 1]}}, "baseColorFactor"),
                               ({"normalTexture": {"index": 5}}, "textures index 5 out of range"),
                               ({"emissiveFactor": "red"}, "emissiveFactor: expected 3 numbers")):
        writer = quad_writer()
        writer.doc["meshes"][0]["primitives"][0]["material"] = 0
        writer.doc["materials"] = [material]
        path = writer.write_gltf(tmp_path / "bad.gltf")
        with pytest.raises(TesseraError, match=expected) as caught:
            load_model(path)
        assert "\n" not in caught.value.one_line() and str(path) in caught.value.one_line()


# ---------------------------------------------------------------- OBJ / MTL


def test_mtl_windows_paths_case_spaces_and_every_key(tmp_path):
    mesh = load_model(obj_with_mtl(tmp_path))
    wood, lamp = mesh.materials
    assert wood.albedo.path == tmp_path / "Textures" / "wood grain.png"  # .\TEXTURES\Wood Grain.PNG on disk
    assert wood.normal.path == tmp_path / "Normal.PNG" and wood.normal_scale == 0.8  # "normal.png" -bm 0.8
    assert (wood.albedo_color, wood.specular_color, wood.shininess) == ((0.8, 0.7, 0.6), (0.5, 0.4, 0.3), 64.0)
    assert (wood.opacity, wood.alpha_mode, wood.metallic) == (0.75, "blend", 0.0)
    assert lamp.emissive_color == (0.9, 0.8, 0.1) and lamp.emissive.path == tmp_path / "glow.png"
    assert lamp.opacity == 0.75  # Tr 0.25
    # -o 0.5 0 -s 2 2: uv' = 2 uv + (0.5, 0) in the MTL's (tessera's) UV space.
    np.testing.assert_allclose(lamp.emissive.transform.matrix(), [[2, 0, 0.5], [0, 2, 0]], atol=1e-12)
    assert mesh.unsupported == ("MTL Ka (ambient colour)",)
    for material in (wood, lamp):
        for ref in material.maps().values():
            read_map(ref, mesh.images)


def test_real_obj_with_windows_paths_finds_its_five_textures(testdata):
    from tessera.assets.models.common import LoadedModel
    from tessera.assets.models.obj import _read_materials

    path = testdata / "obj" / "spider" / "spider.obj"
    mesh = load_model(path)
    assert sorted(m.name for m in mesh.materials) == ["Augentex", "BeinTex", "HLeibTex", "Skin"]  # used ones
    library = _read_materials(path, ["spider.mtl"], LoadedModel("spider", [], [], 0))
    found = {name: material.albedo for name, material in library.items()}
    assert len(found) == 5 and all(ref.stated.startswith(".\\") for ref in found.values())
    for ref in found.values():
        assert ref.path.parent == testdata / "obj" / "spider" and ref.path.is_file()
        assert read_map(ref, {}).width > 0


def test_a_texture_that_cannot_be_found_or_read_names_model_material_and_map(tmp_path):
    from tessera.assets.maps import map_error

    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(40))
    (tmp_path / "m.mtl").write_text("newmtl gone\nmap_Kd C:\\Users\\me\\gone.png\nnewmtl broken\nmap_Kd bad.png\n"
                                    "newmtl bitmap\nmap_Kd paint.bmp\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl gone\nf 1 2 3\n"
                                    "usemtl broken\nf 1 2 3\nusemtl bitmap\nf 1 2 3\n")
    mesh = load_model(tmp_path / "m.obj")
    reasons = {"gone": "no such file", "broken": "not a PNG", "bitmap": "unsupported texture format '.bmp'"}
    for material in mesh.materials:
        with pytest.raises(TesseraError) as caught:
            read_map(material.albedo, mesh.images)
        line = map_error(tmp_path / "m.obj", material.name, "albedo", material.albedo, caught.value).one_line()
        assert line.startswith(f"{tmp_path / 'm.obj'}: material '{material.name}': albedo texture '")
        assert reasons[material.name] in line


def test_concave_obj_face_is_ear_clipped(testdata):
    """A fan over this 66-corner LightWave polygon folds outside it; every triangle of the ear
    clipping faces the polygon's way and their areas add up to the polygon's exactly."""
    from tessera.assets.models.common import fan_triangles

    path = testdata / "obj" / "concave_polygon.obj"
    mesh = load_model(path)
    corners = [line.split()[1:] for line in path.read_text().splitlines() if line.startswith("f ")]
    assert len(corners) == 1 and len(corners[0]) == 66
    vertices = np.array([line.split()[1:4] for line in path.read_text().splitlines() if line.startswith("v ")], float)
    polygon = vertices[[int(c.split("/")[0]) - 1 for c in corners[0]]]
    newell = np.cross(polygon, np.roll(polygon, -1, axis=0)).sum(axis=0) * 0.5
    normal = newell / np.linalg.norm(newell)

    def signed_areas(points, triangles):
        return np.cross(points[triangles[:, 1]] - points[triangles[:, 0]],
                        points[triangles[:, 2]] - points[triangles[:, 0]]) @ normal * 0.5

    areas = signed_areas(mesh.positions.astype(np.float64), mesh.indices.reshape(-1, 3))
    assert mesh.triangle_count == 64 and (areas > 0).all()
    assert math.isclose(areas.sum(), np.linalg.norm(newell), rel_tol=1e-6)
    fan = signed_areas(polygon, fan_triangles(np.array([0]), np.array([66])).reshape(-1, 3))
    assert (fan < 0).any(), "the fan this replaces does fold over (else the test proves nothing)"


@pytest.mark.parametrize("name, corners", [
    ("L", [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]),
    ("star", [(math.cos(math.pi * k / 5) * (1.0 if k % 2 == 0 else 0.4),
               math.sin(math.pi * k / 5) * (1.0 if k % 2 == 0 else 0.4)) for k in range(10)]),
    ("comb", [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)]),
])
def test_ear_clipping_covers_concave_polygons_exactly(name, corners):
    from tessera.assets.models.triangulate import triangulate_polygons

    tilt = np.array([[1, 0, 0], [0, 0.6, -0.8], [0, 0.8, 0.6]])  # in a plane that is not an axis plane
    points = np.array([(x, y, 0.0) for x, y in corners]) @ tilt.T + [3, -1, 2]
    triangles = triangulate_polygons(points, np.array([0]), np.array([len(points)])).reshape(-1, 3)
    normal = tilt @ [0, 0, 1]
    areas = np.cross(points[triangles[:, 1]] - points[triangles[:, 0]],
                     points[triangles[:, 2]] - points[triangles[:, 0]]) @ normal * 0.5
    shoelace = 0.5 * sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(corners, corners[1:] + corners[:1]))
    assert len(triangles) == len(corners) - 2 and (areas > 1e-12).all(), name
    assert math.isclose(areas.sum(), shoelace, rel_tol=1e-9)


def test_convex_polygons_keep_their_fan():
    from tessera.assets.models.common import fan_triangles
    from tessera.assets.models.triangulate import triangulate_polygons

    hexagon = np.array([(math.cos(a), math.sin(a), 0.0) for a in np.linspace(0, 2 * math.pi, 7)[:-1]])
    points = np.vstack([hexagon, hexagon + [3, 0, 0]])
    starts, sizes = np.array([0, 6]), np.array([6, 6])
    np.testing.assert_array_equal(triangulate_polygons(points, starts, sizes), fan_triangles(starts, sizes))


# ---------------------------------------------------------------- FBX


def test_fbx_embedded_texture_becomes_an_embedded_image(tmp_path):
    mesh = load_model(fbx_with_embedded_texture(tmp_path))
    (material,) = mesh.materials
    assert material.albedo.embedded == "panel colour.png" and material.albedo.stated == "C:\\art\\panel colour.png"
    assert material.albedo_color == (1.0, 1.0, 1.0)  # a connected texture replaces DiffuseColor
    image = read_map(material.albedo, mesh.images)
    assert (image.width, image.height) == (16, 16)


@pytest.mark.parametrize("name, texture", [("fbx/embedded_ascii_box.FBX", "uv_test.png"),
                                           ("fbx/box_orphant_embedded_texture.fbx", "GridGrey.tga")])
def test_real_fbx_embedded_textures_decode(testdata, name, texture):
    mesh = load_model(testdata / name)
    assert list(mesh.images) == [texture]
    (material,) = mesh.materials
    assert material.albedo.embedded == texture
    image = read_map(material.albedo, mesh.images)
    assert image.width > 1 and image.height > 1


def test_real_fbx_lights_and_camera_are_placed(testdata):
    """spider.fbx carries Blender's default lamp and camera: where Blender puts them (metres,
    Z up there: (4.08, 1.01, 5.90) and (7.48, -6.51, 5.34)), in tessera's Y-up frame."""
    mesh = load_model(testdata / "fbx" / "spider.fbx")
    (light,), (camera,) = mesh.lights, mesh.cameras
    assert light.kind == "point" and light.name == "Lamp"
    np.testing.assert_allclose(light.position, (4.076, 5.904, -1.005), atol=2e-3)
    np.testing.assert_allclose(camera.eye, (7.481, 5.344, 6.508), atol=2e-3)
    forward = np.subtract(camera.target, camera.eye)
    assert np.dot(forward, -np.asarray(camera.eye)) > 0.9 * np.linalg.norm(camera.eye)  # it looks at the origin
    assert math.isclose(camera.fov_deg, 28.84, abs_tol=0.01)


# ---------------------------------------------------------------- the scene file's override


def test_scene_keys_override_a_model_material_key_by_key(tmp_path):
    model = SurfaceMaterial(name="crate", albedo=TextureRef(embedded="image0"), albedo_color=(0.5, 0.4, 0.3),
                            roughness=0.2)
    height = tmp_path / "h.png"
    scene_material = Material(height=height, displacement=0.05, explicit=frozenset({"height", "displacement"}))
    drawn = resolve_material(model, scene_material.overrides())
    assert drawn.albedo == model.albedo and drawn.albedo_color == (0.5, 0.4, 0.3) and drawn.roughness == 0.2
    assert drawn.height.path == height and drawn.displacement == 0.05
    assert model.height is None  # the model's material itself is left as it was
    everything = resolve_material(model, Material().overrides())  # a material built in code: every key
    assert everything.albedo is None and everything.albedo_color == (0.8, 0.8, 0.8)


# ---------------------------------------------------------------- untrusted material JSON

from hypothesis import HealthCheck, given, settings, strategies as st  # noqa: E402

_JSON = st.recursive(st.none() | st.booleans() | st.integers(-5, 70000) | st.floats(allow_nan=True) | st.text(max_size=8),
                     lambda children: st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=6), children,
                                                                                          max_size=4), max_leaves=8)
_MATERIAL_PATHS = [("pbrMetallicRoughness",), ("pbrMetallicRoughness", "baseColorTexture"),
                   ("pbrMetallicRoughness", "baseColorTexture", "extensions"),
                   ("pbrMetallicRoughness", "baseColorTexture", "extensions", "KHR_texture_transform"),
                   ("normalTexture",), ("normalTexture", "scale"), ("occlusionTexture",), ("emissiveFactor",),
                   ("extensions",), ("extensions", "KHR_materials_emissive_strength"), ("alphaMode",), ("alphaCutoff",),
                   ("doubleSided",)]


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.sampled_from(_MATERIAL_PATHS), value=_JSON, other=st.sampled_from(["samplers", "images", "textures",
                                                                                   "cameras", "extensions"]),
       other_value=_JSON)
def test_any_json_in_a_material_is_a_material_or_one_clean_line(tmp_path, where, value, other, other_value):
    import json

    path = every_map_gltf(tmp_path)
    from tessera.assets.models.gltf import _split_glb

    document_bytes, blob = _split_glb(path.read_bytes(), str(path))
    document = json.loads(document_bytes)
    target = document["materials"][0]
    for key in where[:-1]:
        target = target.setdefault(key, {}) if isinstance(target.get(key, {}), dict) else target
    target[where[-1]] = value
    if other == "extensions":
        document["extensions"] = {"KHR_lights_punctual": other_value}
        document["nodes"][0]["extensions"] = {"KHR_lights_punctual": {"light": 0}}
    else:
        document[other] = other_value if other != "samplers" else [other_value]
    from model_files import GltfWriter

    writer = GltfWriter()
    writer.blob, writer.doc = bytearray(blob), document
    mutated = writer.write_glb(tmp_path / "mutated.glb")
    try:
        mesh = load_model(mutated)
    except TesseraError as error:
        assert "\n" not in error.one_line() and error.one_line().startswith(str(mutated))
        return
    for material in mesh.materials:
        for ref in material.maps().values():
            try:
                read_map(ref, mesh.images)
            except TesseraError:
                pass
