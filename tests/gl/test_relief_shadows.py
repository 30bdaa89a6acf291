"""Relief shadows (`--relief-shadows`): under the parallax LOD the sun's map holds the shells,
and every lookup is lifted onto them, so the height-mapped relief never shadows itself there; a
short ray from the march's hit towards the sun through the height map does (shaders/displacement/
parallax.glsl parallax_sun_visibility).

Physics gives the answer on a step height field: stripes of height H (the material's whole
displacement) and 0 under a sun at elevation e across them: a low stripe is in shadow from the
step on its sun side for exactly H / tan(e) (world units), nowhere else. On a smooth field whose
slopes are all less steep than the sun nothing is in shadow."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from pyglm import glm

from scenes import (RELIEF_CAMERA as CAMERA, RELIEF_STEP, RELIEF_TILE, groove_height, groove_profile, relief_floor, render,
                    step_height, wave_height)
from tessera.passes.frame import CameraView
from tessera.renderer import RenderSettings
from tessera.scene.scene import Scene

SIZE = (320, 180)
SHADOW_LENGTH = 0.3  # world units: the step's sun is at atan(RELIEF_STEP / SHADOW_LENGTH), 18.4 degrees
LIT = frozenset({"displacement", "lighting"})
SHADOWED = LIT | {"shadows"}
# auto (the default) casts the ray only where its shadow can show, on everywhere: both must keep
# the physics (the scenes' suns are low enough for every shadow here to show).
MODES = ("auto", "on")


@pytest.fixture(scope="module")
def step_scene(tmp_path_factory) -> Scene:
    return relief_floor(Path(tmp_path_factory.mktemp("step")), step_height(), math.atan2(RELIEF_STEP, SHADOW_LENGTH))


@pytest.fixture(scope="module")
def waves_scene(tmp_path_factory) -> Scene:
    """Slopes of at most 17 degrees under a sun at 35: a ray towards the sun rises faster than
    the field anywhere, so nothing is in shadow."""
    return relief_floor(Path(tmp_path_factory.mktemp("waves")), wave_height(), math.radians(35.0))


GROOVE_SUN_DEG = 20.0
GROOVE_CAMERA = replace(CAMERA, position=(0.5, 6.0, 0.01), target=(0.5, 0.0, 0.0), fov_deg=6.0)  # one groove, 16 px of shadow


@pytest.fixture(scope="module")
def groove_scene(tmp_path_factory) -> Scene:
    """V-grooves with 50-degree walls under a sun at 20 degrees across them: the sun-facing wall's
    lower part lies in the other wall's shadow (the brick wall's head joints at a low sun)."""
    return relief_floor(Path(tmp_path_factory.mktemp("grooves")), groove_height(), math.radians(GROOVE_SUN_DEG), GROOVE_CAMERA)


def exactly_shadowed(x: np.ndarray, sun_deg: float) -> np.ndarray:
    """Whether the groove field's points at world x (on the image's middle row, seen from above)
    are in its own shadow while facing the sun (facing away, Lambert already leaves them dark):
    a ray cast to the slab's top through the exact field."""
    rise = math.tan(math.radians(sun_deg))
    def field(at):  # world height
        return groove_profile(at / RELIEF_TILE) * RELIEF_STEP
    along = np.linspace(1e-4, RELIEF_STEP / rise, 800)
    shadowed = np.array([np.any(field(p + along) > field(p) + along * rise + 1e-5) for p in x])
    slope = (field(x + 1e-4) - field(x - 1e-4)) / 2e-4
    facing_sun = -slope * math.cos(math.radians(sun_deg)) + math.sin(math.radians(sun_deg)) > 0.0
    return shadowed & facing_sun


def screen_x(point: glm.vec3, camera=CAMERA) -> float:
    """Where a world point lands on the image, in pixels from the left."""
    camera = CameraView.look_at(glm.vec3(*camera.position), glm.vec3(*camera.target), camera.fov_deg,
                                SIZE[0] / SIZE[1], 0.1, 100.0)
    clip = camera.view_proj * glm.vec4(point, 1.0)
    return (clip.x / clip.w * 0.5 + 0.5) * SIZE[0]


def expected_shadow_pixels() -> tuple[float, int]:
    """The shadow's length on the image (pixels, on the low level y = 0, at the image centre) and
    the image direction the sun lies in (-1 left, +1 right)."""
    start, towards_sun = screen_x(glm.vec3(0.0)), screen_x(glm.vec3(SHADOW_LENGTH, 0.0, 0.0))
    return abs(towards_sun - start), (1 if towards_sun > start else -1)


def draw(gl, scene, techniques, **settings) -> np.ndarray:
    return render(gl, scene, RenderSettings(techniques=techniques, lod="parallax", msaa=0, **settings), size=SIZE).astype(int)


def runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) of each run of True in a row."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
    return list(zip(edges[::2], edges[1::2]))


def low_stripes(gl, scene) -> list[tuple[int, int, int]]:
    """(row, start, end) of every low stripe between two high ones on the middle rows (the
    plane's outer stripes are left out: beyond its edge the height map tiles on)."""
    red = draw(gl, scene, frozenset({"displacement"}))[..., 0]  # unlit: the albedo at the march's hit
    stripes = []
    for row in range(SIZE[1] // 2 - 20, SIZE[1] // 2 + 20, 4):
        high = red[row] > 176  # the high albedo shows as 192, the low as 160
        for start, end in runs(red[row] > 150):  # the plane (the sky's red is 140)
            for low_start, low_end in runs(~high[start:end]):
                if low_start > 0 and low_end < end - start:
                    stripes.append((row, start + low_start, start + low_end))
    return stripes


def darkened(gl, scene, **settings) -> np.ndarray:
    """Pixels the shadows darken by more than 8/255."""
    return (draw(gl, scene, LIT) - draw(gl, scene, SHADOWED, **settings)).max(axis=2) > 8


@pytest.mark.parametrize("mode", MODES)
def test_relief_shadow_of_a_step_has_the_exact_length_and_place(gl, no_gl_errors, step_scene, mode):
    stripes = low_stripes(gl, step_scene)
    assert len(stripes) >= 10, "the view should show whole low stripes"
    length, sun_side = expected_shadow_pixels()
    assert length > 15.0, "the shadow should span many pixels"
    dark = darkened(gl, step_scene, relief_shadows=mode)
    for row, start, end in stripes:
        shadowed = dark[row, start:end][::-sun_side]  # index 0: the stripe's end at the step on the sun's side
        assert end - start > length + 4, "the stripe should be wider than the shadow"
        # From the step on the sun's side, one run of shadow reaching H / tan(elevation) from it,
        # within 2 px (the step is one height texel wide; its first pixel or two take the slope's
        # normal, dark by Lambert alone, so no shadow shows there).
        pieces = runs(shadowed)
        assert len(pieces) == 1, f"row {row}: shadow in pieces {pieces} on the low stripe {start}..{end}"
        piece_start, piece_end = pieces[0]
        assert piece_start <= 2, f"row {row}: the shadow {pieces} does not start at the step on the sun's side"
        assert abs(piece_end - length) <= 2.0, f"row {row}: the shadow reaches {piece_end} px from the step, " \
                                               f"the step casts {length:.1f} px"


@pytest.mark.parametrize("mode", MODES)
def test_relief_never_shadows_a_field_the_sun_rises_above(gl, no_gl_errors, waves_scene, mode):
    """No acne: where the sun is steeper than every slope, the ray from any point stays above
    the field (the hit and the bilinear field disagree by a little on the slopes)."""
    red = draw(gl, waves_scene, frozenset({"displacement"}))[..., 0]
    plane = red > 150
    assert plane.mean() > 0.2
    dark = darkened(gl, waves_scene, relief_shadows=mode)
    assert dark[plane].mean() == 0.0, f"{dark[plane].mean():.2%} of the waves shadowed (acne)"


@pytest.mark.parametrize("mode", MODES)
def test_relief_shadows_in_v_grooves_are_where_the_exact_field_casts_them(gl, no_gl_errors, groove_scene, mode):
    row = SIZE[1] // 2
    columns = np.arange(SIZE[0]) + 0.5
    world_x = np.linspace(0.0, 1.0, 4001)
    on_image = np.array([screen_x(glm.vec3(x, 0.0, 0.0), GROOVE_CAMERA) for x in world_x])
    order = np.argsort(on_image)
    exact = exactly_shadowed(np.interp(columns, on_image[order], world_x[order]), GROOVE_SUN_DEG)
    expected = runs(exact)
    assert len(expected) == 1 and expected[0][1] - expected[0][0] >= 10, "the view should show a groove's shadow"
    got = runs(darkened(gl, groove_scene, relief_shadows=mode)[row])
    # Each groove's shadow where the exact field casts it, to a pixel at either end; nothing else.
    assert len(got) == len(expected), f"shadow runs {got}, the exact field casts {expected}"
    for (start, end), (exact_start, exact_end) in zip(got, expected):
        assert abs(start - exact_start) <= 1 and abs(end - exact_end) <= 1, f"shadow {start}..{end}, exact {exact_start}..{exact_end}"


def lookups_view(gl, scene, mode) -> np.ndarray:
    """The tesslevel view (height lookups per pixel, the march's and the relief ray's together)."""
    return draw(gl, scene, SHADOWED, view="tesslevel", relief_shadows=mode)


def test_auto_takes_no_ray_sample_where_the_sun_rises_above_the_field(gl, no_gl_errors, waves_scene):
    """The rule: a sun steeper than every slope of the field (the waves', 17 degrees, under 35)
    can cast no relief shadow, so auto's ray takes no sample there (its lookups in the tesslevel
    view are the march's alone), where on samples the whole way up to the field's top."""
    off, auto, on = (lookups_view(gl, waves_scene, mode) for mode in ("off", "auto", "on"))
    assert (np.abs(on - off).max(axis=2) > 0).mean() > 0.1, "on: the relief ray's lookups should show in the view"
    assert np.array_equal(auto, off), f"auto sampled on {(np.abs(auto - off).max(axis=2) > 0).mean():.1%} of the image"


def test_auto_casts_the_ray_where_its_shadow_shows(gl, no_gl_errors, step_scene):
    """Where the sun is low over a step, auto's ray takes the samples on's does."""
    off, auto, on = (lookups_view(gl, step_scene, mode) for mode in ("off", "auto", "on"))
    assert (np.abs(auto - off).max(axis=2) > 0).mean() > 0.1
    assert np.array_equal(auto, on)


def test_relief_shadows_off_leave_the_relief_unshadowed(gl, no_gl_errors, step_scene):
    """Off (and what the shells' map alone gives): no shadow on the plane at all."""
    assert darkened(gl, step_scene, relief_shadows="off").mean() == 0.0
