"""GL hygiene: KHR_debug output is on in every context tessera makes, errors and warnings are
counted where the commands can assert on them, and the bench JSON carries the counts.

About a *debug context*: glcontext's EGL backend (what moderngl uses headless) builds its
context from a fixed attribute list (version and core profile, no EGL_CONTEXT_OPENGL_DEBUG)
and takes no option to change it, so `create_headless(debug=True)` cannot ask for one. Mesa
does not need one: with GL_DEBUG_OUTPUT enabled it reports every API error through the
callback (tested below with an intentional error). The viewer's GLFW window does request a
debug context (GLFW_OPENGL_DEBUG_CONTEXT), which drivers such as NVIDIA's need.
"""

from __future__ import annotations

import json
import logging
import subprocess
import sys
import textwrap

import pytest

from tessera.gl.debug import DebugLog

GL_CONTEXT_FLAGS = 0x821E
GL_CONTEXT_FLAG_DEBUG_BIT = 0x2
GL_DEBUG_OUTPUT = 0x92E0
GL_DEBUG_OUTPUT_SYNCHRONOUS = 0x8242
GL_DEBUG_SOURCE_APPLICATION = 0x824A
GL_DEBUG_SOURCE_SHADER_COMPILER = 0x8248
GL_DEBUG_TYPE_ERROR = 0x824C
GL_DEBUG_TYPE_OTHER = 0x8251
GL_DEBUG_TYPE_PERFORMANCE = 0x8250
SEVERITY = {"high": 0x9146, "medium": 0x9147, "low": 0x9148, "notification": 0x826B}


def insert_message(gl, severity: str, text: bytes, type_=GL_DEBUG_TYPE_OTHER) -> None:
    gl.GL.glDebugMessageInsert(GL_DEBUG_SOURCE_APPLICATION, type_, 1, SEVERITY[severity], -1, text)


def test_debug_output_is_enabled_and_synchronous(gl):
    assert gl.caps.extensions["khr_debug"]
    assert gl.GL.glIsEnabled(GL_DEBUG_OUTPUT) and gl.GL.glIsEnabled(GL_DEBUG_OUTPUT_SYNCHRONOUS)


def test_the_headless_context_is_not_a_debug_context_yet_errors_arrive(gl, caplog):
    """Pins the documented limitation (see the module docstring) and that it does not matter on Mesa."""
    flags = int(gl.GL.glGetIntegerv(GL_CONTEXT_FLAGS))
    assert not flags & GL_CONTEXT_FLAG_DEBUG_BIT, "glcontext now makes debug contexts: update the docs"
    before = gl.debug.counts()
    with caplog.at_level(logging.ERROR, logger="tessera.gl"):
        gl.GL.glBindTexture(0x1234, 0)  # GL_INVALID_ENUM, on purpose
    gl.ctx.error  # noqa: B018 - clear glGetError's flag so later moderngl calls do not raise
    assert gl.debug.counts() == {"errors": before["errors"] + 1, "warnings": before["warnings"]}
    assert gl.debug.recent[-1][0] == "error" and "GL_INVALID_ENUM" in gl.debug.recent[-1][1]
    assert any("GL: GL_INVALID_ENUM" in r.getMessage() for r in caplog.records)


@pytest.mark.parametrize("severity, counted_as_warning", [("high", True), ("medium", True), ("low", False),
                                                          ("notification", False)])
def test_warnings_are_high_and_medium_severity_messages(gl, no_gl_errors, severity, counted_as_warning):
    before = gl.debug.counts()
    insert_message(gl, severity, f"tessera hygiene test ({severity})".encode())
    after = gl.debug.counts()
    assert after["errors"] == before["errors"]
    assert after["warnings"] == before["warnings"] + int(counted_as_warning)


def test_shader_compiler_messages_are_left_to_the_program_library():
    """The library reports them with the real file:line; the driver's copy is not a GL error."""
    log = DebugLog()
    log.record(GL_DEBUG_TYPE_ERROR, SEVERITY["high"], "0:12(3): error: syntax error", GL_DEBUG_SOURCE_SHADER_COMPILER)
    assert log.counts() == {"errors": 0, "warnings": 0}
    log.record(GL_DEBUG_TYPE_ERROR, SEVERITY["high"], "GL_INVALID_OPERATION in glDrawArrays", 0x8246)
    log.record(GL_DEBUG_TYPE_PERFORMANCE, SEVERITY["medium"], "slow path", 0x8246)
    assert log.counts() == {"errors": 1, "warnings": 1}
    log.reset()
    assert log.counts() == {"errors": 0, "warnings": 0} and not log.recent


def test_debug_false_installs_no_callback():
    """A fresh process: the session context must stay current for the other tests."""
    code = textwrap.dedent("""
        from tessera.gl.context import create_headless
        context = create_headless(debug=False)
        context.GL.glBindTexture(0x1234, 0)
        print(context.debug.counts()["errors"], bool(context.GL.glIsEnabled(0x92E0)))
        context.release()
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["0", "False"]


# --------------------------------------------------------------------------------------------
# The commands record warnings (and only errors fail them)

INSERT_WARNING_EACH_FRAME = """
import tessera.renderer
real_render = tessera.renderer.Renderer.render
def render_and_warn(self, *args, **kwargs):
    result = real_render(self, *args, **kwargs)
    self.glcontext.GL.glDebugMessageInsert(0x824A, 0x8251, 7, 0x9146, -1, b"tessera test warning")
    return result
tessera.renderer.Renderer.render = render_and_warn
"""


def through_main(argv, setup: str):
    code = textwrap.dedent(setup) + f"\nfrom tessera.cli import main\nraise SystemExit(main({argv!r}))\n"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)


@pytest.fixture
def box_scene(tmp_path):
    path = tmp_path / "box.toml"
    path.write_text('format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n')
    return path


def test_bench_json_records_warnings_and_still_succeeds(tmp_path, box_scene):
    out = tmp_path / "r.json"
    done = through_main(["bench", "--scene", str(box_scene), "--size", "32x18", "--lod", "fixed:2", "--configs",
                         "base,lighting", "--frames", "2", "--warmup", "0", "--quiet", "--out", str(out)],
                        INSERT_WARNING_EACH_FRAME)
    assert done.returncode == 0, done.stderr[-2000:]
    document = json.loads(out.read_text())
    assert document["gl_debug"]["errors"] == 0 and document["gl_debug"]["warnings"] >= 4  # >= 2 frames x 2 configs
    for result in document["results"]:
        assert result["gl_debug"]["errors"] == 0 and result["gl_debug"]["warnings"] >= 2
    assert "GL: tessera test warning" in done.stderr  # logged as it happened


def test_render_logs_warnings_and_still_writes_the_image(tmp_path, box_scene):
    out = tmp_path / "x.png"
    done = through_main(["render", "--scene", str(box_scene), "--size", "32x18", "--out", str(out)],
                        INSERT_WARNING_EACH_FRAME)
    assert done.returncode == 0, done.stderr[-2000:]
    assert out.is_file() and "GL: tessera test warning" in done.stderr


def test_the_soak_reports_zero_errors_on_the_default_path(tmp_path, box_scene):
    """The real render path, every technique cycle: zero KHR_debug errors (and the JSON says so)."""
    out = tmp_path / "soak.json"
    done = subprocess.run([sys.executable, "-m", "tessera", "bench", "--scene", str(box_scene), "--size", "48x27",
                           "--lod", "fixed:2", "--soak", "1", "--out", str(out)], capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    soak = json.loads(out.read_text())
    assert set(soak["gl_debug"]) == {"errors", "warnings"} and soak["gl_debug"]["errors"] == 0
    assert "GL: " not in done.stderr


def test_a_gl_error_between_frames_is_counted_and_does_not_crash_the_next_frame(gl, tmp_path):
    """moderngl raises a pending glGetError flag from the next call it checks; the renderer
    reads the flag after each frame, so the error is reported once and drawing goes on."""
    from scenes import courtyard, render as render_once, write_textures

    from tessera.gl.targets import OffscreenTarget
    from tessera.renderer import Renderer, RenderSettings

    renderer = Renderer(gl, courtyard(write_textures(tmp_path)), RenderSettings(msaa=0, lod="fixed:2"))
    target = OffscreenTarget(gl.ctx, (64, 36), 0)
    try:
        renderer.render(target.fbo, target.size, 0.0)
        before = gl.debug.errors
        gl.GL.glBindTexture(0x1234, 0)  # GL_INVALID_ENUM, flag left pending
        renderer.render(target.fbo, target.size, 0.5)  # must not raise
        renderer.render(target.fbo, target.size, 1.0)
        assert gl.debug.errors == before + 1
        assert gl.ctx.error == "GL_NO_ERROR"
    finally:
        target.release()
        renderer.release()
