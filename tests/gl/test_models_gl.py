"""Users' models on screen: their own materials, the colour pipeline, models opened directly.

Analytic checks first (an unlit base colour texture shows its texels; per-material colours land
where their parts are; sRGB is decoded, lit linearly and encoded; KHR_texture_transform's
squares read "Correct"), then golden images per material feature, then the CLI as a user runs
it (a model as FILE, bad materials as one-line errors), then `tessera view` on a model.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from pyglm import glm
import numpy as np
import pytest
from PIL import Image

from model_files import (QUAD_FBX, ascii_fbx, every_map_gltf, fbx_with_embedded_texture, many_materials_gltf,
                         material_colour, obj_with_mtl, png_bytes, quad_writer, quadrants)
from scenes import render
from test_viewer_window import load, screenshot_paths, view, xvfb_env  # noqa: F401 - xvfb_env is a fixture
from tessera.assets.model_scene import ModelOptions, open_scene
from tessera.renderer import RenderSettings, srgb_to_linear
from tessera.scene.scene import Ambient, Camera, Material, Scene, SceneObject

UNLIT = RenderSettings(techniques=frozenset(), msaa=0)
LIGHTING = RenderSettings(techniques=frozenset({"lighting"}), msaa=0)
FRONT = Camera(mode="fixed", position=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), fov_deg=30.0)


def model_scene(path, camera=FRONT, pipeline="stored", ambient=0.25, sun=None, material=None) -> Scene:
    """One model as it is (no placement), seen by `camera`; its own materials unless `material`."""
    obj = SceneObject(path.stem, model=path, material=material or Material(explicit=frozenset()))
    return Scene(path=None, camera=camera, sun=sun, ambient=Ambient(intensity=ambient), objects=[obj],
                 color_pipeline=pipeline)


def pixel_of(world, size, camera=FRONT) -> tuple[int, int]:
    from tessera.passes.frame import CameraView

    view = CameraView.look_at(glm.vec3(*camera.position), glm.vec3(*camera.target), camera.fov_deg,
                              size[0] / size[1], camera.near, camera.far)
    clip = view.view_proj * glm.vec4(*world, 1.0)
    ndc = glm.vec3(clip) / clip.w
    return int((1 - (ndc.y * 0.5 + 0.5)) * size[1]), int((ndc.x * 0.5 + 0.5) * size[0])


def encode(linear) -> np.ndarray:
    linear = np.asarray(linear, np.float64)
    return np.where(linear <= 0.0031308, linear * 12.92, 1.055 * np.power(linear, 1 / 2.4) - 0.055) * 255.0


def textured_quad(tmp_path, image: np.ndarray, factor=(1.0, 1.0, 1.0, 1.0)) -> Path:
    """The unit quad (x, y in 0..1, facing +Z) with `image` as its base colour texture."""
    writer = quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    (tmp_path / "texture.png").write_bytes(png_bytes(image))
    writer.doc["images"] = [{"uri": "texture.png"}]
    writer.doc["textures"] = [{"source": 0}]
    writer.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "baseColorFactor": list(factor)}}]
    return writer.write_gltf(tmp_path / "quad.gltf")


# ---------------------------------------------------------------- analytic


@pytest.mark.parametrize("pipeline", ["stored", "linear"])
@pytest.mark.parametrize("techniques", [(), ("pbr",)])
def test_unlit_base_colour_texture_shows_its_texels(gl, no_gl_errors, tmp_path, pipeline, techniques):
    """With no light at all the lit pass writes the base colour: each quadrant's texel as the
    file holds it, in both pipelines (linear: decoded by the sRGB texture, encoded again by
    the sRGB target: the same byte to within one), with or without pbr (which then adds only
    the material's emission: none)."""
    image = quadrants(16)
    size = (160, 90)
    settings = UNLIT.with_changes(techniques=frozenset(techniques))
    shown = render(gl, model_scene(textured_quad(tmp_path, image), pipeline=pipeline), settings, size).astype(int)
    for (u, v), texel in (((0.25, 0.75), image[0, 0]), ((0.75, 0.75), image[0, 15]), ((0.25, 0.25), image[15, 0]),
                          ((0.75, 0.25), image[15, 15])):
        y, x = pixel_of((u, v, 0.0), size)  # glTF v runs down the image: its top row is at the quad's top
        assert np.abs(shown[y, x] - texel).max() <= 1, (pipeline, u, v, shown[y, x], texel)


def test_linear_pipeline_decodes_lights_in_linear_and_encodes(gl, no_gl_errors, tmp_path):
    """Ambient light only, I_a = 0.5, on a texel of 128 with a factor of 0.8: the thesis'
    pipeline gives 128 x 0.8 x 0.5; the linear one encode(decode(128) x 0.8 x 0.5)."""
    path = textured_quad(tmp_path, np.full((4, 4, 3), 128, np.uint8), factor=(0.8, 0.8, 0.8, 1.0))
    size = (160, 90)
    y, x = pixel_of((0.5, 0.5, 0.0), size)
    stored = render(gl, model_scene(path, ambient=0.5), LIGHTING, size)[y, x].astype(float)
    linear = render(gl, model_scene(path, ambient=0.5, pipeline="linear"), LIGHTING, size)[y, x].astype(float)
    assert np.abs(stored - 128 * 0.8 * 0.5).max() <= 1.0
    expected = encode(srgb_to_linear((128 / 255,))[0] * 0.8 * 0.5)
    assert np.abs(linear - expected).max() <= 1.0, (linear, expected)


def test_each_material_colours_its_own_parts(gl, no_gl_errors, tmp_path):
    """The 2CylinderEngine-like file: 115 parts, 34 materials of distinct base colour factors;
    unlit, every part's centre shows its material's colour."""
    path = many_materials_gltf(tmp_path)
    camera = Camera(mode="fixed", position=(11.45, -1.55, 40.0), target=(11.45, -1.55, 0.0), fov_deg=40.0, far=200.0)
    size = (320, 180)
    shown = render(gl, model_scene(path, camera=camera), UNLIT, size).astype(float)
    for part in range(115):
        row, column = divmod(part, 23)
        y, x = pixel_of((column + 0.45, -row + 0.45, 0.0), size, camera)
        expected = np.array(material_colour(part % 34)) * 255
        assert np.abs(shown[y, x] - expected).max() <= 1.0, (part, shown[y, x], expected)


def test_texture_transform_test_reads_correct(gl, no_gl_errors, testdata):
    """Khronos' TextureTransformTest, unlit from the front. Top row: the UV texture's quadrant
    the offset selects (U: green, V: blue, UV: cyan; yellow means no offset). Bottom row: each
    arrow's tip is nearest the green "Correct" marker, not the yellow (ignored) or red (wrong
    direction) one. Colours are read from the sample's own images."""
    folder = testdata / "gltf" / "TextureTransformTest"
    uv = np.asarray(Image.open(folder / "UV.png").convert("RGB"), float)
    # Each quadrant's ground colour (the median skips its tick mark and letters).
    quadrant = {name: np.median(uv[rows, columns].reshape(-1, 3), axis=0) for name, rows, columns in
                (("none", slice(0, 128), slice(0, 128)), ("U", slice(0, 128), slice(128, 256)),
                 ("V", slice(128, 256), slice(0, 128)), ("UV", slice(128, 256), slice(128, 256)))}
    camera = Camera(mode="fixed", position=(0.0, 0.0, 4.2), target=(0.0, 0.0, 0.0), fov_deg=40.0)
    size = (480, 270)
    shown = render(gl, model_scene(folder / "TextureTransformTest.gltf", camera=camera), UNLIT, size).astype(float)
    for name, x_centre in (("U", -1.1), ("V", 0.0), ("UV", 1.1)):
        top, left = pixel_of((x_centre - 0.4, 0.55 + 0.4, 0.0), size, camera)
        bottom, right = pixel_of((x_centre + 0.4, 0.55 - 0.4, 0.0), size, camera)
        ground = np.median(shown[top:bottom, left:right].reshape(-1, 3), axis=0)
        assert np.abs(ground - quadrant[name]).max() <= 3, (name, ground, quadrant[name])
        assert np.abs(ground - quadrant["none"]).max() > 60
    green, yellow, red = (np.asarray(Image.open(folder / f).convert("RGB"), float)[8, 8]
                          for f in ("Correct.png", "NotSupported.png", "Error.png"))
    for x_centre in (-1.1, 0.0, 1.1):
        top, left = pixel_of((x_centre - 0.5, -0.05, 0.0), size, camera)
        bottom, right = pixel_of((x_centre + 0.5, -1.05, 0.0), size, camera)
        square = shown[top:bottom, left:right]
        tip = _arrow_tip(square)
        markers = {name: _centre_of(square, colour) for name, colour in
                   (("correct", green), ("not supported", yellow), ("error", red))}
        markers = {name: c for name, c in markers.items() if c is not None}
        nearest = min(markers, key=lambda name: np.linalg.norm(markers[name] - tip))
        assert nearest == "correct", (x_centre, tip, markers)


def _centre_of(image: np.ndarray, colour: np.ndarray):
    mask = np.abs(image - colour).max(axis=2) < 40
    if mask.sum() < 3:
        return None
    return np.argwhere(mask).mean(axis=0)


def _arrow_tip(image: np.ndarray) -> np.ndarray:
    """The end of the black arrow its head is at: of the two ends along its main axis, the
    one its mass leans to (the head is wider than the shaft)."""
    points = np.argwhere(image.max(axis=2) < 50).astype(float)
    centre = points.mean(axis=0)
    _, _, axes = np.linalg.svd(points - centre, full_matrices=False)
    along = (points - centre) @ axes[0]
    middle = (along.min() + along.max()) * 0.5
    end = along.max() if middle < 0 else along.min()  # the centroid (0) lies on the head's side of the middle
    return centre + axes[0] * end


def test_double_sided_material_is_seen_from_behind(gl, no_gl_errors, tmp_path):
    behind = Camera(mode="fixed", position=(0.5, 0.5, -2.0), target=(0.5, 0.5, 0.0), fov_deg=30.0)
    size = (160, 90)
    images = {}
    for sided in (False, True):
        writer = quad_writer()
        writer.doc["meshes"][0]["primitives"][0]["material"] = 0
        writer.doc["materials"] = [{"doubleSided": sided, "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}]
        path = writer.write_gltf(tmp_path / f"quad{sided}.gltf")
        images[sided] = render(gl, model_scene(path, camera=behind), UNLIT, size)
    y, x = pixel_of((0.5, 0.5, 0.0), size, behind)
    assert tuple(images[True][y, x]) == (255, 0, 0)
    assert images[False][y, x][2] > images[False][y, x][0]  # culled: the sky


def test_fbx_embedded_texture_is_drawn(gl, no_gl_errors, tmp_path):
    image = quadrants(16)
    path = fbx_with_embedded_texture(tmp_path, image)
    camera = Camera(mode="fixed", position=(0.0, 0.0, 2.0), target=(0.0, 0.0, 0.0), fov_deg=30.0)
    size = (160, 90)
    shown = render(gl, model_scene(path, camera=camera), UNLIT, size).astype(int)
    # The box's front face: u along +x, v up; the image's top-left quadrant is its upper left.
    for (x0, y0), texel in (((-0.25, 0.25), image[0, 0]), ((0.25, 0.25), image[0, 15]), ((-0.25, -0.25), image[15, 0])):
        y, x = pixel_of((x0, y0, 0.005), size, camera)
        assert np.abs(shown[y, x] - texel).max() <= 1


@pytest.mark.parametrize("painted", [True, False])
def test_fbx_vertex_colours_show_as_painted_unlit(gl, no_gl_errors, tmp_path, painted):
    """An FBX quad painted (64, 128, 230)/255 on every corner, default (white) material, no
    light: the lit pass writes base colour x vertex colour. The colour is decoded from sRGB on
    load and the linear pipeline encodes it again, so the screen shows the painted bytes (to
    within one); the same quad without its colour layer shows white."""
    painted_colour = np.array([64, 128, 230]) / 255
    fields = dict(colors=[[*painted_colour, 1.0]], color_mapping="AllSame") if painted else {}
    path = tmp_path / "painted.fbx"
    path.write_text(ascii_fbx(**QUAD_FBX, **fields))
    size = (160, 90)
    shown = render(gl, model_scene(path, pipeline="linear"), UNLIT, size).astype(int)
    expected = np.round(painted_colour * 255) if painted else np.full(3, 255)
    for corner in ((0.1, 0.1, 0.0), (0.9, 0.5, 0.0), (0.5, 0.9, 0.0)):
        y, x = pixel_of(corner, size)
        assert np.abs(shown[y, x] - expected).max() <= 1, (corner, shown[y, x], expected)


@pytest.mark.parametrize("tilt, to_light", [((0.6, 0.0, 0.8), (1.0, 0.0, 1.0)), ((0.0, 0.6, 0.8), (0.0, 1.0, 1.0))])
def test_a_gltf_normal_map_turns_the_normal_as_its_tangent_frame_says(gl, no_gl_errors, tmp_path, tilt, to_light):
    """A quad facing +Z (u along +x, v up the image) whose normal map holds one tangent-space
    normal: red tilts it towards +u = +x, green towards +v = +y (glTF's convention, tessera's
    generated MikkTSpace frame). A sun from that side lights it by the tilted Lambert term."""
    from tessera.scene.scene import DirectionalLight

    writer = quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    texel = np.round((np.asarray(tilt) * 0.5 + 0.5) * 255).astype(np.uint8)
    (tmp_path / "n.png").write_bytes(png_bytes(np.tile(texel, (4, 4, 1))))
    writer.doc["images"], writer.doc["textures"] = [{"uri": "n.png"}], [{"source": 0}]
    writer.doc["materials"] = [{"normalTexture": {"index": 0},
                                "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1]}}]
    path = writer.write_gltf(tmp_path / "tilted.gltf")
    light = np.asarray(to_light) / np.linalg.norm(to_light)
    sun = DirectionalLight(direction=tuple(-light), casts_shadows=False)
    size = (160, 90)
    y, x = pixel_of((0.5, 0.5, 0.0), size)
    decoded = (texel / 255.0) * 2 - 1
    decoded[2] = np.sqrt(max(0.0, 1 - decoded[0] ** 2 - decoded[1] ** 2))  # z rebuilt, as normalmap.glsl does
    for techniques, normal in (({"lighting"}, np.array([0.0, 0.0, 1.0])), ({"lighting", "normalmap"}, decoded)):
        settings = RenderSettings(techniques=frozenset(techniques), msaa=0)
        shown = render(gl, model_scene(path, ambient=0.0, sun=sun), settings, size)[y, x].astype(float)
        expected = 255 * 0.5 * max(float(np.dot(normal / np.linalg.norm(normal), light)), 0.0)
        assert np.abs(shown - expected).max() <= 1.5, (techniques, shown, expected)


def test_a_model_sampler_does_not_leak_into_later_passes(gl, no_gl_errors, testdata):
    """BoxTextured.glb's glTF sampler was left on unit 0, where the AO composite then read its
    mip-less targets through a mipmap filter: a black frame. Alone, with AO on, it must not be."""
    scene = open_scene(testdata / "gltf" / "BoxTextured.glb", ModelOptions(ground=False))
    image = render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "ao"}), msaa=0), (160, 90))
    sky = np.asarray(image[2, 2], float)
    assert np.abs(sky - encode(srgb_to_linear(np.asarray((0.55, 0.68, 0.85))))).max() <= 2  # the sky, as stored


# ---------------------------------------------------------------- models opened directly


def test_a_model_opened_directly_is_framed_lit_and_grounded(gl, no_gl_errors, testdata):
    scene = open_scene(testdata / "gltf" / "BoxTextured.glb")
    assert scene.color_pipeline == "linear" and scene.sun is not None and scene.camera.mode == "orbit"
    assert [o.name for o in scene.objects] == ["BoxTextured", "ground"] and not scene.objects[1].casts_shadows
    size = (160, 90)
    image = render(gl, scene, RenderSettings(msaa=0), size).astype(float)
    sky = image[2, 2]
    box = np.abs(image - sky).max(axis=2) > 30
    rows, columns = np.nonzero(box[: size[1] // 2 + 25])
    # The box fills a good part of the view, centred: framed, not a dot in a corner.
    assert 0.1 < box.mean() < 0.95
    assert abs(columns.mean() - size[0] / 2) < size[0] * 0.1


def test_a_scene_file_without_camera_or_sun_frames_and_lights_its_model(gl, no_gl_errors, testdata, tmp_path):
    """Issue 13's case: one model far from the default camera, no [camera], no [sun]."""
    scene_file = tmp_path / "one.toml"
    model = (testdata / "gltf" / "BoxTextured.glb").as_posix()
    scene_file.write_text(f'format = "tessera.scene/1"\n[[object]]\nmodel = "{model}"\n'
                          '[object.transform]\ntranslation = [30, 0, -20]\nscale = 0.2\n')
    scene = open_scene(scene_file)
    assert scene.sun is not None and scene.camera.target == pytest.approx((30.0, 0.0, -20.0), abs=1e-4)
    image = render(gl, scene, RenderSettings(msaa=0), (160, 90)).astype(float)
    box = np.abs(image - image[2, 2]).max(axis=2) > 30
    assert box.mean() > 0.05 and image[box].mean() > 60  # big enough, and lit


# ---------------------------------------------------------------- goldens per material feature


def _golden_scene(testdata, tmp_path, case):
    if case == "model-box-textured":  # base colour texture from a GLB buffer view, direct view
        return open_scene(testdata / "gltf" / "BoxTextured.glb")
    if case == "model-spider-obj":  # MTL with Windows paths, five JPEGs
        return open_scene(testdata / "obj" / "spider" / "spider.obj")
    if case == "model-texture-transform":
        return open_scene(testdata / "gltf" / "TextureTransformTest" / "TextureTransformTest.gltf")
    if case == "model-clearcoat-normals":  # base colour factors and normal maps
        return open_scene(testdata / "gltf" / "ClearCoatTest" / "ClearCoatTest.gltf")
    if case == "model-many-materials":
        return open_scene(many_materials_gltf(tmp_path))
    if case == "model-fbx-embedded":
        return open_scene(testdata / "fbx" / "embedded_ascii_box.FBX")
    if case == "model-obj-mtl":  # Kd x map_Kd, Ks/Ns specular, a normal map
        return open_scene(obj_with_mtl(tmp_path))
    raise AssertionError(case)


GOLDEN_SETTINGS = RenderSettings(techniques=frozenset({"lighting", "shadows", "normalmap", "specular"}), msaa=4)


@pytest.mark.parametrize("case", ["model-box-textured", "model-spider-obj", "model-texture-transform",
                                  "model-clearcoat-normals", "model-many-materials", "model-fbx-embedded",
                                  "model-obj-mtl"])
def test_model_golden(gl, no_gl_errors, golden, testdata, tmp_path, case):
    golden(case, render(gl, _golden_scene(testdata, tmp_path, case), GOLDEN_SETTINGS, (160, 90)))


# ---------------------------------------------------------------- the CLI


def tessera(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "tessera", *args], capture_output=True, text=True, cwd=cwd,
                          timeout=180)


SMALL = ["--size", "160x90", "--msaa", "0"]


@pytest.mark.parametrize("name", ["gltf/BoxTextured.glb", "gltf/BoxTextured-external/BoxTextured.gltf",
                                  "gltf/BoxTextured-embedded/BoxTextured.gltf", "gltf/BoxTexcoords/boxTexcoords.gltf",
                                  "fbx/box.fbx", "fbx/box_orphant_embedded_texture.fbx", "obj/spider/spider.obj",
                                  "obj/concave_polygon.obj"])
def test_render_a_model_file_directly(testdata, tmp_path, name):
    out = tmp_path / "x.png"
    result = tessera("render", str(testdata / name), *SMALL, "--out", str(out))
    assert result.returncode == 0, result.stderr
    image = np.asarray(Image.open(out).convert("RGB"), float)
    assert image.std() > 10  # a model on a ground under a sky, not one flat colour


def test_the_three_box_textured_files_draw_the_logo_their_samplers_say(testdata, tmp_path):
    """One Cesium box kept three ways: a GLB buffer view, data: uris, external .bin + .png. The
    first two repeat the texture; the external one's sampler mirrors it in u (wrapS
    MIRRORED_REPEAT) and its front face's u runs over [1, 2], so seen head-on (unlit, the camera
    on the box's axis) that face is the others' mirrored left to right."""
    images = []
    for name in ("BoxTextured.glb", "BoxTextured-embedded/BoxTextured.gltf", "BoxTextured-external/BoxTextured.gltf"):
        out = tmp_path / f"{len(images)}.png"
        result = tessera("render", str(testdata / "gltf" / name), "--size", "320x180", "--msaa", "0",
                         "--techniques", "none", "--out", str(out))
        assert result.returncode == 0, result.stderr
        images.append(np.asarray(Image.open(out).convert("RGB"), float))
    glb, embedded, external = images
    assert np.abs(glb - embedded).max() <= 2
    face = np.zeros(glb.shape[:2], bool)
    face[95:135, 125:195] = True  # inside the front face at 320x180 (the box spans x 111..208)
    mirrored = glb[:, ::-1]
    assert np.abs(external - mirrored)[face].mean() < 8 < 40 < np.abs(external - glb)[face].mean()


def test_scene_flag_takes_a_model_too_and_not_both(testdata, tmp_path):
    model = str(testdata / "gltf" / "BoxTextured.glb")
    assert tessera("render", "--scene", model, *SMALL, "--out", str(tmp_path / "a.png")).returncode == 0
    both = tessera("render", model, "--scene", model, *SMALL, "--out", str(tmp_path / "b.png"))
    assert both.returncode == 2 and len(both.stderr.splitlines()) == 1 and "not both" in both.stderr


def test_a_model_with_another_extension_is_still_a_model(testdata, tmp_path):
    renamed = tmp_path / "box.toml"
    renamed.write_bytes((testdata / "gltf" / "BoxTextured.glb").read_bytes())
    result = tessera("render", str(renamed), *SMALL, "--out", str(tmp_path / "x.png"))
    assert result.returncode == 0, result.stderr


def test_points_and_lines_only_is_one_line(testdata, tmp_path):
    result = tessera("render", str(testdata / "gltf" / "Mesh_PrimitiveMode" / "Mesh_PrimitiveMode_00.gltf"), *SMALL,
                     "--out", str(tmp_path / "x.png"))
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1
    assert "no triangles to draw" in result.stderr and "POINTS" in result.stderr


def test_unsupported_features_are_listed_once(testdata, tmp_path):
    result = tessera("render", str(testdata / "gltf" / "ClearCoatTest" / "ClearCoatTest.gltf"), *SMALL,
                     "--out", str(tmp_path / "x.png"))
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("tessera: note:")]
    clearcoat = [line for line in notes if "KHR_materials_clearcoat" in line]
    assert len(clearcoat) == 1 and "not drawn" in clearcoat[0], notes


@pytest.mark.parametrize("problem", ["missing", "bad image", "unsupported format"])
def test_a_bad_material_texture_is_one_line_naming_file_and_material(tmp_path, problem):
    texture = {"missing": "nowhere.png", "bad image": "broken.png", "unsupported format": "paint.bmp"}[problem]
    (tmp_path / "broken.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 30)
    (tmp_path / "paint.bmp").write_bytes(b"BM" + b"\0" * 60)
    (tmp_path / "m.mtl").write_text(f"newmtl painted\nKd 1 1 1\nmap_Kd {texture}\n")
    (tmp_path / "m.obj").write_text("mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl painted\nf 1 2 3\n")
    out = tmp_path / "x.png"
    result = tessera("render", str(tmp_path / "m.obj"), *SMALL, "--out", str(out))
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1 and "Traceback" not in result.stderr
    assert "m.obj: material 'painted': albedo texture" in result.stderr and texture in result.stderr
    assert not out.exists()
    ignored = tessera("render", str(tmp_path / "m.obj"), *SMALL, "--out", str(out), "--ignore-missing-textures")
    assert ignored.returncode == 0 and out.exists() and "(left out)" in ignored.stderr


def test_embedded_image_named_in_a_scene_file(testdata, tmp_path):
    model = (testdata / "gltf" / "BoxTextured.glb").as_posix()
    scene = tmp_path / "s.toml"
    scene.write_text(f'format = "tessera.scene/1"\n[[object]]\nmodel = "{model}"\n[object.material]\n'
                     'albedo = "embedded:image0"\nalbedo_color = [1, 0.5, 0.5]\n')
    assert tessera("render", str(scene), *SMALL, "--out", str(tmp_path / "a.png")).returncode == 0
    scene.write_text(scene.read_text().replace("image0", "image7"))
    wrong = tessera("render", str(scene), *SMALL, "--out", str(tmp_path / "b.png"))
    assert wrong.returncode == 2 and "embedded:image7" in wrong.stderr and "embedded:image0" in wrong.stderr


def test_every_map_model_renders_and_says_what_is_not_shaded(tmp_path):
    """Every map of a glTF material is shaded (pbr): only the extension tessera does not read is
    listed. An OBJ material (Lambert/Phong values) with an emissive map says that is not shaded."""
    path = every_map_gltf(tmp_path)
    result = tessera("render", str(path), *SMALL, "--out", str(tmp_path / "x.png"))
    assert result.returncode == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if line.startswith("tessera: note:")]
    assert len(notes) == 1 and "KHR_materials_sheen" in notes[0], notes
    result = tessera("render", str(obj_with_mtl(tmp_path)), *SMALL, "--out", str(tmp_path / "y.png"))
    unshaded = [line for line in result.stderr.splitlines() if "not shaded" in line]
    assert result.returncode == 0 and len(unshaded) == 1, result.stderr
    assert "emissive" in unshaded[0] and "lamp" in unshaded[0] and "wood" not in unshaded[0]


# ---------------------------------------------------------------- the viewer


def test_view_a_model_shows_what_render_shows(xvfb_env, testdata, tmp_path):
    """`tessera view FILE` in a window (Xvfb) draws the model exactly as `tessera render FILE`."""
    model = str(testdata / "gltf" / "BoxTextured.glb")
    flags = ["--size", "320x180", "--msaa", "0"]
    shot = tmp_path / "view.png"
    result = view(xvfb_env, model, *flags, "--paused", "--no-panel", "--frames", "2", "--screenshot", str(shot))
    assert result.returncode == 0, result.stderr
    assert screenshot_paths(result.stdout)[-1] == shot.resolve()
    rendered = tmp_path / "render.png"
    assert tessera("render", model, *flags, "--out", str(rendered)).returncode == 0
    window, headless = load(shot), load(rendered)
    assert window.std() > 20  # the box on its ground, not an empty window
    assert np.abs(window - headless).mean() < 0.5 and (np.abs(window - headless).max(axis=2) > 2).mean() < 0.01
