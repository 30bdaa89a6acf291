"""Screen-space ambient occlusion: it darkens the ambient light in a crease (the inside corner
of a floor and a wall) and leaves an open flat floor exactly as it was; it never touches direct
light; the `ao` view shows it; radius and intensity do what they say."""

import numpy as np
import pytest

from scenes import render
from test_renderer_analytic import pixel_of
from tessera.renderer import RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject, Transform

SIZE = (240, 135)
CAMERA = Camera(mode="fixed", position=(0.0, 2.0, 3.0), target=(0.0, 0.3, -1.0), fov_deg=60.0)
CREASE = (0.0, 0.0, -0.9)  # floor, 0.1 in front of the wall
OPEN_FLOOR = (0.0, 0.0, 1.2)  # floor, 2.2 from the wall
WALL_LOW = (0.5, 0.05, -1.0)  # wall face just above the floor (the pixel row next to the crease)


def crease_scene(sun=None, ambient=1.0):
    """A floor and a 2 m box whose front face (z = -1) stands on it: an L seen from the front."""
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 12.0}, material=Material(albedo_color=(0.6,) * 3))
    wall = SceneObject("wall", primitive="box", primitive_args={"size": (4.0, 2.0, 2.0)},
                       transform=Transform(translation=(0.0, 1.0, -2.0)), material=Material(albedo_color=(0.6,) * 3))
    return Scene(path=None, camera=CAMERA, ambient=Ambient(intensity=ambient), sun=sun, objects=[floor, wall])


def value(image, world):
    y, x = pixel_of(world, SIZE, CAMERA)
    return image[y, x].astype(float).mean()


def test_ao_darkens_a_crease_and_not_an_open_floor(gl, no_gl_errors):
    scene = crease_scene()
    plain = render(gl, scene, RenderSettings(techniques=frozenset({"lighting"}), msaa=0), size=SIZE)
    occluded = render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "ao"}), msaa=0), size=SIZE)
    ambient_only = 255 * 0.6 * 1.0
    assert abs(value(plain, OPEN_FLOOR) - ambient_only) <= 1.0  # the scene is what the test thinks
    assert abs(value(occluded, OPEN_FLOOR) - value(plain, OPEN_FLOOR)) <= 1.0
    for world in (CREASE, WALL_LOW):
        assert value(occluded, world) < 0.85 * value(plain, world), world
    # The open floor is untouched everywhere in its region, not only at one pixel.
    y0, x0 = pixel_of((-1.5, 0.0, 1.6), SIZE, CAMERA)
    y1, x1 = pixel_of((1.5, 0.0, 0.6), SIZE, CAMERA)
    region = np.s_[min(y0, y1):max(y0, y1), min(x0, x1):max(x0, x1)]
    assert np.abs(occluded[region].astype(int) - plain[region].astype(int)).max() <= 1


def test_ao_scales_only_the_ambient_term(gl, no_gl_errors):
    """With the ambient light off, AO has nothing to darken: direct sunlight is left alone."""
    scene = crease_scene(sun=DirectionalLight(direction=(0.3, -1.0, 0.4)), ambient=0.0)
    plain = render(gl, scene, RenderSettings(techniques=frozenset({"lighting"}), msaa=0), size=SIZE)
    with_ao = render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "ao"}), msaa=0), size=SIZE)
    assert np.abs(plain.astype(int) - with_ao.astype(int)).max() <= 1


def test_ao_view_shows_the_occlusion(gl, no_gl_errors):
    view = render(gl, crease_scene(), RenderSettings(techniques=frozenset({"lighting"}), view="ao", msaa=0), size=SIZE)
    assert value(view, OPEN_FLOOR) >= 254  # unoccluded: white
    assert value(view, CREASE) < 0.85 * 255


@pytest.mark.parametrize("setting", ["radius", "intensity"])
def test_ao_controls(gl, no_gl_errors, setting):
    scene = crease_scene()
    base = RenderSettings(techniques=frozenset({"lighting"}), view="ao", msaa=0)
    small, large = ((base.with_changes(ao_radius=0.15), base.with_changes(ao_radius=0.6)) if setting == "radius"
                    else (base.with_changes(ao_intensity=0.3), base.with_changes(ao_intensity=1.5)))
    weak, strong = render(gl, scene, small, size=SIZE), render(gl, scene, large, size=SIZE)
    # Darker at the crease; and a larger radius reaches further from the wall.
    assert value(strong, CREASE) < value(weak, CREASE) - 10
    if setting == "radius":
        reach = (0.0, 0.0, -0.7)  # 0.3 from the wall: beyond what radius 0.15 (plus the blur) reaches
        assert value(weak, reach) >= 254 and value(strong, reach) < 250
    nothing = render(gl, scene, base.with_changes(ao_intensity=0.0), size=SIZE)
    assert nothing.min() >= 254


def test_ao_settings_are_checked():
    from tessera.errors import TesseraError

    with pytest.raises(TesseraError, match="--ao-radius"):
        RenderSettings(ao_radius=0.0)
    with pytest.raises(TesseraError, match="--ao-intensity"):
        RenderSettings(ao_intensity=-1.0)


def convex_scene():
    """Two convex solids and nothing else: a smooth column 1.3 m in front of a wall whose top edge
    stands against the sky. Nothing here occludes anything within the AO radius (0.5): the `ao`
    view must be white everywhere -- along the column's silhouettes, against the wall and the
    sky, and along the wall's top edge (issue 13: regularly spaced dark dots there)."""
    camera = Camera(mode="fixed", position=(0.4, 1.2, 3.0), target=(0.0, 1.5, -2.0), fov_deg=60.0)
    wall = SceneObject("wall", primitive="box", primitive_args={"size": (8.0, 2.0, 0.4)},
                       transform=Transform(translation=(0.0, 1.0, -2.0)), material=Material(albedo_color=(0.6,) * 3))
    column = SceneObject("column", primitive="column", primitive_args={"radius": 0.22, "height": 1.6, "flute_depth": 0.0},
                         transform=Transform(translation=(0.0, 0.0, -0.5)), material=Material(albedo_color=(0.6,) * 3))
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=1.0), sun=None, objects=[wall, column])


@pytest.mark.parametrize("msaa", [4, 0])
def test_ao_view_is_white_where_nothing_occludes(gl, no_gl_errors, msaa):
    size = (320, 180)
    scene = convex_scene()
    view = render(gl, scene, RenderSettings(techniques=frozenset({"lighting", "ao"}), view="ao", msaa=msaa), size=size)
    lit = render(gl, scene, RenderSettings(techniques=frozenset({"lighting"}), msaa=msaa), size=size)
    surface = np.abs(lit.astype(int) - np.asarray([140, 173, 217])).max(axis=2) > 8  # not the sky
    assert 0.3 < surface.mean() < 0.9  # the wall and the column fill much of the view, and the sky shows
    darkest = view[..., 0].astype(int)
    where = np.unravel_index(np.argmin(darkest), darkest.shape)
    assert darkest.min() >= 250, f"AO {darkest.min()}/255 at pixel (row, column) {where}: a surface occluded by nothing"
