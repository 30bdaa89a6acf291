"""Scene files: what a valid file becomes, and that every mistake is named precisely."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from tessera.errors import TesseraError
from tessera.paths import cache_dir
from tessera.scene.loader import FORMAT, load_scene, parse_scene_text, scene_to_toml
from tessera.scene.scene import Camera, Material, Scene, SceneObject

HEADER = f'format = "{FORMAT}"\n'
BOX = '[[object]]\nprimitive = "box"\n'


@pytest.fixture
def folder(tmp_path: Path) -> Path:
    for name in ("a.dds", "h.png", "n.tga", "m.fbx", "font.png", "font.json"):
        (tmp_path / name).write_bytes(b"x")
    return tmp_path


def parse(folder: Path, text: str) -> Scene:
    return parse_scene_text(text, folder / "scene.toml")


def error_of(folder: Path, text: str) -> str:
    with pytest.raises(TesseraError) as caught:
        parse(folder, text)
    return caught.value.one_line()


FULL = HEADER + '''
[camera]
mode = "orbit"
target = [0, 1, 0]
radius = 6
height = 2.5
period_s = 30
fov_deg = 50
near = 0.2
far = 80

[ambient]
color = [0.5, 0.6, 0.7]
intensity = 0.4

[sun]
direction = [0, -1, 0]
color = [1, 0.9, 0.8]
intensity = 2
casts_shadows = false

[[point_light]]
position = [1, 2, 3]
range = 4

[[spot_light]]
position = [0, 4, 0]
direction = [0, -1, 0.1]
inner_deg = 10
outer_deg = 25

[shadows]
map_size = 1024
darkening = 0.5
depth_bias = 0.001
slope_bias = 2
pcf = false

[font]
atlas = "font.png"
metrics = "font.json"

[[object]]
name = "ground"
primitive = "plane"
args = { size = 10, divisions = 8 }
casts_shadows = false
[object.material]
albedo = "a.dds"
height = "h.png"
normal = "n.tga"
displacement = 0.05
tiling = 4
albedo_color = [0.2, 0.3, 0.4]
ambient_k = 0.5
diffuse_k = 0.9
specular_color = [0.1, 0.1, 0.1]
shininess = 16

[[object]]
model = "m.fbx"
[object.transform]
translation = [1, 0, -2]
rotation_deg = [0, 90, 0]
scale = 2
'''


def test_every_key_of_a_full_scene_arrives_in_the_dataclasses(folder):
    scene = parse(folder, FULL)
    assert scene.path == folder / "scene.toml"
    assert scene.camera == Camera("orbit", (0, 1, 0), 6, 2.5, 30, Camera().position, 50, 0.2, 80)
    assert (scene.ambient.color, scene.ambient.intensity) == ((0.5, 0.6, 0.7), 0.4)
    assert scene.sun.direction == (0, -1, 0) and scene.sun.intensity == 2 and not scene.sun.casts_shadows
    assert scene.point_lights[0].position == (1, 2, 3) and scene.point_lights[0].range == 4
    assert scene.spot_lights[0].inner_deg == 10 and scene.spot_lights[0].outer_deg == 25
    assert (scene.shadows.map_size, scene.shadows.darkening, scene.shadows.pcf) == (1024, 0.5, False)
    assert scene.font == folder / "font.png" and scene.font_metrics == folder / "font.json"
    ground, model = scene.objects
    assert ground.name == "ground" and ground.primitive == "plane" and not ground.casts_shadows
    assert ground.primitive_args == {"size": 10.0, "divisions": 8}
    assert ground.material == Material(folder / "a.dds", folder / "h.png", folder / "n.tga", (0.2, 0.3, 0.4), 0.5, 0.9,
                                       0.05, (4.0, 4.0), (0.1, 0.1, 0.1), 16)
    assert model.model == folder / "m.fbx" and model.name == "m[1]"
    assert model.transform.scale == (2.0, 2.0, 2.0) and model.transform.rotation_deg == (0, 90, 0)


def test_defaults_fill_what_a_minimal_scene_leaves_out(folder):
    scene = parse(folder, HEADER + BOX)
    assert scene.camera == Camera() and scene.sun is None and scene.font is None
    assert scene.objects == [SceneObject("box[0]", primitive="box")]


def test_paths_are_relative_to_the_scene_file_not_the_working_directory(folder, monkeypatch, tmp_path_factory):
    (folder / "tex").mkdir()
    (folder / "tex" / "b.dds").write_bytes(b"x")
    scene_file = folder / "scene.toml"
    scene_file.write_text(HEADER + BOX + '[object.material]\nalbedo = "tex/b.dds"\n')
    monkeypatch.chdir(tmp_path_factory.mktemp("elsewhere"))
    assert load_scene(scene_file).objects[0].material.albedo == folder / "tex" / "b.dds"


def test_fixed_camera(folder):
    scene = parse(folder, HEADER + '[camera]\nmode = "fixed"\nposition = [3, 2, 1]\ntarget = [0, 0, 0]\n' + BOX)
    assert scene.camera.mode == "fixed" and scene.camera.at(5.0)[0].x == 3


def test_writer_output_reads_back_equal(folder):
    scene = parse(folder, FULL)
    assert parse(folder, scene_to_toml(scene, folder)) == scene


@pytest.mark.parametrize("text, expected", [
    (HEADER + BOX + '[object.material]\nheight = "h.dds"\n', "scene.toml: object[0].material.height: no such file 'h.dds'"),
    (HEADER + BOX + BOX + BOX + '[object.material]\nheight = "h.dds"\n',
     "scene.toml: object[2].material.height: no such file 'h.dds'"),
    (HEADER + BOX + '[object.material]\nalbedo_colour = [1, 1, 1]\n',
     "object[0].material.albedo_colour: unknown key; did you mean 'albedo_color'?"),
    (HEADER + '[camera]\nfov = 40\n' + BOX, "camera.fov: unknown key; did you mean 'fov_deg'?"),
    (HEADER + '[[objects]]\nprimitive = "box"\n', "objects: unknown key; did you mean 'object'?"),
    (HEADER + '[[object]]\nprimitive = "plan"\n', "not 'plan'; did you mean 'plane'?"),
    (HEADER + BOX + 'args = { sise = 2 }\n', "object[0].args.sise: unknown key; did you mean 'size'?"),
    (HEADER + '[camera]\nradius = "far"\n' + BOX, "camera.radius: must be a number, not a string ('far')"),
    (HEADER + '[camera]\nradius = -1\n' + BOX, "camera.radius: must be > 0, not -1"),
    (HEADER + '[camera]\nradius = nan\n' + BOX, "camera.radius: must be a finite number"),
    (HEADER + '[camera]\nnear = 5\nfar = 2\n' + BOX, "camera.far: must be greater than near (5)"),
    (HEADER + '[camera]\nmode = "fixed"\n' + BOX, 'camera.position: required when mode = "fixed"'),
    (HEADER + '[camera]\nmode = "fixed"\nposition = [1,1,1]\nradius = 3\n' + BOX, "camera.radius: is not used when mode = 'fixed'"),
    (HEADER + '[camera]\ntarget = [1, 2]\n' + BOX, "camera.target: must be 3 numbers"),
    (HEADER + '[camera]\ntarget = [1, true, 2]\n' + BOX, "camera.target[1]: must be a number, not a boolean"),
    (HEADER + '[sun]\ndirection = [0, 0, 0]\n' + BOX, "sun.direction: must not be the zero vector"),
    (HEADER + '[sun]\ncasts_shadows = 1\n' + BOX, "sun.casts_shadows: must be true or false, not an integer (1)"),
    (HEADER + '[[spot_light]]\ninner_deg = 40\nouter_deg = 30\n' + BOX, "spot_light[0].inner_deg: must not exceed outer_deg"),
    (HEADER + '[point_light]\nrange = 3\n' + BOX, "point_light: must be an array of tables: write [[point_light]]"),
    (HEADER + '[shadows]\nmap_size = 1000\n' + BOX, "shadows.map_size: must be a power of two"),
    (HEADER + '[shadows]\ndarkening = 1.5\n' + BOX, "shadows.darkening: must be <= 1, not 1.5"),
    (HEADER + BOX + '[object.transform]\nscale = [1, 0, 1]\n', "object[0].transform.scale[1]: must not be 0"),
    (HEADER + BOX + '[object.material]\nalbedo_color = [2, 0, 0]\n', "object[0].material.albedo_color[0]: must be <= 1"),
    (HEADER + BOX + '[object.material]\nalbedo = "a.bmp"\n', "object[0].material.albedo: 'a.bmp' has an unsupported extension"),
    (HEADER + BOX + '[object.material]\nalbedo = "."\n', "object[0].material.albedo: '.' has an unsupported extension"),
    (HEADER + '[[object]]\nmodel = "m.fbx"\nprimitive = "box"\n', "object[0]: needs exactly one of model"),
    (HEADER + '[[object]]\nname = "x"\n', "object[0]: needs exactly one of model"),
    (HEADER + '[[object]]\nmodel = "m.fbx"\nargs = { size = 1 }\n', "object[0].args: only for primitive objects"),
    (HEADER + '[[object]]\nprimitive = "plane"\nargs = { divisions = 100000 }\n', "object[0].args.divisions: must be in 1..1024"),
    (HEADER + '[[object]]\nprimitive = "column"\nargs = { radius = 0.1, flute_depth = 0.2 }\n',
     "object[0].args.flute_depth: must be less than the radius"),
    (HEADER + '[font]\natlas = "font.png"\n' + BOX, "font.metrics: required in [font]"),
    (HEADER, "no [[object]] tables"),
    (BOX, 'format: missing; the first line of a scene file is format = "tessera.scene/1"'),
    ('format = "tessera.scene/2"\n' + BOX, "format: version '2' is not supported"),
    ('format = "gltf"\n' + BOX, "format: must be 'tessera.scene/1', not 'gltf'"),
    (HEADER + '[camera\nradius = 3\n', "scene.toml: TOML syntax error:"),
    (HEADER + 'camera = 3\n' + BOX, "camera: must be a table, not an integer (3)"),
])
def test_errors_name_the_file_the_key_and_the_problem(folder, text, expected):
    message = error_of(folder, text)
    assert str(folder / "scene.toml") in message
    assert expected.removeprefix("scene.toml: ") in message
    assert "\n" not in message


def test_toml_syntax_errors_give_the_line(folder):
    message = error_of(folder, HEADER + BOX + "radius = = 3\n")
    assert "line 4" in message


def test_a_referenced_folder_is_not_a_file(folder):
    (folder / "dir.dds").mkdir()
    assert "'dir.dds' is a folder, not a file" in error_of(folder, HEADER + BOX + '[object.material]\nalbedo = "dir.dds"\n')


def test_file_checks_can_be_left_out_for_pure_parsing(folder):
    text = HEADER + BOX + '[object.material]\nalbedo = "missing.dds"\n'
    scene = parse_scene_text(text, folder / "scene.toml", check_files=False)
    assert scene.objects[0].material.albedo == folder / "missing.dds"


def test_load_scene_file_problems(tmp_path):
    with pytest.raises(TesseraError, match="no such file"):
        load_scene(tmp_path / "nope.toml")
    with pytest.raises(TesseraError, match="is a folder"):
        load_scene(tmp_path)
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(HEADER.encode() + b"# caf\xe9\n" + BOX.encode())
    with pytest.raises(TesseraError, match=r"not UTF-8 text \(bad byte at offset"):
        load_scene(bad)


def test_deeply_nested_toml_is_an_error_not_a_crash(folder):
    assert "TOML syntax error" in error_of(folder, "a = " + "[" * 5000 + "]" * 5000)


def test_cache_dir_follows_the_environment(monkeypatch, tmp_path):
    monkeypatch.setenv("TESSERA_CACHE", str(tmp_path / "c"))
    assert cache_dir() == tmp_path / "c"
    monkeypatch.delenv("TESSERA_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert cache_dir() == tmp_path / "xdg" / "tessera"
    monkeypatch.delenv("XDG_CACHE_HOME")
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert cache_dir() == tmp_path / "home" / ".cache" / "tessera"


def test_orbit_camera_eye_height_and_radius_are_what_the_file_says(folder):
    scene = parse(folder, HEADER + '[camera]\ntarget = [1, 0.5, 2]\nradius = 5\nheight = 3\nperiod_s = 8\n' + BOX)
    for t in (0.0, 1.0, 3.3):
        eye, target = scene.camera.at(t)
        assert math.isclose(eye.y, 3.0, abs_tol=1e-5)
        assert math.isclose(math.hypot(eye.x - target.x, eye.z - target.z), 5.0, rel_tol=1e-5)


def test_every_key_the_loader_accepts_is_documented():
    from tessera.scene import loader

    doc = (Path(__file__).resolve().parents[2] / "docs" / "scene-format.md").read_text()
    keys = set(loader.TOP_LEVEL_KEYS + loader.CAMERA_KEYS + loader.OBJECT_KEYS + loader.TRANSFORM_KEYS
               + loader.MATERIAL_KEYS + loader.AMBIENT_KEYS + loader.SUN_KEYS + loader.POINT_LIGHT_KEYS
               + loader.SPOT_LIGHT_KEYS + loader.SHADOW_KEYS + loader.FONT_KEYS)
    for primitive in ("plane", "box", "sphere", "column"):
        keys |= set(loader.primitive_parameters(primitive))
    missing = sorted(k for k in keys if f"`{k}`" not in doc)
    assert not missing, f"docs/scene-format.md does not document {missing}"
