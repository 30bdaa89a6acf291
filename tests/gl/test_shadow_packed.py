"""The sun's 3x3 PCF from its packed copy (passes/shadow.py packed_pcf, shadow/pack.frag,
shadow/pcf.glsl pcf_3x3_packed): on software renderers the kernel reads two fetches of 16-bit
depths instead of four gathers. The same kernel: it must give the gathers' image but where a
depth lies within 16-bit quantization of the reference, and follow the map when it is redrawn."""

from dataclasses import replace

import numpy as np
import pytest

from scenes import courtyard, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.passes import shadow
from tessera.renderer import Renderer, RenderSettings

LSN = frozenset({"lighting", "shadows", "normalmap"})
SIZE = (320, 180)


@pytest.fixture
def scene(tmp_path):
    return courtyard(write_textures(tmp_path))


def images(gl, scene, settings, times, between=None):
    renderer = Renderer(gl, scene, settings)
    target = OffscreenTarget(gl.ctx, SIZE, settings.msaa)
    shown = []
    try:
        for i, t in enumerate(times):
            if between is not None and i:
                between(renderer)
            renderer.render(target.fbo, target.size, t)
            shown.append(target.read_rgb().astype(int))
        return shown, renderer.techniques["shadows"].sun.packed is not None
    finally:
        target.release()
        renderer.release()


@pytest.mark.parametrize("techniques, lod", [(LSN, "parallax"), (LSN | {"displacement"}, "parallax"),
                                            (LSN | {"displacement"}, "contour")])
def test_the_packed_kernel_gives_the_gathers_image(gl, no_gl_errors, scene, monkeypatch, techniques, lod):
    settings = RenderSettings(techniques=techniques, lod=lod, msaa=0)
    packed, used = images(gl, scene, settings, [0.0, 4.0])
    assert used, "llvmpipe should read the packed copy (packed_pcf)"
    monkeypatch.setattr(shadow, "packed_pcf", lambda frame: False)
    gathered, used = images(gl, scene, settings, [0.0, 4.0])
    assert not used
    for a, b in zip(packed, gathered):
        differing = int(np.count_nonzero(np.abs(a - b).max(axis=2)))
        # Only where a map depth is within 2^-16 of the reference (self-shadowing at grazing
        # light) may the rounded-up depth let light through: none here (the default scene's
        # 1280x720 orbit views: < 0.01 % of pixels). A weight on the wrong texel of the 4x4
        # block changed 15 pixels here; the ramp test (test_renderer_analytic) fails on it too.
        assert differing <= 3, f"{differing} pixels differ"


def test_the_packed_copy_follows_a_redrawn_map(gl, no_gl_errors, scene):
    """A moved sun redraws its map; the copy must be made again, or the shadows stay where they were."""
    moved = (0.6, -1.0, -0.4)

    def move(renderer):
        renderer.scene.sun = replace(renderer.scene.sun, direction=moved)

    settings = RenderSettings(techniques=LSN, msaa=0)
    (before, after), used = images(gl, scene, settings, [0.0, 0.0], move)
    assert used
    scene.sun = replace(scene.sun, direction=moved)
    (fresh,), _ = images(gl, scene, settings, [0.0])
    assert np.abs(before - after).mean() > 1.0  # the shadows moved
    assert np.array_equal(after, fresh)


def test_the_packed_copy_is_for_cached_maps_on_software_renderers_only(gl, scene):
    renderer = Renderer(gl, scene, RenderSettings(techniques=LSN, msaa=0))
    try:
        frame = renderer._frame(renderer.settings, SIZE, 0.0, None)
        assert shadow.packed_pcf(frame)
        assert not shadow.packed_pcf(replace(frame, software=False))
        assert not shadow.packed_pcf(replace(frame, settings=frame.settings.with_changes(shadow_cache=False)))
        assert not shadow.packed_pcf(replace(frame, settings=frame.settings.with_changes(pcf=False)))
        assert not shadow.packed_pcf(replace(frame, settings=frame.settings.with_changes(shadow_map_size=4096)))
    finally:
        renderer.release()
