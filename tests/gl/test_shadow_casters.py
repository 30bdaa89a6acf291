"""`--shadow-casters displaced` under the parallax LOD: the shadow pass tessellates the displaced
surface (at --shadow-lod) instead of drawing the parallax shell, and lookups are not lifted.

A brick floor seen from above under a sun at 45 degrees: nothing lies above a brick's top, so no
top pixel may be shadowed (shadow acne of the surface on itself); the tessellated casters must
darken the mortar the shells leave lit (the shells are lifted onto: they never shadow the surface).
They darken more of it than the exact geometry does (benchmarks/README.md, "Shadows from
displaced geometry"): the test asks for the shadow, not for its exact extent."""

from pathlib import Path

import numpy as np
import pytest

from scenes import render, write_textures
from tessera.renderer import RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject

DISPLACEMENT = frozenset({"displacement"})
SIZE = (240, 160)


@pytest.fixture(scope="module")
def floor_scene(tmp_path_factory) -> Scene:
    textures = write_textures(Path(tmp_path_factory.mktemp("bricks")))
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2},
                        material=Material(albedo=textures["albedo"], height=textures["height"], displacement=0.08,
                                          tiling=(1.9, 1.9)))
    camera = Camera(mode="fixed", position=(0.0, 6.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=30.0)
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=0.25), sun=DirectionalLight(direction=(-1.0, -1.0, 0.0)),
                 objects=[floor])


def draw(gl, scene, techniques, **settings) -> np.ndarray:
    return render(gl, scene, RenderSettings(techniques=techniques, lod="parallax", msaa=0, **settings), size=SIZE).astype(int)


def height_classes(gl, scene) -> tuple[np.ndarray, np.ndarray]:
    """Brick tops and mortar, read off the unlit image: the albedo's red channel rises with height."""
    red = draw(gl, scene, DISPLACEMENT)[..., 0]
    low, high = red.min(), red.max()
    return red >= low + 0.97 * (high - low), red <= low + 0.1 * (high - low)


def darkened(gl, scene, **settings) -> np.ndarray:
    """Pixels the shadows darken: the lit image with shadows against the same without."""
    plain = draw(gl, scene, DISPLACEMENT | {"lighting"})
    shadowed = draw(gl, scene, DISPLACEMENT | {"lighting", "shadows"}, **settings)
    return (plain - shadowed).max(axis=2) > 8


def test_displaced_casters_never_shadow_a_brick_top(gl, no_gl_errors, floor_scene):
    tops, _ = height_classes(gl, floor_scene)
    assert tops.mean() > 0.3, "the view should show brick tops"
    dark = darkened(gl, floor_scene, shadow_casters="displaced")
    assert dark[tops].mean() == 0.0, f"{dark[tops].mean():.2%} of brick-top pixels in shadow (acne)"


def test_displaced_casters_shadow_the_mortar_that_shells_leave_lit(gl, no_gl_errors, floor_scene):
    _, mortar = height_classes(gl, floor_scene)
    assert mortar.mean() > 0.005, "the view should show mortar"
    shells = darkened(gl, floor_scene, shadow_casters="shell")
    displaced = darkened(gl, floor_scene, shadow_casters="displaced")
    assert shells[mortar].mean() == 0.0
    assert displaced[mortar].mean() > 0.3, f"only {displaced[mortar].mean():.2%} of the mortar in the bricks' shadow"

