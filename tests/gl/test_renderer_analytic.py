"""Values the renderer must hit exactly (within rounding), computed by hand, not by golden images."""

import math

from pyglm import glm
import numpy as np
import pytest

from scenes import render, write_textures
from tessera.renderer import RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject, Transform

TOP_DOWN = Camera(mode="fixed", position=(0.0, 10.0, 0.0), target=(0.0, 0.0, 0.0), fov_deg=40.0)


def lambert_scene(direction, albedo=0.5, ambient=0.2, extra_objects=()):
    return Scene(path=None, camera=TOP_DOWN, ambient=Ambient(intensity=ambient), sun=DirectionalLight(direction=direction),
                 objects=[SceneObject("floor", primitive="plane", primitive_args={"size": 40.0},
                                      material=Material(albedo_color=(albedo,) * 3)), *extra_objects])


def screen_of(world, size, camera=TOP_DOWN):
    """(row, column) of a world point in the image, in pixels from the top-left corner (floats)."""
    from tessera.passes.frame import CameraView

    view = CameraView.look_at(glm.vec3(*camera.position), glm.vec3(*camera.target), camera.fov_deg,
                              size[0] / size[1], camera.near, camera.far)
    clip = view.view_proj * glm.vec4(*world, 1.0)
    ndc = glm.vec3(clip) / clip.w
    return (1 - (ndc.y * 0.5 + 0.5)) * size[1], (ndc.x * 0.5 + 0.5) * size[0]


def pixel_of(world, size, camera=TOP_DOWN):
    row, column = screen_of(world, size, camera)
    return int(row), int(column)


@pytest.mark.parametrize("angle_deg", [0.0, 30.0, 60.0, 85.0])
def test_lit_flat_plane_has_the_exact_lambert_value(gl, no_gl_errors, angle_deg):
    a = math.radians(angle_deg)
    direction = (math.sin(a), -math.cos(a), 0.0)
    image = render(gl, lambert_scene(direction), RenderSettings(techniques=frozenset({"lighting"}), msaa=0))
    expected = 255 * 0.5 * (0.2 + math.cos(a))  # k_a I_a + k_d I_l max(N.L, 0), times the albedo
    assert np.abs(image[20:70, 40:120].astype(float) - expected).max() <= 1.0


def test_light_from_below_leaves_only_ambient(gl, no_gl_errors):
    image = render(gl, lambert_scene((0.0, 1.0, 0.0)), RenderSettings(techniques=frozenset({"lighting"}), msaa=0))
    assert np.abs(image[20:70, 40:120].astype(float) - 255 * 0.5 * 0.2).max() <= 1.0


def test_occluder_shadow_falls_where_the_light_says(gl, no_gl_errors):
    # A unit box floating at y in [1, 2] above the origin; the sun travels +x and down at 45 deg,
    # so its shadow on the floor covers x in [0.5, 2.5], z in [-0.5, 0.5].
    box = SceneObject("box", primitive="box", transform=Transform(translation=(0.0, 1.5, 0.0)),
                      material=Material(albedo_color=(0.9, 0.2, 0.2)))
    scene = lambert_scene((1.0, -1.0, 0.0), extra_objects=[box])
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows"}), msaa=0, pcf=False)
    size = (320, 180)
    image = render(gl, scene, settings, size=size).astype(float)
    lit = 255 * 0.5 * (0.2 + math.sqrt(0.5))
    shadowed = 255 * 0.5 * (0.2 + math.sqrt(0.5) * 0.25)  # diffuse darkened by the seed's factor
    for world in [(1.5, 0.0, 0.0), (2.3, 0.0, 0.3), (1.0, 0.0, -0.35)]:
        y, x = pixel_of(world, size)
        assert abs(image[y, x].mean() - shadowed) <= 2.0, f"{world} should be in shadow"
    for world in [(2.8, 0.0, 0.0), (1.5, 0.0, 0.8), (1.5, 0.0, -0.8), (-1.5, 0.0, 0.0)]:
        y, x = pixel_of(world, size)
        assert abs(image[y, x].mean() - lit) <= 2.0, f"{world} should be lit"


def floor_line(size, camera, through, axis):
    """Floor coordinate (along world `axis`, 0 = x, 2 = z) of each pixel centre on the image line
    through the floor point `through` that runs along that axis -- linear for a camera looking
    straight down -- with that line's pixel indices: (coordinates, rows, columns)."""
    def point(value):
        world = list(through)
        world[axis] = value
        return screen_of(world, size, camera)

    (r0, c0), (r1, c1) = point(through[axis] - 0.5), point(through[axis] + 0.5)
    along_columns = abs(c1 - c0) > abs(r1 - r0)
    n = size[0] if along_columns else size[1]
    index = np.arange(n)
    start, end = (c0, c1) if along_columns else (r0, r1)
    coords = through[axis] - 0.5 + (index + 0.5 - start) / (end - start)
    fixed = np.full(n, int(r0 if along_columns else c0))
    rows, columns = (fixed, index) if along_columns else (index, fixed)
    order = np.argsort(coords)
    return coords[order], rows[order], columns[order], abs(1 / (end - start))


def assert_shadow_ramp(coords, visible, edge_at, texel, width_texels, pixel, lit_side):
    """The lit fraction across a shadow edge at `edge_at` (to half a texel: the map's step lies on
    a texel boundary) is a linear ramp `width_texels` wide (0: a step), lit on `lit_side` (+1/-1),
    exactly lit and exactly shadowed beyond it (no acne, no light leaking)."""
    near = np.abs(coords - edge_at) < 4 * texel
    rising = visible[near] if lit_side > 0 else visible[near][::-1]
    assert np.all(np.diff(rising) > -0.03), f"the ramp goes one way: {np.round(visible[near], 2)}"
    edge = np.interp(0.5, rising, coords[near] if lit_side > 0 else coords[near][::-1])
    assert abs(edge - edge_at) <= 0.5 * texel + pixel, f"the edge at {edge:.3f}, not {edge_at} (to half a texel)"
    expected = np.clip(lit_side * (coords - edge) / max(width_texels * texel, 1e-9) + 0.5, 0.0, 1.0)
    assert np.abs(visible - expected)[near].max() <= 0.06, \
        f"not a {width_texels:g}-texel linear ramp: {np.round(visible[near], 2)}"
    far_side = lambda sign: (sign * (coords - edge_at) > 2 * texel) & (sign * (coords - edge_at) < 6 * texel)
    assert np.abs(visible[far_side(-lit_side)]).max() <= 0.03, "shadowed beyond the penumbra"
    assert np.abs(visible[far_side(lit_side)] - 1.0).max() <= 0.03, "lit beyond the penumbra"


@pytest.mark.parametrize("pcf, width_texels", [(True, 3.0), (False, 0.0)])
def test_shadow_edges_are_linear_ramps_as_wide_as_the_pcf_kernel(gl, no_gl_errors, pcf, width_texels):
    # The floating box's shadow as above (x in [0.5, 2.5], z in [-0.5, 0.5]), seen from just
    # above. The floor casts nothing, so the map covers the box's bounding sphere (radius
    # sqrt(3)/2) with 32 texels: a texel is 2r/32 across the light -- along z on the floor, and
    # 2r/32 * sqrt(2) along x (the sun is 45 deg off). Both edges checked are parallel to a row
    # or a column of texels (x = 2.5 from the box's top edge, z = 0.5 from its side), so the map
    # holds a step on a texel boundary there. 3x3 PCF (a 3-texel box over the compare results)
    # makes the lit fraction a linear ramp exactly 3 texels wide across each, on either map
    # axis; with PCF off the map is read nearest, one compare: a hard step.
    box = SceneObject("box", primitive="box", transform=Transform(translation=(0.0, 1.5, 0.0)))
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 40.0}, casts_shadows=False,
                        material=Material(albedo_color=(0.5,) * 3))
    camera = Camera(mode="fixed", position=(2.0, 3.0, 0.0), target=(2.0, 0.0, 0.0), fov_deg=40.0)
    scene = Scene(path=None, camera=camera, ambient=Ambient(intensity=0.2),
                  sun=DirectionalLight(direction=(1.0, -1.0, 0.0)), objects=[floor, box])
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows"}), msaa=0, pcf=pcf, shadow_map_size=32)
    size = (320, 180)
    image = render(gl, scene, settings, size=size).astype(float).mean(axis=2)
    lit = 255 * 0.5 * (0.2 + math.sqrt(0.5))
    shadowed = 255 * 0.5 * (0.2 + math.sqrt(0.5) * 0.25)
    across_light = 2 * (math.sqrt(3) / 2) / 32
    for through, axis, texel, lit_side in [((2.5, 0.0, 0.0), 0, across_light * math.sqrt(2), 1),
                                           ((1.5, 0.0, 0.5), 2, across_light, 1)]:
        coords, rows, columns, pixel = floor_line(size, camera, through, axis)
        visible = (image[rows, columns] - shadowed) / (lit - shadowed)
        assert_shadow_ramp(coords, visible, through[axis], texel, width_texels, pixel, lit_side)


def test_displacement_moves_the_silhouette_by_the_projected_height(gl, no_gl_errors, tmp_path):
    white = write_textures(tmp_path)["white"]  # height 1.0 everywhere
    camera = Camera(mode="fixed", position=(0.0, 1.0, 6.0), target=(0.0, 0.0, 0.0), fov_deg=40.0)
    size = (160, 120)

    def top_row(displacement):
        plane = SceneObject("plane", primitive="plane", primitive_args={"size": 2.0, "divisions": 2},
                            material=Material(height=white, displacement=displacement, albedo_color=(0, 0, 0)))
        scene = Scene(path=None, camera=camera, sun=None, objects=[plane])
        image = render(gl, scene, RenderSettings(techniques=frozenset({"displacement"}), lod="fixed:2", msaa=0), size=size)
        column = image[:, size[0] // 2].sum(axis=1)
        return int(np.argmax(column < 30))  # first black row from the top: the far edge

    flat, raised = top_row(0.0), top_row(0.5)
    expected_flat = pixel_of((0.0, 0.0, -1.0), size, camera)[0]
    expected_raised = pixel_of((0.0, 0.5, -1.0), size, camera)[0]
    assert abs(flat - expected_flat) <= 1
    assert abs(raised - expected_raised) <= 1
    assert expected_flat - expected_raised >= 8  # the test can tell displacement from none


def ramp_textures(folder, slope_per_unit, size=64):
    """A height ramp rising along +v (up in the image) and the normal map of the same surface
    (OpenGL style: green = +v), so normal mapping and displacement describe one slope."""
    from PIL import Image

    rows = np.linspace(1.0, 0.0, size)[:, None] * np.ones((1, size))  # row 0 = top = highest
    Image.fromarray((rows * 65535).round().astype(np.uint16)).save(folder / "ramp-height.png")
    n = np.array([0.0, -slope_per_unit, 1.0]) / math.hypot(1.0, slope_per_unit)
    rgb = np.broadcast_to(np.round((n * 0.5 + 0.5) * 255), (size, size, 3)).astype(np.uint8)
    Image.fromarray(rgb).save(folder / "ramp-normal.png")
    return folder / "ramp-height.png", folder / "ramp-normal.png"


@pytest.mark.parametrize("path", ["normalmap", "displacement-gs", "displacement-height"])
def test_normal_map_and_displacement_agree_on_a_ramp(gl, no_gl_errors, tmp_path, path):
    # A 4 m plane whose height rises 2 m towards -z (+v): slope 0.5, normal (0, 1, 0.5)/|.|.
    size_m, rise = 4.0, 2.0
    height, normal = ramp_textures(tmp_path, rise / size_m)
    material = Material(albedo_color=(0.5, 0.5, 0.5), height=height if path != "normalmap" else None,
                        normal=normal if path == "normalmap" else None, displacement=rise)
    direction = glm.normalize(glm.vec3(0.0, -1.0, 1.0))  # travels towards +z, against the slope's face
    camera = Camera(mode="fixed", position=(0.0, 12.0, 0.5), target=(0.0, 0.0, 0.0), fov_deg=20.0)
    scene = Scene(path=None, camera=camera, ambient=Ambient(intensity=0.2), sun=DirectionalLight(direction=tuple(direction)),
                  objects=[SceneObject("ramp", primitive="plane", primitive_args={"size": size_m, "divisions": 2}, material=material)])
    techniques = {"lighting", "normalmap"} if path == "normalmap" else {"lighting", "displacement"}
    settings = RenderSettings(techniques=frozenset(techniques), normals="height" if path.endswith("height") else "gs",
                              lod="fixed:8", msaa=0)
    image = render(gl, scene, settings, size=(160, 120)).astype(float)
    n = glm.normalize(glm.vec3(0.0, 1.0, rise / size_m))
    expected = 255 * 0.5 * (0.2 + max(glm.dot(n, -direction), 0.0))
    center = image[50:70, 70:90].mean(axis=2)
    assert abs(center.mean() - expected) <= 3.0, f"{path}: {center.mean():.1f}, expected {expected:.1f}"


def test_a_coarse_shadow_lod_does_not_shadow_the_surface_itself(gl, no_gl_errors, tmp_path):
    """The shadow pass' own (coarser) tessellation must not darken the displaced surface it was
    made from: lookups lift the receiver by the displacement. Compared with shadows tessellated
    as the camera sees, no part of a brick floor under a low sun may turn darker. The tiling puts
    the plane's middle vertex on a brick top, so the coarse caster (fixed:1) lies above the
    mortar around it: without the lift ~4 % of the pixels darken."""
    textures = write_textures(tmp_path)
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2},
                        material=Material(albedo=textures["albedo"], height=textures["height"], displacement=0.08, tiling=(1.9, 1.9)))
    camera = Camera(mode="fixed", position=(0.0, 1.2, 2.6), target=(0.0, 0.0, -0.3), fov_deg=40.0)
    scene = Scene(path=None, camera=camera, ambient=Ambient(intensity=0.25), sun=DirectionalLight(direction=(-0.8, -0.45, -0.4)),
                  objects=[floor])
    techniques = frozenset({"displacement", "lighting", "shadows"})
    coarse = render(gl, scene, RenderSettings(techniques=techniques, lod="screen:4", shadow_lod="fixed:1"), size=(240, 160)).astype(int)
    matched = render(gl, scene, RenderSettings(techniques=techniques, lod="screen:4", shadow_lod=None), size=(240, 160)).astype(int)
    darker = (matched - coarse).max(axis=2) > 25
    assert darker.mean() < 0.01, f"{darker.mean():.2%} of pixels darkened by the coarse shadow geometry"
