"""The shadow cache: a static light's map is drawn once, redrawn when anything it shows
changes, and a cached frame is the very image a redrawn one is."""

from dataclasses import replace

import numpy as np
import pytest

from scenes import courtyard, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.passes import shadow
from tessera.renderer import Renderer, RenderSettings

ALL = frozenset({"displacement", "lighting", "shadows", "normalmap", "spotlights", "pointlights"})


@pytest.fixture
def scene(tmp_path):
    from tessera.scene.scene import PointLight, SpotLight

    scene = courtyard(write_textures(tmp_path))
    scene.point_lights = [PointLight(position=(1.1, 0.7, 0.5), intensity=2.5, range=3.5, casts_shadows=True)]
    scene.spot_lights = [SpotLight(position=(-1.8, 2.2, -1.5), direction=(1.6, -2.2, 2.1), intensity=14.0, range=8.0,
                                   casts_shadows=True)]
    return scene


@pytest.fixture
def depth_draws(monkeypatch):
    """How many depth renders drew the scene (sun, spot and the point light's six faces)."""
    count = {"draws": 0}
    original = shadow.draw_scene

    def counting(gpu_scene, draw):
        count["draws"] += 1
        return original(gpu_scene, draw)

    monkeypatch.setattr(shadow, "draw_scene", counting)
    return count


def frames(gl, scene, settings, times, between=None):
    renderer = Renderer(gl, scene, settings)
    target = OffscreenTarget(gl.ctx, (160, 90), settings.msaa)
    images = []
    try:
        for i, t in enumerate(times):
            if between is not None and i:
                between(renderer, i)
            renderer.render(target.fbo, target.size, t)
            images.append(target.read_rgb())
        return images
    finally:
        target.release()
        renderer.release()


@pytest.mark.parametrize("lod, casters", [("parallax", "shell"), ("parallax", "displaced"), ("screen:8", "shell")])
def test_static_lights_draw_their_maps_once_and_the_images_match_a_redraw(gl, no_gl_errors, scene, depth_draws, lod, casters,
                                                                          monkeypatch):
    settings = RenderSettings(techniques=ALL, lod=lod, shadow_casters=casters)
    cached = frames(gl, scene, settings, [0.0, 3.0, 6.0])
    assert depth_draws["draws"] == 1 + 1 + 6  # the sun, the spot, six cube faces: once
    depth_draws["draws"] = 0
    # The sun's packed copy (software renderers) is read only with the cache on; here it is made
    # from every redrawn map too, so both runs look their maps up alike.
    packed_pcf = shadow.packed_pcf
    monkeypatch.setattr(shadow, "packed_pcf",
                        lambda frame: packed_pcf(replace(frame, settings=frame.settings.with_changes(shadow_cache=True))))
    redrawn = frames(gl, scene, settings.with_changes(shadow_cache=False), [0.0, 3.0, 6.0])
    assert depth_draws["draws"] == 3 * 8
    for a, b in zip(cached, redrawn):
        assert np.array_equal(a, b)


def test_a_moved_sun_or_a_new_setting_redraws(gl, no_gl_errors, scene, depth_draws):
    def change(renderer, i):
        if i == 1:
            renderer.scene.sun = replace(renderer.scene.sun, direction=(0.6, -1.0, -0.4))
        if i == 2:
            renderer.settings = renderer.settings.with_changes(shadow_slope_bias=3.0)

    images = frames(gl, scene, RenderSettings(techniques=frozenset({"lighting", "shadows"})), [0.0, 0.0, 0.0], change)
    assert depth_draws["draws"] == 3
    assert np.abs(images[0].astype(int) - images[1].astype(int)).mean() > 1.0  # the shadow moved


def test_shadows_tessellated_as_the_camera_sees_are_redrawn_every_frame(gl, no_gl_errors, scene, depth_draws):
    settings = RenderSettings(techniques=frozenset({"displacement", "lighting", "shadows"}), lod="screen:8", shadow_lod=None)
    frames(gl, scene, settings, [0.0, 3.0])
    assert depth_draws["draws"] == 2
