"""Every technique combination, view, LOD policy and normals path renders with zero KHR_debug
errors, and toggling at run time (one renderer, settings changed live) matches a fresh renderer.

The seed's five techniques run in all 32 combinations; each future-work technique (specular,
point and spot lights, AO) alone, on top of all five, and all nine together: 2^9 subsets would
take minutes on llvmpipe and add nothing the per-technique cases do not cover. The scene has
shadow-casting point and spot lights so their cube and perspective shadow passes run too."""

import itertools

import numpy as np
import pytest

from scenes import courtyard, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.passes import FUTURE_TECHNIQUES, TECHNIQUES, VIEWS
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import PointLight, SpotLight

SEED_TECHNIQUES = tuple(t for t in TECHNIQUES if t not in FUTURE_TECHNIQUES)


@pytest.fixture(scope="module")
def renderer(gl, tmp_path_factory):
    from tessera.assets.bake.font import build_font_atlas, write_font  # the baked atlas: text runs too

    scene = courtyard(write_textures(tmp_path_factory.mktemp("textures")))
    font_dir = tmp_path_factory.mktemp("font")
    scene.font, scene.font_metrics = write_font(font_dir, build_font_atlas())
    scene.point_lights = [PointLight(position=(0.9, 0.9, 0.5), color=(1.0, 0.7, 0.4), intensity=2.0, range=4.0, casts_shadows=True),
                          PointLight(position=(-0.8, 1.2, 0.8), intensity=1.0, range=3.0)]
    scene.spot_lights = [SpotLight(position=(-0.4, 2.5, 1.2), direction=(0.2, -1.0, -0.4), intensity=4.0, range=8.0,
                                   inner_deg=15.0, outer_deg=25.0, casts_shadows=True)]
    for obj in scene.objects:
        obj.material.specular_color, obj.material.shininess = (0.3, 0.3, 0.3), 48.0
    instance = Renderer(gl, scene)
    yield instance
    instance.release()


def frame(gl, renderer, settings, size=(64, 36)):
    renderer.settings = settings
    target = OffscreenTarget(gl.ctx, size, settings.msaa)
    renderer.render(target.fbo, target.size, 1.0, hud={"fps": 10.0, "frame_ms": 100.0, "timing": "cpu-finish"})
    image = target.read_rgb()
    target.release()
    return image


def technique_sets():
    for r in range(len(SEED_TECHNIQUES) + 1):
        yield from (frozenset(combo) for combo in itertools.combinations(SEED_TECHNIQUES, r))
    for name in FUTURE_TECHNIQUES:
        yield frozenset({name})
        yield frozenset(SEED_TECHNIQUES) | {name}
    yield frozenset(TECHNIQUES)


def all_settings():
    for techniques in technique_sets():
        yield RenderSettings(techniques=techniques, msaa=0)
    for view in VIEWS:
        for normals in ("gs", "height"):
            yield RenderSettings(view=view, normals=normals, msaa=0)
    for lod in ("seed", "fixed:1", "fixed:64", "screen:2", "screen:40"):
        yield RenderSettings(lod=lod, shadow_lod="fixed:2", msaa=4)


def test_every_combination_renders_without_gl_errors(gl, renderer):
    before = gl.debug.errors
    for settings in all_settings():
        frame(gl, renderer, settings)
        assert gl.debug.errors == before, f"{settings}: {list(gl.debug.recent)[-3:]}"


def test_live_toggles_match_a_fresh_renderer(gl, renderer):
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows"}), msaa=0)
    frame(gl, renderer, RenderSettings(view="wireframe", msaa=0))  # something else first
    live = frame(gl, renderer, settings)
    fresh = Renderer(gl, renderer.scene, settings)
    target = OffscreenTarget(gl.ctx, (64, 36), 0)
    fresh.render(target.fbo, target.size, 1.0)
    assert np.array_equal(live, target.read_rgb())
    target.release()
    fresh.release()


def test_text_overlay_draws_only_in_its_corner(gl, renderer):
    with_text = frame(gl, renderer, RenderSettings(msaa=0), size=(320, 180)).astype(int)
    without = frame(gl, renderer, RenderSettings(techniques=frozenset(TECHNIQUES) - {"text"}, msaa=0), size=(320, 180)).astype(int)
    changed = np.abs(with_text - without).max(axis=2) > 0
    ys, xs = np.nonzero(changed)
    assert changed.sum() > 200  # the text is there
    assert ys.max() < 90 and xs.min() < 20  # and only in the top-left block of lines
