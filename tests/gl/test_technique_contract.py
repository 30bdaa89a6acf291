"""The renderer drives techniques only through the contract (issue 14): a technique registered
here, in Python alone, is called at each step of the frame in order, is off (with the reason)
while what it requires is off or the renderer lacks a GL limit, and changes no pixel when it
does nothing."""

import numpy as np
import pytest

from scenes import courtyard, render, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.passes import registry
from tessera.passes.technique import Technique
from tessera.renderer import Renderer, RenderSettings

CALLS = []


class Probe(Technique):
    name = "probe"
    summary = "records what the renderer asks of it"
    requires = ("lighting",)

    def prepare(self, frame):
        CALLS.append("prepare")

    def render_maps(self, frame):
        CALLS.append("render_maps")

    def bind(self, frame):
        CALLS.append("bind")
        return {}

    def bind_object(self, obj, part):
        CALLS.append("bind_object")
        return {}

    def overlay(self, fbo, frame, hud):
        CALLS.append("overlay")

    def release(self):
        CALLS.append("release")


@pytest.fixture
def scene(tmp_path):
    return courtyard(write_textures(tmp_path))


@pytest.fixture
def probe():
    CALLS.clear()
    with registry.preserved():
        registry.register(Probe)
        yield Probe


def test_each_frame_step_is_asked_in_order(gl, no_gl_errors, scene, probe):
    settings = RenderSettings(techniques=frozenset({"lighting", "probe"}), msaa=0)
    image = render(gl, scene, settings)
    objects = len(scene.objects)
    assert CALLS == ["prepare", "render_maps", "bind", *["bind_object"] * objects, "overlay", "release"]
    without = render(gl, scene, settings.with_changes(techniques=frozenset({"lighting"})))
    assert np.array_equal(image, without)  # a technique that adds nothing changes nothing


def test_a_technique_is_off_while_what_it_requires_is_off(gl, scene, probe):
    renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset({"probe"}), msaa=0))
    try:
        assert renderer.off_reason("probe") == "needs lighting on"
        target = OffscreenTarget(gl.ctx, (32, 18), 0)
        renderer.render(target.fbo, target.size)
        target.release()
        assert "render_maps" not in CALLS and "prepare" not in CALLS
    finally:
        renderer.release()


def test_a_missing_gl_limit_keeps_it_off_with_the_reason(gl, scene):
    greedy = type("Greedy", (Probe,), {"name": "greedy", "requires": (), "gl_limits": {"GL_MAX_DRAW_BUFFERS": 1 << 20}})
    with registry.preserved():
        registry.register(greedy)
        renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset({"greedy"}), msaa=0))
        try:
            assert renderer.off_reason("greedy").startswith("needs GL_MAX_DRAW_BUFFERS >= 1048576")
            assert "greedy" not in renderer.on_techniques(renderer.settings)
        finally:
            renderer.release()


def test_scene_needs_say_why_a_light_technique_is_off(gl, scene):
    renderer = Renderer(gl, scene, RenderSettings(msaa=0))  # the courtyard has no point, spot lights or font
    try:
        assert renderer.off_reason("pointlights") == "the scene has no [[point_light]]"
        assert renderer.off_reason("spotlights") == "the scene has no [[spot_light]]"
        assert renderer.off_reason("text") == "the scene has no font"
        assert renderer.off_reason("shadows") is None
    finally:
        renderer.release()


DIM_GLSL = """// halves the light: an output hook
uniform float u_dim;

void dim_output(Surface s, inout vec3 direct, inout vec3 ambient) {
    direct *= u_dim;
    ambient *= u_dim;
}
"""


def dim_technique(folder, hook="dim_output"):
    class Dim(Technique):
        name = "dim"
        summary = "halves the light"
        shader_dir = folder
        lit_files = ("dim.glsl",)
        hooks = {"output": hook}

        def bind(self, frame):
            return {"u_dim": 0.5}

    return Dim


def test_an_output_hook_composes_into_the_lit_pass(gl, no_gl_errors, scene, tmp_path):
    from tessera.renderer import BACKGROUND

    (tmp_path / "dim.glsl").write_text(DIM_GLSL)
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows"}), msaa=0)
    full = render(gl, scene, settings).astype(int)
    with registry.preserved():
        registry.register(dim_technique(tmp_path))
        half = render(gl, scene, settings.with_changes(techniques=settings.techniques | {"dim"})).astype(int)
    lit = np.any(full != np.round(np.array(BACKGROUND) * 255).astype(int), axis=2)
    assert lit.mean() > 0.2  # the floor, box and column
    assert np.abs(half[lit] - full[lit] / 2.0).max() <= 1.0  # exactly half, but for 8-bit rounding
    assert np.array_equal(half[~lit], full[~lit])  # the sky is not the lit pass'


def test_an_error_in_a_hook_file_names_that_file_and_line(gl, scene, tmp_path):
    from tessera.errors import TesseraError

    (tmp_path / "dim.glsl").write_text(DIM_GLSL.replace("direct *= u_dim;", "direct *= u_dimm;"))
    with registry.preserved():
        registry.register(dim_technique(tmp_path))
        with pytest.raises(TesseraError) as error:
            render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "dim"}), msaa=0))
    assert error.value.one_line().startswith(f"{tmp_path / 'dim.glsl'}:5: ") and "u_dimm" in error.value.one_line()


def test_a_missing_hook_function_is_one_line_naming_the_file(gl, scene, tmp_path):
    from tessera.errors import TesseraError

    (tmp_path / "dim.glsl").write_text(DIM_GLSL)
    with registry.preserved():
        registry.register(dim_technique(tmp_path, hook="dim_outptu"))
        with pytest.raises(TesseraError, match=r"dim.glsl: technique 'dim': no function dim_outptu\(\) for its 'output' hook"):
            render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "dim"}), msaa=0))
