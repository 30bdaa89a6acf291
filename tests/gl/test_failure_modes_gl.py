"""Failure modes on the real driver (llvmpipe), as users meet them: subprocesses, one line on
stderr, exit 2, and no output file that claims to be complete.

- OpenGL below 4.3 (MESA_GL_VERSION_OVERRIDE=3.3) for render and bench (info: test_cli.py);
- no S3TC, for real (MESA_EXTENSION_OVERRIDE): a scene with a BC1 texture is refused by
  render and bench naming the file. RGTC and BPTC are core since GL 3.0 and 4.2, so Mesa
  cannot hide them (context creation fails); those are simulated from the capabilities in
  tests/unit/test_failure_modes.py;
- a shader that fails to compile at start: bench stops before measuring, with file:line
  (render: test_cli.py; hot reload in the viewer: test_viewer_window.py);
- KHR_debug errors during render, bench and the soak: exit 2 (bench and soak still write
  their JSON, which carries the counts);
- the disk filling up while render or bench writes: the earlier file stays, no temporary;
- references a scene file makes that only fail once GL is up (textures, models, font metrics).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tessera.gl.programs import SHADER_ROOT

BOX_SCENE = 'format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n'
NO_S3TC = {"MESA_EXTENSION_OVERRIDE": "-GL_EXT_texture_compression_s3tc"}
SMALL = ["--size", "32x18", "--lod", "fixed:2"]
BENCH_SMALL = [*SMALL, "--configs", "base", "--frames", "2", "--warmup", "0", "--quiet"]


def tessera(*args, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "tessera", *args], capture_output=True, text=True, timeout=timeout,
                          env=dict(os.environ, **(env or {})))


def through_main(argv, setup: str, timeout=300):
    """`tessera ARGV` in a subprocess after SETUP (Python) has patched something in."""
    code = textwrap.dedent(setup) + f"\nfrom tessera.cli import main\nraise SystemExit(main({argv!r}))\n"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=timeout)


def one_line(result) -> str:
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in result.stderr, result.stderr[-2000:]
    return lines[0]


def gl_errors_then_one_line(result) -> str:
    """KHR_debug errors are logged as they happen (one `tessera: ERROR: GL: ...` line each, for
    the developer), then the command ends with its one line."""
    assert result.returncode == 2, (result.returncode, result.stderr[-2000:])
    assert "Traceback" not in result.stderr, result.stderr[-2000:]
    *logged, last = result.stderr.strip().splitlines()
    assert logged and all(line.startswith("tessera: ERROR: GL: GL_INVALID_ENUM") for line in logged), logged
    return last


@pytest.fixture
def box_scene(tmp_path) -> Path:
    path = tmp_path / "box.toml"
    path.write_text(BOX_SCENE)
    return path


def leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".") or p.name.endswith(".tmp"))


# --------------------------------------------------------------------------------------------
# OpenGL below 4.3


@pytest.mark.parametrize("command", ["render", "bench"])
def test_old_gl_is_refused_by_render_and_bench(command, tmp_path, box_scene):
    out = tmp_path / ("x.png" if command == "render" else "x.json")
    extra = SMALL if command == "render" else BENCH_SMALL
    result = tessera(command, "--scene", str(box_scene), *extra, "--out", str(out),
                     env={"MESA_GL_VERSION_OVERRIDE": "3.3"})
    line = one_line(result)
    assert "needs OpenGL 4.3" in line and "offers OpenGL 3.3" in line, line
    assert not out.exists()


# --------------------------------------------------------------------------------------------
# Missing texture compression (S3TC hidden by Mesa itself)


@pytest.fixture
def bc1_scene(tmp_path) -> Path:
    from tessera.assets.dds import dds_header

    (tmp_path / "stones.dds").write_bytes(dds_header("BC1", 8, 8, 1) + bytes(32))
    scene = tmp_path / "bc1.toml"
    scene.write_text(BOX_SCENE + '[object.material]\nalbedo = "stones.dds"\n')
    return scene


def test_the_override_really_hides_s3tc():
    result = tessera("info", "--json", env=NO_S3TC)
    assert result.returncode == 0, result.stderr
    extensions = json.loads(result.stdout)["extensions"]
    assert extensions["s3tc"] is False and extensions["rgtc"] and extensions["bptc"]


@pytest.mark.parametrize("command", ["render", "bench"])
def test_a_bc1_texture_without_s3tc_is_refused_naming_the_file(command, tmp_path, bc1_scene):
    out = tmp_path / ("x.png" if command == "render" else "x.json")
    extra = SMALL if command == "render" else BENCH_SMALL
    line = one_line(tessera(command, "--scene", str(bc1_scene), *extra, "--out", str(out), env=NO_S3TC))
    assert "albedo texture 'stones.dds': BC1 needs the S3TC texture compression extension" in line and "does not offer" in line, line
    assert not out.exists()
    # The same scene renders where the extension is there: the refusal is the extension's.
    assert tessera("render", "--scene", str(bc1_scene), *SMALL, "--out", str(tmp_path / "ok.png")).returncode == 0


# --------------------------------------------------------------------------------------------
# Shader compile errors at start


def test_bench_with_a_broken_shader_stops_before_measuring_with_file_and_line(tmp_path, box_scene):
    shaders = tmp_path / "shaders"
    (shaders / "common").mkdir(parents=True)
    text = (SHADER_ROOT / "common" / "lighting.glsl").read_text().splitlines()
    line_index = next(i for i, t in enumerate(text) if "return u_ambient_k" in t)
    text[line_index] = text[line_index].replace("u_ambient_k", "u_ambient_kk")
    (shaders / "common" / "lighting.glsl").write_text("\n".join(text) + "\n")
    out = tmp_path / "r.json"
    out.write_text("earlier results")
    result = tessera("bench", "--scene", str(box_scene), *BENCH_SMALL, "--configs", "base,lighting", "--out", str(out),
                     env={"TESSERA_SHADER_DIR": os.pathsep.join([str(shaders), str(shaders / "common")])})
    line = one_line(result)
    assert f"{shaders / 'common' / 'lighting.glsl'}:{line_index + 1}:" in line and "u_ambient_kk" in line, line
    assert out.read_text() == "earlier results"


# --------------------------------------------------------------------------------------------
# KHR_debug errors fail the command (an invalid enum after every frame, on purpose)

INJECT_GL_ERROR = """
import tessera.renderer
real_render = tessera.renderer.Renderer.render
def render_with_an_error(self, *args, **kwargs):
    result = real_render(self, *args, **kwargs)
    self.glcontext.GL.glBindTexture(0x1234, 0)  # GL_INVALID_ENUM
    return result
tessera.renderer.Renderer.render = render_with_an_error
"""


def _check_renderer_attribute():
    """The injection reaches the GL module through the renderer's `glcontext` attribute."""
    import inspect

    from tessera.renderer import Renderer

    assert "self.glcontext" in inspect.getsource(Renderer.__init__)


def test_render_with_a_khr_debug_error_exits_2_and_writes_no_image(tmp_path, box_scene):
    _check_renderer_attribute()
    out = tmp_path / "x.png"
    line = gl_errors_then_one_line(through_main(["render", "--scene", str(box_scene), *SMALL, "--out", str(out)],
                                                INJECT_GL_ERROR))
    assert "KHR_debug error" in line and "GL_INVALID_ENUM" in line, line
    assert not out.exists()


@pytest.mark.parametrize("mode", ["bench", "soak"])
def test_bench_and_soak_with_khr_debug_errors_exit_2_and_record_them(mode, tmp_path, box_scene):
    _check_renderer_attribute()
    out = tmp_path / "r.json"
    extra = BENCH_SMALL if mode == "bench" else [*SMALL, "--soak", "1"]
    line = gl_errors_then_one_line(through_main(["bench", "--scene", str(box_scene), *extra, "--out", str(out)],
                                                INJECT_GL_ERROR))
    assert "KHR_debug error" in line, line
    document = json.loads(out.read_text())  # written, with the counts, so the run can be looked into
    assert document["gl_debug"]["errors"] >= 1


# --------------------------------------------------------------------------------------------
# Disk full while the results are written

DISK_FULL = """
import errno, os
def full(fd):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
os.fsync = full  # the data went into the temporary file; making it durable fails
"""


@pytest.mark.parametrize("command", ["render", "bench"])
def test_disk_full_keeps_the_earlier_result_and_no_temporary(command, tmp_path, box_scene):
    out = tmp_path / ("x.png" if command == "render" else "x.json")
    out.write_bytes(b"the complete earlier result")
    extra = SMALL if command == "render" else BENCH_SMALL
    line = one_line(through_main([command, "--scene", str(box_scene), *extra, "--out", str(out)], DISK_FULL))
    assert str(out) in line and "No space left on device" in line, line
    assert out.read_bytes() == b"the complete earlier result"
    assert leftovers(tmp_path) == []


# --------------------------------------------------------------------------------------------
# Scene references that only fail once the renderer loads them


def _scene_with(tmp_path, name: str, content: bytes, table: str) -> Path:
    (tmp_path / name).write_bytes(content)
    scene = tmp_path / "scene.toml"
    scene.write_text(BOX_SCENE + table)
    return scene


REFERENCES = {
    "truncated-texture": ("bad.dds", b"DDS " + bytes(40), '[object.material]\nalbedo = "bad.dds"\n'),
    "astc-texture": ("astc.dds", None, '[object.material]\nalbedo = "astc.dds"\n'),
    "model-index-out-of-range": ("bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
                                 '[[object]]\nmodel = "bad.obj"\n'),
    "font-metrics-not-json": ("font.json", b"{not json", '[font]\natlas = "font.png"\nmetrics = "font.json"\n'),
}


@pytest.mark.parametrize("case", sorted(REFERENCES))
def test_render_refuses_a_broken_reference_naming_it(case, tmp_path, testdata):
    name, content, table = REFERENCES[case]
    if content is None:
        content = (testdata / "dds" / "texture_compression_astc_4x4.dds").read_bytes()
    (tmp_path / "font.png").write_bytes(tiny_png())
    scene = _scene_with(tmp_path, name, content, table)
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    out = tmp_path / "x.png"
    line = one_line(tessera("render", "--scene", str(scene), *SMALL, "--out", str(out)))
    assert name in line, line
    assert not out.exists() and {p.name: p.read_bytes() for p in tmp_path.iterdir()} == before




def tiny_png() -> bytes:
    import io

    from PIL import Image

    buffer = io.BytesIO()
    Image.new("L", (128, 128)).save(buffer, format="PNG")
    return buffer.getvalue()


def font_metrics_text(x="8", advance="8.0", wrap=lambda text: text) -> bytes:
    """A metrics file for printable ASCII with one glyph's numbers given as JSON text."""
    glyphs = ", ".join(f'"{code}": {{"x": {x if code == 65 else 0}, "y": 0, "w": 8, "h": 12, "bearing_x": 0.0, '
                       f'"bearing_y": 10.0, "advance": {advance if code == 65 else "8.0"}}}' for code in range(32, 127))
    return wrap('{"format": "tessera.font/1", "atlas_size": [128, 128], "line_height": 14.0, "ascent": 10.0, '
                f'"glyphs": {{{glyphs}}}}}').encode()


FONT_DAMAGE = {
    "infinite-rect": font_metrics_text(x="1e400"),
    "absurd-advance": font_metrics_text(advance="1" + "0" * 400),
    "deep-nesting": b"[" * 100_000 + b"]" * 100_000,
}


def test_the_undamaged_font_metrics_render(tmp_path):
    (tmp_path / "font.png").write_bytes(tiny_png())
    scene = _scene_with(tmp_path, "font.json", font_metrics_text(), '[font]\natlas = "font.png"\nmetrics = "font.json"\n')
    result = tessera("render", "--scene", str(scene), *SMALL, "--out", str(tmp_path / "x.png"))
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("damage", sorted(FONT_DAMAGE))
def test_render_refuses_font_metrics_with_absurd_numbers(damage, tmp_path):
    (tmp_path / "font.png").write_bytes(tiny_png())
    scene = _scene_with(tmp_path, "font.json", FONT_DAMAGE[damage], '[font]\natlas = "font.png"\nmetrics = "font.json"\n')
    line = one_line(tessera("render", "--scene", str(scene), *SMALL, "--out", str(tmp_path / "x.png")))
    assert "font.json" in line


# --------------------------------------------------------------------------------------------
# A frame larger than the driver can hold


@pytest.mark.parametrize("command", ["render", "bench"])
def test_a_frame_the_driver_refuses_is_one_line_naming_the_size(command, tmp_path, box_scene):
    # 16384 is within llvmpipe's GL limits, but 16384x16384 with MSAA 4 is ~8 GiB, which it refuses
    # (an incomplete framebuffer, which used to be a moderngl traceback).
    out = tmp_path / ("x.png" if command == "render" else "x.json")
    args = ["--scene", str(box_scene), "--lod", "fixed:2", "--size", "16384x16384", "--msaa", "4", "--out", str(out)]
    if command == "bench":
        args += ["--configs", "base", "--frames", "2", "--warmup", "0", "--quiet"]
    result = tessera(command, *args)
    assert result.returncode == 2 and "Traceback" not in result.stderr, result.stderr[-2000:]
    *logged, last = result.stderr.strip().splitlines()
    assert all(line.startswith("tessera: WARNING: GL:") for line in logged), logged  # the driver's own log
    assert last.startswith("tessera: --size: the renderer could not make a 16384x16384 frame, MSAA 4x"), last
    assert not out.exists()
