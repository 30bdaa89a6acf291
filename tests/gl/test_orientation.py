"""A surface turned to the sun is brighter with `lighting` than with ambient light only: every
built-in primitive and every mesh of the baked default scene, rendered, object by object.

Each object is drawn alone, seen from four sides and from above, with the sun shining along
the camera's own line of sight ("a headlight"): then every surface the camera sees faces the
sun, and nothing it sees is in shadow (the light sees what the camera sees). Shadows darken to
zero here, so a pixel that is not brighter than ambient-only is a surface that is wrongly
facing or wrongly in shadow. An inside-out mesh fails both ways: culling shows the inside of
its far side, which its own near side shadows. The mask of where the object is drawn is
every pixel the ambient-only image does not leave as sky. Geometry alone is checked without
GL in tests/unit/test_mesh_orientation.py.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from pyglm import glm

from tessera.gl.targets import OffscreenTarget
from tessera.passes.frame import CameraView
from tessera.renderer import BACKGROUND, Renderer, RenderSettings
from tessera.scene.primitives import PRIMITIVES
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject

SIZE = (160, 120)
FOV_DEG = 30.0  # narrow: the view rays stay within 15 deg of the sun's direction
VIEWS = [(azimuth, 30.0) for azimuth in (45.0, 135.0, 225.0, 315.0)] + [(0.0, 80.0)]  # degrees
MIN_PIXELS = 300  # a column seen from above is a small disc, but enough to judge
BRIGHTER_BY = 3  # levels of 255 in the mean of R, G, B: well above llvmpipe's +-1 rounding
# Pixels allowed not to be brighter: grazing silhouette pixels, where the view ray is up to
# 15 deg off the sun and N.L can be ~0 or the map's texel edge shadows a sliver.
ALLOWED_DARK_SHARE = 0.03
TECHNIQUE_SETS = {
    "lighting+shadows": frozenset({"lighting", "shadows"}),
    # as the default render draws surfaces: parallax displacement and normal maps on top
    "displacement+normalmap": frozenset({"lighting", "shadows", "displacement", "normalmap"}),
}


def subjects() -> list[tuple[str, SceneObject | None]]:
    """Every primitive with its defaults, then each distinct mesh of the baked scene (None:
    filled in from the bake, which the fixture below makes once per session)."""
    grey = Material(albedo_color=(0.7, 0.7, 0.7))
    listed = [(f"primitive-{name}", SceneObject(name, primitive=name, material=grey)) for name in PRIMITIVES]
    return listed + [(f"baked-{name}", None) for name in ("floor", "wall_long.fbx", "wall_short.fbx", "column.fbx")]


@pytest.fixture(scope="module")
def baked_objects():
    from tessera.assets.bake import default_scene_path
    from tessera.scene.loader import load_scene

    scene = load_scene(default_scene_path(bake_if_missing=True))
    found = {}
    for obj in scene.objects:
        found.setdefault(obj.model.name if obj.model is not None else obj.name, obj)
    return found


def test_the_subjects_cover_every_mesh_of_the_baked_scene(baked_objects):
    assert {f"baked-{name}" for name in baked_objects} <= {label for label, _ in subjects()}


def headlight_views(renderer: Renderer):
    """(view name, camera) around the object's bounds, near enough to fill most of the image."""
    low, high = renderer.gpu_scene.bounds()
    centre = (low + high) * 0.5
    radius = glm.length(high - low) * 0.5
    distance = radius / math.sin(math.radians(FOV_DEG) * 0.5) * 1.05
    for azimuth, elevation in VIEWS:
        a, e = math.radians(azimuth), math.radians(elevation)
        towards_eye = glm.vec3(math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a))
        eye = centre + towards_eye * distance
        yield f"azimuth {azimuth:g} elevation {elevation:g}", CameraView.look_at(
            eye, centre, FOV_DEG, SIZE[0] / SIZE[1], distance * 0.05, distance * 3.0)


def render_rgb(renderer: Renderer, target: OffscreenTarget, camera: CameraView) -> np.ndarray:
    renderer.render(target.fbo, target.size, 0.0, camera=camera)
    return target.read_rgb().astype(np.int32)


@pytest.mark.parametrize("techniques", TECHNIQUE_SETS, ids=str)
@pytest.mark.parametrize("label,obj", subjects(), ids=[label for label, _ in subjects()])
def test_a_surface_facing_the_sun_is_brighter_with_lighting(gl, no_gl_errors, baked_objects, label, obj, techniques):
    if obj is None:
        obj = baked_objects[label.removeprefix("baked-")]
    sun = DirectionalLight(direction=(0.0, -1.0, 0.0), intensity=1.0)
    scene = Scene(path=None, camera=Camera(mode="fixed"), ambient=Ambient(intensity=0.3), sun=sun,
                  objects=[replace(obj, transform=replace(obj.transform))])
    settings = RenderSettings(techniques=TECHNIQUE_SETS[techniques], msaa=0, shadow_darkening=0.0)
    renderer = Renderer(gl, scene, settings)
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    sky = np.round(np.array(BACKGROUND) * 255)
    failures = []
    try:
        for view, camera in headlight_views(renderer):
            sun.direction = tuple(glm.normalize(camera.target - camera.eye))  # the light travels as the camera looks
            sun.intensity = 0.0
            ambient_only = render_rgb(renderer, target, camera)
            sun.intensity = 1.0
            lit = render_rgb(renderer, target, camera)
            mask = np.abs(ambient_only - sky).max(axis=2) > 8
            if mask.sum() < MIN_PIXELS:
                failures.append(f"{view}: the object covers only {mask.sum()} pixels")
                continue
            gain = (lit - ambient_only).mean(axis=2)[mask]
            dark = float(np.mean(gain < BRIGHTER_BY))
            if dark > ALLOWED_DARK_SHARE:
                failures.append(f"{view}: {dark:.0%} of its {mask.sum()} pixels are not brighter lit than "
                                f"ambient-only (median gain {np.median(gain):.1f})")
    finally:
        target.release()
        renderer.release()
    assert not failures, f"{label} with {techniques}: " + "; ".join(failures)
