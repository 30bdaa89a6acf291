"""The CLI as a user runs it: subprocesses, exit codes, one-line errors, real files out."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from tessera.gl.programs import SHADER_ROOT


def tessera(*args, env=None, timeout=300):
    full_env = dict(os.environ, **(env or {}))
    return subprocess.run([sys.executable, "-m", "tessera", *args], capture_output=True, text=True, timeout=timeout, env=full_env)


def test_info_json_reports_gl_43_and_the_renderer():
    result = tessera("info", "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    assert info["version_code"] >= 430 and info["renderer"]
    assert info["max_tess_gen_level"] >= 64 and info["extensions"]["khr_debug"]
    assert info["software"] is ("llvmpipe" in info["renderer"])


def test_old_gl_is_refused_in_one_line():
    result = tessera("info", env={"MESA_GL_VERSION_OVERRIDE": "3.3"})
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "OpenGL 4.3" in lines[0] and "3.3" in lines[0]
    assert result.stdout == ""


def test_render_writes_a_real_image_of_the_default_scene(tmp_path):
    out = tmp_path / "x.png"
    result = tessera("render", "--size", "640x360", "--out", str(out))
    assert result.returncode == 0, result.stderr
    assert str(out) in result.stdout and "llvmpipe" in result.stdout
    pixels = np.asarray(Image.open(out).convert("RGB"))
    assert pixels.shape == (360, 640, 3)
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 1000  # not a single colour, a scene


def test_broken_included_shader_is_reported_with_its_file_and_line(tmp_path):
    shaders = tmp_path / "shaders"
    (shaders / "common").mkdir(parents=True)
    text = (SHADER_ROOT / "common" / "lighting.glsl").read_text().splitlines()
    line = next(i for i, t in enumerate(text) if "return u_ambient_k" in t)
    text[line] = text[line].replace("u_ambient_k", "u_ambient_kk")
    (shaders / "common" / "lighting.glsl").write_text("\n".join(text) + "\n")
    result = tessera("render", "--size", "64x36", "--out", str(tmp_path / "y.png"),
                     env={"TESSERA_SHADER_DIR": str(shaders)})
    assert result.returncode == 2
    [message] = result.stderr.strip().splitlines()
    assert f"{shaders / 'common' / 'lighting.glsl'}:{line + 1}:" in message and "u_ambient_kk" in message
    assert not (tmp_path / "y.png").exists()


def test_demo_without_display_renders_headless_and_says_where(tmp_path):
    result = tessera("demo", "--size", "160x90", "--out", str(tmp_path / "demo.png"), env={"DISPLAY": "", "WAYLAND_DISPLAY": ""})
    assert result.returncode == 0, result.stderr
    assert str((tmp_path / "demo.png").resolve()) in result.stdout
    assert Image.open(tmp_path / "demo.png").size == (160, 90)


def test_bad_flags_are_one_line_errors(tmp_path):
    for args in (["--lod", "nonsense"], ["--lod", "parallax:0"], ["--lod", "parallax:x"], ["--techniques", "bloom"],
                 ["--out", str(tmp_path / "missing" / "x.png")],
                 ["--scene", str(tmp_path / "nope.toml")], ["--out", str(tmp_path / "x.jpg")]):
        result = tessera("render", "--size", "32x18", *args)
        assert result.returncode == 2, args
        assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr, args


def test_existing_output_survives_a_failed_render(tmp_path):
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    result = tessera("render", "--size", "32x18", "--lod", "fixed:0", "--out", str(out))
    assert result.returncode == 2
    assert out.read_bytes() == b"precious"


def test_demo_headless_with_a_display_gives_the_flag_as_its_reason(tmp_path):
    scene = tmp_path / "box.toml"
    scene.write_text('format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n')
    out = tmp_path / "demo.png"
    result = tessera("demo", "--headless", "--scene", str(scene), "--size", "32x18", "--out", str(out),
                     env={"DISPLAY": ":99"})  # a display is named: the reason to go headless is the flag
    assert result.returncode == 0, result.stderr
    first = result.stdout.splitlines()[0]
    assert first == "--headless: rendering one frame headless instead of opening the viewer", first
    assert out.is_file()
