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
