"""Users' techniques (issue 14): the worked example (examples/techniques/fog), copied to a
temporary folder outside the package, loads in render, bench and report (the viewer's run is in
test_viewer_window.py), shades exactly as its formula says, reloads an edit of its GLSL and of
its Python, keeps its last good version through a broken edit, and every way a user technique
can be broken is one line naming the file and line."""

import json
import math
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from scenes import render
from test_renderer_analytic import TOP_DOWN, lambert_scene, pixel_of
from tessera.gl.targets import OffscreenTarget
from tessera.passes import registry, user
from tessera.renderer import Renderer, RenderSettings

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "techniques" / "fog"
SMALL = ["--size", "96x54", "--lod", "fixed:2", "--shadow-map-size", "256", "--msaa", "0"]


@pytest.fixture
def techniques(tmp_path):
    """A folder of the user's own, holding a copy of the example: fog/fog.py, fog/fog.glsl."""
    folder = tmp_path / "my-techniques"
    shutil.copytree(EXAMPLE, folder / "fog")
    return folder


@pytest.fixture
def fog(techniques):
    with registry.preserved():
        assert user.load([str(techniques)], entry_points=False) == ["fog"]
        yield techniques / "fog"


def tessera(*args, env=None, cwd=None, timeout=300):
    full_env = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "tessera", *args], capture_output=True, text=True, env=full_env,
                          cwd=cwd, timeout=timeout)


def one_line(result) -> str:
    assert result.returncode == 2, result.stdout + result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("tessera: "), result.stderr
    return lines[0]


# --- it shades as its formula says -------------------------------------------------------------

def test_fog_is_the_exponential_squared_mix_at_each_distance(gl, no_gl_errors, fog):
    """A grey floor seen from 10 units up, no light (the texture as authored, 0.5) under a red
    fog: each pixel is mix(fog, 0.5, exp(-(k d)^2)) at its own distance d from the eye."""
    density, size = 0.05, (160, 90)
    settings = RenderSettings(techniques=frozenset({"fog"}), msaa=0).with_changes(fog_density=density, fog_color=(1.0, 0.0, 0.0))
    image = render(gl, lambert_scene((0.0, -1.0, 0.0)), settings, size=size).astype(float) / 255.0
    eye = np.array(TOP_DOWN.position)
    for world in [(0.0, 0.0, 0.0), (2.0, 0.0, 1.0), (-3.0, 0.0, -2.0), (5.0, 0.0, 0.5)]:
        through = math.exp(-(density * np.linalg.norm(eye - np.array(world))) ** 2)
        y, x = pixel_of(world, size)
        assert image[y, x] == pytest.approx([1.0 - 0.5 * through, 0.5 * through, 0.5 * through], abs=1.5 / 255), world


def test_fog_with_ambient_occlusion_fogs_the_composite(gl, no_gl_errors, fog):
    """AO scales the ambient term in its own output hook, before the fog's: fog over the AO image is still the mix."""
    scene = lambert_scene((0.0, -1.0, 0.0))
    base = RenderSettings(techniques=frozenset({"lighting", "ao"}), msaa=0)
    fogged = base.with_changes(techniques=base.techniques | {"fog"}, fog_density=0.05, fog_color=(0.0, 0.0, 1.0))
    plain, foggy = (render(gl, scene, s).astype(float) / 255.0 for s in (base, fogged))
    y, x = pixel_of((0.0, 0.0, 0.0), (160, 90))
    through = math.exp(-(0.05 * 10.0) ** 2)
    assert foggy[y, x] == pytest.approx(plain[y, x] * through + np.array([0.0, 0.0, 1.0]) * (1.0 - through), abs=2 / 255)


# --- reloading edits -----------------------------------------------------------------------------

def frame_of(gl, renderer, size=(96, 54)):
    target = OffscreenTarget(gl.ctx, size, 0)
    try:
        renderer.render(target.fbo, target.size, 0.0)
        return target.read_rgb()
    finally:
        target.release()


def touch_later(path: Path, text: str) -> None:
    """Write `text` with a modification time the reload cannot mistake for the old one."""
    before = path.stat().st_mtime_ns
    path.write_text(text)
    os.utime(path, ns=(before + 2_000_000_000, before + 2_000_000_000))


def test_edits_of_its_glsl_and_python_reload_and_a_broken_edit_keeps_the_last_good(gl, fog, courtyard_scene):
    settings = RenderSettings(techniques=frozenset({"lighting", "fog"}), msaa=0).with_changes(fog_density=0.3)
    renderer = Renderer(gl, courtyard_scene, settings)
    try:
        first = frame_of(gl, renderer)
        glsl, module = fog / "fog.glsl", fog / "fog.py"
        good_glsl, good_module = glsl.read_text(), module.read_text()

        # The GLSL doubles the density: the image a fresh renderer draws at twice the density.
        touch_later(glsl, good_glsl.replace("u_fog_density * distance", "2.0 * u_fog_density * distance"))
        assert renderer.reload_shaders() == []
        doubled = frame_of(gl, renderer)
        touch_later(glsl, good_glsl)
        assert renderer.reload_shaders() == []
        renderer.settings = settings.with_changes(fog_density=0.6)
        assert np.abs(frame_of(gl, renderer).astype(int) - doubled.astype(int)).max() <= 1
        assert np.abs(doubled.astype(int) - first.astype(int)).mean() > 1.0
        renderer.settings = settings

        # A broken Python edit: one line naming fog.py and its line; the last good version draws.
        broken = good_module.replace("def bind(self, frame) -> dict:", "undefined_name\n\n    def bind(self, frame) -> dict:")
        touch_later(module, broken)
        [error] = renderer.reload_shaders()
        line = broken.splitlines().index("    undefined_name") + 1
        assert error.startswith(f"{module}:{line}: NameError") and "undefined_name" in error, error
        assert np.array_equal(frame_of(gl, renderer), first)

        # A broken GLSL edit: its file and line; the last good program draws.
        touch_later(glsl, good_glsl.replace("ambient *= through;", "ambient *= throught;"))
        touch_later(module, good_module)
        errors = renderer.reload_shaders()
        glsl_line = good_glsl.splitlines().index("    ambient *= through;") + 1
        assert len(errors) == 1 and errors[0].startswith(f"{glsl}:{glsl_line}:") and "throught" in errors[0], errors
        assert np.array_equal(frame_of(gl, renderer), first)

        # The fix, and a Python edit that changes what it binds: the new version draws.
        touch_later(glsl, good_glsl)
        touch_later(module, good_module.replace('"u_fog_color": tuple(frame.settings.value("fog_color"))',
                                                '"u_fog_color": (1.0, 0.0, 0.0)'))
        assert renderer.reload_shaders() == []
        red = frame_of(gl, renderer).astype(int)
        assert (red[..., 0] - first[..., 0].astype(int)).mean() > 3 and (red[..., 2] - first[..., 2].astype(int)).mean() < 0
    finally:
        renderer.release()


@pytest.fixture
def courtyard_scene(tmp_path):
    from scenes import courtyard, write_textures

    return courtyard(write_textures(tmp_path / "textures"))


def test_a_version_that_fails_in_its_first_frame_is_put_back(gl, fog, courtyard_scene):
    settings = RenderSettings(techniques=frozenset({"lighting", "fog"}), msaa=0)
    renderer = Renderer(gl, courtyard_scene, settings)
    try:
        first = frame_of(gl, renderer)
        module = fog / "fog.py"
        good = module.read_text()
        bad = good.replace("        return fog_uniforms(frame)", "        return fog_uniforms(frame) + 1")
        touch_later(module, bad)
        assert renderer.reload_shaders() == []  # it imports and compiles; its bind() fails when drawn
        from tessera.errors import TesseraError

        with pytest.raises(TesseraError) as failure:
            frame_of(gl, renderer)
        line = bad.splitlines().index("        return fog_uniforms(frame) + 1") + 1
        assert failure.value.one_line().startswith(f"{module}:{line}: TypeError")
        assert np.array_equal(frame_of(gl, renderer), first)  # the last good version is back
        assert renderer.technique_errors["fog"].startswith(f"{module}:{line}:")
    finally:
        renderer.release()


# --- render, bench and report from outside the package ----------------------------------------

def test_render_bench_and_report_load_it_from_the_folder(techniques, tmp_path, box_scene):
    plain, foggy = tmp_path / "plain.png", tmp_path / "fog.png"
    assert tessera("render", "--scene", str(box_scene), *SMALL, "--out", str(plain)).returncode == 0
    done = tessera("render", "--technique-path", str(techniques), "--scene", str(box_scene), *SMALL,
                   "--fog-density", "0.2", "--fog-color", "1,1,1", "--out", str(foggy))
    assert done.returncode == 0, done.stderr
    from PIL import Image

    lighter = np.asarray(Image.open(foggy), dtype=float) - np.asarray(Image.open(plain), dtype=float)
    assert lighter.mean() > 5 and lighter.min() >= -1  # white fog only brightens

    out = tmp_path / "r.json"
    bench = tessera("bench", "--technique-path", str(techniques), "--scene", str(box_scene), *SMALL,
                    "--configs", "lighting,lighting+fog", "--frames", "2", "--warmup", "0", "--quiet", "--out", str(out))
    assert bench.returncode == 0, bench.stderr
    assert [r["config"] for r in json.loads(out.read_text())["results"]] == ["lighting", "lighting+fog"]

    html = tmp_path / "r.html"
    report = tessera("report", "--technique-path", str(techniques), str(out), "-o", str(html), "--png", str(tmp_path / "png"))
    assert report.returncode == 0, report.stderr
    # (the report's table cells may break after a '+': <wbr>)
    assert "lighting+fog" in html.read_text().replace("<wbr>", "") and (tmp_path / "png" / "fps.png").is_file()


def test_its_flags_help_and_the_environment_variable(techniques, tmp_path):
    shown = tessera("render", "--help", env={user.ENV: str(techniques)})
    assert shown.returncode == 0 and "--fog-density K" in shown.stdout and "technique fog" in shown.stdout
    assert "fog" in shown.stdout.split("--techniques LIST", 1)[1].split("\n\n")[0].replace("\n", " ")
    assert "--fog-density" not in tessera("render", "--help").stdout  # not without the folder
    line = one_line(tessera("render", "--technique-path", str(techniques), "--fog-density", "-1", "--out", str(tmp_path / "x.png")))
    assert line == "tessera: --fog-density: -1 is outside 0..10"


@pytest.fixture
def box_scene(tmp_path):
    scene = tmp_path / "box.toml"
    scene.write_text(textwrap.dedent("""\
        format = "tessera.scene/1"

        [camera]
        mode = "fixed"
        position = [2.5, 2.0, 3.0]
        target = [0.0, 0.4, 0.0]

        [sun]
        direction = [-0.5, -1.0, -0.3]

        [[object]]
        name = "floor"
        primitive = "plane"
        args = { size = 4.0 }
        [object.material]
        albedo_color = [0.6, 0.6, 0.6]

        [[object]]
        name = "box"
        primitive = "box"
        [object.transform]
        translation = [0.0, 0.5, 0.0]
        [object.material]
        albedo_color = [0.3, 0.5, 0.8]
        """))
    return scene


# --- broken techniques: one line, file and line -------------------------------------------------

def broken_copy(techniques, file: str, old: str, new: str) -> tuple[Path, int]:
    path = techniques / "fog" / file
    text = path.read_text()
    assert old in text
    text = text.replace(old, new, 1)
    path.write_text(text)
    return path, next(i for i, line in enumerate(text.splitlines(), start=1) if new.splitlines()[0] in line)


@pytest.mark.parametrize("file, old, new, reason", [
    ("fog.py", "from tessera.passes.technique import", "import tessera_not_a_module\nfrom tessera.passes.technique import",
     "ModuleNotFoundError: No module named 'tessera_not_a_module'"),
    ("fog.py", "class Fog(Technique):", "class Fog(Technique)", "SyntaxError: expected ':'"),
    ("fog.py", '    hooks = {"output": "fog_output"}', '    hooks = {"output": "fog_outptu"}',
     "the 'output' hook names fog_outptu(), which"),
    ("fog.py", '    name = "fog"', '    name = "Fog"', "technique name 'Fog' must be lower case"),
    ("fog.glsl", "    direct = mix(u_fog_color, direct, through);", "    direct = mix(u_fog_colour, direct, through);",
     "u_fog_colour"),
])
def test_a_broken_technique_is_one_line_naming_its_file_and_line(techniques, tmp_path, box_scene, file, old, new, reason):
    path, line = broken_copy(techniques, file, old, new)
    out = tmp_path / "x.png"
    result = tessera("render", "--technique-path", str(techniques), "--scene", str(box_scene), *SMALL,
                     "--techniques", "lighting,fog", "--out", str(out))
    message = one_line(result)
    if file == "fog.py" and "name" in new:  # the declaration: the class statement's line
        line = next(i for i, l in enumerate(path.read_text().splitlines(), start=1) if l.startswith("class Fog"))
    assert message.startswith(f"tessera: {path}:{line}: "), message
    assert reason in message, message
    assert not out.exists()


def test_a_missing_folder_and_a_folder_without_a_technique(tmp_path):
    assert one_line(tessera("info", "--technique-path", str(tmp_path / "nope"))) == \
        f"tessera: {tmp_path / 'nope'}: --technique-path: no such folder"
    (tmp_path / "empty").mkdir()
    assert "no technique here" in one_line(tessera("render", "--help", "--technique-path", str(tmp_path / "empty")))


# --- installed packages: the entry-point group ---------------------------------------------------

def test_an_installed_package_registers_through_the_entry_point_group(tmp_path, box_scene):
    site = tmp_path / "site"
    package = site / "tessera_fog_example"
    shutil.copytree(EXAMPLE, package)
    (package / "__init__.py").write_text("from tessera_fog_example.fog import Fog\n")
    info = site / "tessera_fog_example-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: tessera-fog-example\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[tessera.techniques]\nfog = tessera_fog_example:Fog\n")
    out = tmp_path / "x.png"
    result = tessera("render", "--scene", str(box_scene), *SMALL, "--techniques", "lighting,fog", "--fog-density", "0.3",
                     "--out", str(out), env={"PYTHONPATH": str(site)})
    assert result.returncode == 0, result.stderr
    assert out.is_file()
