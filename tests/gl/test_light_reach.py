"""Local lights culled by where they reach (passes/light_reach.py, gpu_scene's pieces): each draw's
program holds only the lights that may reach its geometry, and no pixel loses light for it.

The equality tests render the same scene with and without culling (lighting.draw_reach off):
the images must agree to 1/255 (a program without a light's code may fuse a multiply-add the
fuller one could not: +-1 in a few pixels, never a light missing). A hard-edged spot and a
displaced floor seen at a grazing angle make a wrongly culled piece show: a light left out
where its cone or a marched point still reaches is a full step of light, not 1/255.
"""

import numpy as np
import pytest

from scenes import write_textures
from test_lights import floor_scene
from test_renderer_analytic import pixel_of
from tessera import gpu_scene
from tessera.gl.targets import OffscreenTarget
from tessera.passes import lighting
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Camera, Material, PointLight, SceneObject, SpotLight, Transform

SIZE = (320, 180)
GRAZING = Camera(mode="fixed", position=(0.0, 0.45, 4.2), target=(0.0, 0.0, -1.0), fov_deg=60.0)


def techniques(*names, msaa=0, **changes):
    return RenderSettings(techniques=frozenset(names), msaa=msaa, **changes)


def lights():
    return ([PointLight(position=(-2.0, 0.8, 0.0), color=(1.0, 0.4, 0.2), intensity=3.0, range=1.8),
             PointLight(position=(1.8, 0.6, 1.0), color=(0.2, 1.0, 0.4), intensity=2.0, range=1.5)],
            [SpotLight(position=(0.5, 2.5, -1.0), direction=(0.3, -1.0, 0.2), color=(0.3, 0.5, 1.0), intensity=8.0,
                       range=6.0, inner_deg=18.0, outer_deg=18.0)])  # inner = outer: a hard edge


def divided_floor(material=None, **changes):
    points, spots = lights()
    scene = floor_scene(points=points, spots=spots, floor_material=material, **changes)
    scene.objects[0].primitive_args = {"size": 12.0, "divisions": 24}
    return scene


def draw_spy(monkeypatch):
    """(object name, the program's REACH defines) of every lit-pass draw."""
    seen = []
    draw = gpu_scene._PassState.draw

    def spy(self, item):
        if self.pass_.name == "main":
            obj = item.member[0] if item.member else item.batch.members[0][0]
            seen.append((obj.name, {k: v for k, v in item.shader.defines.items() if "REACH" in k}))
        return draw(self, item)

    monkeypatch.setattr(gpu_scene._PassState, "draw", spy)
    return seen


def render_both(gl, scene, settings, monkeypatch):
    """The frame with culling, then without (every draw with every light)."""
    renderer = Renderer(gl, scene, settings)
    target = OffscreenTarget(gl.ctx, SIZE, settings.msaa)
    try:
        renderer.render(target.fbo, target.size)
        culled = target.read_rgb().astype(int)
        with monkeypatch.context() as patch:
            patch.setattr(lighting, "draw_reach", lambda *args, **kwargs: None)
            renderer.render(target.fbo, target.size)
            unculled = target.read_rgb().astype(int)
        return culled, unculled
    finally:
        target.release()
        renderer.release()


def assert_same(culled, unculled):
    difference = np.abs(culled - unculled).max(axis=2)
    assert difference.max() <= 1 and (difference > 0).mean() < 1e-3, \
        f"max {difference.max()}, {(difference > 0).sum()} pixels differ"
    assert unculled.max() > 100  # the lights show


@pytest.mark.parametrize("msaa", [0, 4])
def test_culled_frame_is_the_unculled_one(gl, no_gl_errors, monkeypatch, msaa):
    seen = draw_spy(monkeypatch)
    culled, unculled = render_both(gl, divided_floor(), techniques("pointlights", "spotlights", "specular", msaa=msaa),
                                   monkeypatch)
    assert_same(culled, unculled)
    programs = {tuple(sorted(d.items())) for _, d in seen}
    assert len(programs) >= 3, programs  # the floor really was drawn in pieces with fewer lights


def test_culled_frame_is_the_unculled_one_where_the_march_goes_sideways(gl, no_gl_errors, monkeypatch, tmp_path):
    """A displaced floor marched at a grazing view: the hit a pixel shades lies up to
    depth / cos(angle) from its triangle (light_reach.marched_depth), far outside the piece's
    box grown by the depth alone."""
    maps = write_textures(tmp_path)
    floor = Material(albedo_color=(0.5, 0.5, 0.5), height=maps["height"], displacement=0.25, tiling=(6.0, 6.0))
    settings = techniques("displacement", "pointlights", "spotlights", "shadows", lod="parallax", msaa=4)
    culled, unculled = render_both(gl, divided_floor(floor, camera=GRAZING), settings, monkeypatch)
    assert_same(culled, unculled)


def far_box_scene():
    light = PointLight(position=(-2.0, 1.0, 0.0), intensity=3.0, range=1.5)
    box = SceneObject("box", primitive="box", primitive_args={"size": (0.5, 0.5, 0.5)},
                      transform=Transform(translation=(2.5, 0.25, 0.0)), material=Material(albedo_color=(0.5, 0.5, 0.5)))
    scene = floor_scene(points=[light], objects=[box])
    scene.objects[0].primitive_args = {"size": 12.0, "divisions": 12}
    return scene, light, box


def test_a_light_that_misses_a_part_is_not_in_its_program_and_moving_it_brings_it_back(gl, no_gl_errors, monkeypatch):
    seen = draw_spy(monkeypatch)
    scene, light, _ = far_box_scene()
    renderer = Renderer(gl, scene, techniques("pointlights"))
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    box_top, old_spot = pixel_of((2.5, 0.5, 0.0), SIZE), pixel_of((-2.0, 0.0, 0.0), SIZE)
    try:
        renderer.render(target.fbo, target.size)
        before = target.read_rgb().astype(int)
        assert [d for name, d in seen if name == "box"] == [{"POINT_LIGHT_REACH": 0, "POINT_SHADOW_REACH": 0}]
        assert {} in [d for name, d in seen if name == "floor"]  # the floor's pieces the light reaches hold it
        assert before[box_top].max() == 0 and before[old_spot].max() > 50
        seen.clear()
        light.position = (2.5, 1.2, 0.0)  # moved over the box: the next frame's pieces follow
        renderer.render(target.fbo, target.size)
        after = target.read_rgb().astype(int)
        assert [d for name, d in seen if name == "box"] == [{}]
        assert after[box_top].max() > 50 and after[old_spot].max() == 0
    finally:
        target.release()
        renderer.release()


def test_subroutines_keep_every_light_in_every_draw(gl, no_gl_errors, monkeypatch):
    """Under --dispatch subroutines the counts are read at run time and a light moving must
    compile nothing: no draw is culled."""
    seen = draw_spy(monkeypatch)
    scene, _, _ = far_box_scene()
    renderer = Renderer(gl, scene, techniques("pointlights", dispatch="subroutines"))
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    try:
        renderer.render(target.fbo, target.size)
    finally:
        target.release()
        renderer.release()
    assert seen and all(d == {} for _, d in seen)
