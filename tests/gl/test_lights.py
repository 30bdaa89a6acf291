"""Point lights, spot lights, specular light and their shadows, checked against values worked
out by hand (the formulas of passes/pointlights.py, spotlights.py, specular.py), not goldens.

Colours are linear and written without gamma, so a pixel is 255 x the shader's sum. Scenes are
a large floor seen from straight above (TOP_DOWN) unless a test needs an oblique view.
"""

import math

from pyglm import glm
import numpy as np
import pytest

from scenes import render
from test_renderer_analytic import TOP_DOWN, pixel_of
from tessera.passes.pointlights import attenuation
from tessera.passes.specular import lobe
from tessera.passes.spotlights import cone_factor
from tessera.renderer import RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, PointLight, Scene, SceneObject, SpotLight, Transform

ALBEDO = 0.5
SIZE = (320, 180)


def floor_scene(*, points=(), spots=(), sun=None, objects=(), camera=TOP_DOWN, floor_material=None):
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 40.0},
                        material=floor_material or Material(albedo_color=(ALBEDO,) * 3))
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=0.0), sun=sun,
                 point_lights=list(points), spot_lights=list(spots), objects=[floor, *objects])


def techniques(*names, **changes):
    return RenderSettings(techniques=frozenset(names), msaa=0, **changes)


def floor_point(pixel, size=SIZE, camera=TOP_DOWN):
    """The floor (y = 0) point seen at the centre of pixel (row, column): where the pixel's
    value is computed, so expectations need no slack for the sampling position."""
    from tessera.passes.frame import CameraView

    view = CameraView.look_at(glm.vec3(*camera.position), glm.vec3(*camera.target), camera.fov_deg,
                              size[0] / size[1], camera.near, camera.far)
    inverse = glm.inverse(view.view_proj)
    ndc = glm.vec2((pixel[1] + 0.5) / size[0] * 2 - 1, 1 - (pixel[0] + 0.5) / size[1] * 2)
    near, far = (inverse * glm.vec4(ndc, z, 1.0) for z in (-1.0, 1.0))
    near, far = glm.vec3(near) / near.w, glm.vec3(far) / far.w
    t = near.y / (near.y - far.y)
    return tuple(near + (far - near) * t)


def floor_value(world, light_position, intensity, light_range, cone=1.0):
    """255 x k_d x albedo x I x attenuation x N.L for a floor point (normal +y), no ambient."""
    offset = glm.vec3(*light_position) - glm.vec3(*world)
    distance = glm.length(offset)
    n_dot_l = max(offset.y / distance, 0.0)
    return 255 * ALBEDO * intensity * attenuation(distance, light_range) * n_dot_l * cone


def test_point_light_falls_off_as_the_formula_says(gl, no_gl_errors):
    light = PointLight(position=(0.0, 1.5, 0.0), intensity=4.0, range=3.5)
    image = render(gl, floor_scene(points=[light]), techniques("pointlights"), size=SIZE).astype(float)
    for r in (0.0, 0.5, 1.0, 2.0, 3.0, 3.4):
        for world in ((r, 0.0, 0.0), (0.0, 0.0, -r)):
            y, x = pixel_of(world, SIZE)
            expected = floor_value(floor_point((y, x)), light.position, light.intensity, light.range)
            assert abs(image[y, x].mean() - expected) <= 1.0, f"r={r}: {image[y, x].mean():.1f} vs {expected:.1f}"
    # Beyond the range the light is exactly gone (and the values above really fell off).
    y, x = pixel_of((3.6, 0.0, 0.0), SIZE)
    assert image[y, x].max() == 0
    assert floor_value((0, 0, 0), light.position, 4.0, 3.5) > 5 * floor_value((2, 0, 0), light.position, 4.0, 3.5)


def test_several_point_lights_add_up(gl, no_gl_errors):
    lights = [PointLight(position=(-1.5, 1.0, 0.0), color=(1.0, 0.0, 0.0), intensity=2.0, range=6.0),
              PointLight(position=(1.5, 1.0, 0.0), color=(0.0, 1.0, 0.0), intensity=3.0, range=6.0),
              PointLight(position=(0.0, 1.0, 1.0), color=(0.0, 0.0, 1.0), intensity=1.5, range=6.0)]
    image = render(gl, floor_scene(points=lights), techniques("pointlights"), size=SIZE).astype(float)
    for world in ((0.0, 0.0, 0.0), (-1.0, 0.0, 0.5), (1.2, 0.0, -0.8)):
        y, x = pixel_of(world, SIZE)
        for channel, light in enumerate(lights):
            expected = floor_value(floor_point((y, x)), light.position, light.intensity, light.range)
            assert abs(image[y, x, channel] - expected) <= 1.0, (world, channel)


@pytest.mark.parametrize("outer_deg", [15.0, 30.0])
def test_spot_cone_edge_is_at_the_configured_angle(gl, no_gl_errors, outer_deg):
    height = 3.0
    spot = SpotLight(position=(0.0, height, 0.0), direction=(0.0, -1.0, 0.0), intensity=20.0, range=30.0,
                     inner_deg=outer_deg - 0.5, outer_deg=outer_deg)
    image = render(gl, floor_scene(spots=[spot]), techniques("spotlights"), size=SIZE).mean(axis=2)
    edge = height * math.tan(math.radians(outer_deg - 0.25))  # the smoothstep's midpoint
    cy, cx = pixel_of((0.0, 0.0, 0.0), SIZE)
    rays = {"+x": image[cy, cx:], "-x": image[cy, cx::-1], "+z": image[cy:, cx], "-z": image[cy::-1, cx]}
    pixel_size = 2 * TOP_DOWN.position[1] * math.tan(math.radians(TOP_DOWN.fov_deg / 2)) / SIZE[1]  # at the floor
    for name, line in rays.items():
        k = int(np.argmax(line < line[0] * 0.5))  # first pixel past the edge
        step = {"+x": (0, 1), "-x": (0, -1), "+z": (1, 0), "-z": (-1, 0)}[name]
        radius = [math.hypot(*floor_point((cy + step[0] * i, cx + step[1] * i))[::2]) for i in (k - 1, k)]
        assert radius[0] - 0.5 * pixel_size <= edge <= radius[1] + 0.5 * pixel_size, \
            f"{outer_deg} deg, {name}: edge between r={radius[0]:.3f} and {radius[1]:.3f}, expected {edge:.3f}"
    # Inside the cone the value is the point-light falloff with the cone factor 1.
    y, x = pixel_of((0.3, 0.0, 0.2), SIZE)
    assert abs(image[y, x] - floor_value(floor_point((y, x)), spot.position, spot.intensity, spot.range)) <= 1.0


def test_spot_smooth_falloff_between_inner_and_outer(gl, no_gl_errors):
    spot = SpotLight(position=(0.0, 3.0, 0.0), direction=(0.0, -1.0, 0.0), intensity=20.0, range=30.0,
                     inner_deg=10.0, outer_deg=35.0)
    image = render(gl, floor_scene(spots=[spot]), techniques("spotlights"), size=SIZE).mean(axis=2)
    for angle in (5.0, 15.0, 22.0, 30.0, 40.0):
        y, x = pixel_of((3.0 * math.tan(math.radians(angle)), 0.0, 0.0), SIZE)
        world = floor_point((y, x))
        to_point = glm.normalize(glm.vec3(*world) - glm.vec3(*spot.position))
        cone = cone_factor(glm.dot(to_point, glm.vec3(0, -1, 0)), spot.inner_deg, spot.outer_deg)
        expected = floor_value(world, spot.position, spot.intensity, spot.range, cone)
        assert abs(image[y, x] - expected) <= 1.0, f"{angle} deg: {image[y, x]:.1f} vs {expected:.1f}"
    assert cone_factor(math.cos(math.radians(22.0)), 10.0, 35.0) not in (0.0, 1.0)  # a point on the slope


def test_specular_highlight_is_where_the_half_vector_is_the_normal(gl, no_gl_errors):
    # Black floor: only the highlight shows. The sun travels (0, -1, 1)/sqrt2, so the mirror
    # direction towards the eye is (0, 1, 1)/sqrt2 and the highlight is where that ray from the
    # floor meets the eye: eye - t (0, 1, 1), t = eye.y -> (0, 0, eye.z - eye.y).
    eye = (0.0, 3.0, 4.0)
    camera = Camera(mode="fixed", position=eye, target=(0.0, 0.0, 0.0), fov_deg=50.0)
    shininess, k_s = 400.0, 0.05  # peak 0.05 x 16.2 x 0.71 = 0.58: not clipped
    material = Material(albedo_color=(0.0, 0.0, 0.0), specular_color=(k_s,) * 3, shininess=shininess)
    sun = DirectionalLight(direction=(0.0, -1.0, 1.0))
    image = render(gl, floor_scene(sun=sun, camera=camera, floor_material=material),
                   techniques("lighting", "specular"), size=SIZE).mean(axis=2)
    peak = np.unravel_index(np.argmax(image), image.shape)
    expected = pixel_of((0.0, 0.0, eye[2] - eye[1]), SIZE, camera)
    assert abs(peak[0] - expected[0]) <= 1 and abs(peak[1] - expected[1]) <= 1, f"peak {peak}, expected {expected}"
    n_dot_l = 1.0 / math.sqrt(2.0)
    assert abs(image[peak] - 255 * k_s * lobe(1.0, n_dot_l, shininess)) <= 0.03 * image[peak] + 1.0
    # Without the technique there is no highlight at all.
    plain = render(gl, floor_scene(sun=sun, camera=camera, floor_material=material), techniques("lighting"), size=SIZE)
    assert plain.max() == 0


def test_specular_follows_a_normal_map(gl, no_gl_errors, tmp_path):
    """A normal map tilting the floor's normal by 10 degrees about z moves the highlight: with
    the mirror condition H = N' the reflected ray leaves at 2 x 10 degrees from the untilted one."""
    from PIL import Image

    tilt = math.radians(10.0)
    n = np.array([math.sin(tilt), 0.0, math.cos(tilt)])  # tangent space: +x = +u = world +x on the plane
    Image.fromarray(np.broadcast_to(np.round((n * 0.5 + 0.5) * 255), (8, 8, 3)).astype(np.uint8)).save(tmp_path / "tilt.png")
    stored = (np.round((n * 0.5 + 0.5) * 255) / 255) * 2 - 1  # what the shader reads back
    # world N' = T x + B y + N z with T = +x, B = -z (v runs towards -z on the plane), N = +y
    normal = glm.normalize(glm.vec3(stored[0], math.sqrt(max(1 - stored[0] ** 2 - stored[1] ** 2, 0.0)), -stored[1]))
    eye = glm.vec3(0.0, 4.0, 0.0)
    camera = Camera(mode="fixed", position=tuple(eye), target=(0.0, 0.0, -0.001), fov_deg=60.0)
    material = Material(albedo_color=(0.0, 0.0, 0.0), specular_color=(0.04,) * 3, shininess=400.0, normal=tmp_path / "tilt.png")
    sun = DirectionalLight(direction=(0.0, -1.0, 0.0))
    image = render(gl, floor_scene(sun=sun, camera=camera, floor_material=material),
                   techniques("lighting", "specular", "normalmap"), size=SIZE).mean(axis=2)
    # The light comes from straight above; its reflection about N' reaches the eye from the floor
    # point P = eye - R t with R = 2 (N'.L) N' - L and t = eye.y / R.y (about x = -4 tan 20 deg).
    to_light = glm.vec3(0.0, 1.0, 0.0)
    mirror = 2.0 * glm.dot(normal, to_light) * normal - to_light
    expected = pixel_of(tuple(eye - mirror * (eye.y / mirror.y)), SIZE, camera)
    peak = np.unravel_index(np.argmax(image), image.shape)
    assert image[peak] > 50
    assert abs(peak[0] - expected[0]) <= 1 and abs(peak[1] - expected[1]) <= 2, f"peak {peak}, expected {expected}"


def shadow_check(image, shadowed_points, lit_points, light_position, intensity, light_range, darkening=0.25):
    for world in shadowed_points:
        y, x = pixel_of(world, SIZE)
        expected = floor_value(floor_point((y, x)), light_position, intensity, light_range) * darkening
        assert abs(image[y, x].mean() - expected) <= 1.0, f"{world} should be in shadow: {image[y, x].mean():.1f} vs {expected:.1f}"
    for world in lit_points:
        y, x = pixel_of(world, SIZE)
        expected = floor_value(floor_point((y, x)), light_position, intensity, light_range)
        assert abs(image[y, x].mean() - expected) <= 1.0, f"{world} should be lit: {image[y, x].mean():.1f} vs {expected:.1f}"


def test_spot_shadow_footprint_is_the_occluder_projected_from_the_light(gl, no_gl_errors):
    # A unit box at y in [1, 2] under a spot at y = 4: seen from the light its top face (at
    # distance 2) is the silhouette, so the shadow on the floor (distance 4) is |x|, |z| <= 1.0,
    # twice the box: the shadow grows away from the light.
    spot = SpotLight(position=(0.0, 4.0, 0.0), direction=(0.0, -1.0, 0.0), intensity=25.0, range=30.0,
                     inner_deg=35.0, outer_deg=40.0, casts_shadows=True)
    box = SceneObject("box", primitive="box", transform=Transform(translation=(0.0, 1.5, 0.0)),
                      material=Material(albedo_color=(0.9, 0.2, 0.2)))
    image = render(gl, floor_scene(spots=[spot], objects=[box]), techniques("spotlights", "shadows", pcf=False), size=SIZE)
    shadow_check(image.astype(float), [(0.85, 0.0, 0.0), (-0.85, 0.0, 0.3), (0.3, 0.0, -0.85), (0.8, 0.0, 0.8)],
                 [(1.2, 0.0, 0.0), (0.0, 0.0, -1.2), (-1.2, 0.0, 0.5), (1.15, 0.0, 1.15)],
                 spot.position, spot.intensity, spot.range)
    # Without the shadows technique the same points are lit.
    unshadowed = render(gl, floor_scene(spots=[spot], objects=[box]), techniques("spotlights", pcf=False), size=SIZE)
    shadow_check(unshadowed.astype(float), [], [(0.85, 0.0, 0.0), (0.8, 0.0, 0.8)], spot.position, spot.intensity, spot.range)


@pytest.mark.parametrize("pcf", [False, True])
def test_point_light_cube_shadow_footprint(gl, no_gl_errors, pcf):
    # An off-centre box at x in [0.1, 1.1], y in [1, 2], z in [-0.2, 0.8] under a bulb at
    # (0, 4, 0): the top face projects to x in [0.2, 2.2], z in [-0.4, 1.6] on the floor. Points
    # mirrored through the light's axes must stay lit (a flipped cube face would put them in shadow).
    light = PointLight(position=(0.0, 4.0, 0.0), intensity=25.0, range=30.0, casts_shadows=True)
    box = SceneObject("box", primitive="box", transform=Transform(translation=(0.6, 1.5, 0.3)),
                      material=Material(albedo_color=(0.9, 0.2, 0.2)))
    # PCF on: the 3x3 kernel gathered on the cube face (its texture axes per face, pointlights.glsl).
    image = render(gl, floor_scene(points=[light], objects=[box]), techniques("pointlights", "shadows", pcf=pcf), size=SIZE)
    shadow_check(image.astype(float), [(1.8, 0.0, 0.5), (1.0, 0.0, 1.3), (2.0, 0.0, -0.2)],
                 [(-0.3, 0.0, 0.5), (1.0, 0.0, -0.7), (2.5, 0.0, 0.5), (-1.8, 0.0, -0.5), (-1.0, 0.0, -1.3), (1.8, 0.0, -0.8)],
                 light.position, light.intensity, light.range)


@pytest.mark.parametrize("pcf", [False, True])
def test_point_shadow_on_a_side_face(gl, no_gl_errors, pcf):
    """A bulb low over the floor lights it through the cube's side faces: a post beside the bulb
    casts a shadow that starts behind the post and points away from the light."""
    light = PointLight(position=(0.0, 0.5, 0.0), intensity=6.0, range=30.0, casts_shadows=True)
    post = SceneObject("post", primitive="box", primitive_args={"size": (0.2, 2.0, 0.2)},
                       transform=Transform(translation=(1.0, 1.0, 0.0)), material=Material(albedo_color=(0.9, 0.2, 0.2)))
    image = render(gl, floor_scene(points=[light], objects=[post]), techniques("pointlights", "shadows", pcf=pcf), size=SIZE)
    shadow_check(image.astype(float), [(1.6, 0.0, 0.0), (2.5, 0.0, 0.05)], [(-1.6, 0.0, 0.0), (0.0, 0.0, 1.6), (0.0, 0.0, -1.6), (1.6, 0.0, 0.6)],
                 light.position, light.intensity, light.range)


def test_tessera_render_turns_each_future_technique_on_and_off(tmp_path):
    """Through the CLI as a user runs it: a scene file with a point light, a spot light, glossy
    materials and a crease; dropping any one technique from --techniques changes the image."""
    import subprocess
    import sys

    from PIL import Image

    from tessera.scene.loader import scene_to_toml

    camera = Camera(mode="fixed", position=(2.0, 2.5, 3.5), target=(0.0, 0.3, 0.0), fov_deg=55.0)
    box = SceneObject("box", primitive="box", transform=Transform(translation=(0.0, 0.5, 0.0)),
                      material=Material(albedo_color=(0.7, 0.7, 0.7), specular_color=(0.4, 0.4, 0.4), shininess=40.0))
    scene = floor_scene(points=[PointLight(position=(1.2, 1.0, 1.0), intensity=1.5, range=5.0, casts_shadows=True)],
                        spots=[SpotLight(position=(-1.5, 3.0, 0.5), direction=(0.5, -1.0, -0.2), intensity=4.0, range=10.0,
                                         casts_shadows=True)],
                        sun=DirectionalLight(direction=(-0.3, -1.0, -0.2), intensity=0.3), objects=[box], camera=camera,
                        floor_material=Material(albedo_color=(0.6, 0.6, 0.6), specular_color=(0.3, 0.3, 0.3), shininess=60.0))
    scene.ambient = Ambient(intensity=0.4)
    (tmp_path / "scene.toml").write_text(scene_to_toml(scene, tmp_path))
    future = ["specular", "pointlights", "spotlights", "ao"]

    def render_cli(names):
        out = tmp_path / f"{'-'.join(names)}.png"
        result = subprocess.run([sys.executable, "-m", "tessera", "render", "--scene", str(tmp_path / "scene.toml"),
                                 "--size", "128x72", "--msaa", "0", "--techniques", ",".join(names), "--out", str(out)],
                                capture_output=True, text=True, timeout=120)
        assert result.returncode == 0, result.stderr
        return np.asarray(Image.open(out).convert("RGB")).astype(int)

    everything = render_cli(["lighting", "shadows", *future])
    for name in future:
        without = render_cli(["lighting", "shadows", *[t for t in future if t != name]])
        changed = (np.abs(everything - without).max(axis=2) > 3).mean()
        assert changed > 0.01, f"--techniques without {name} changed only {changed:.2%} of the pixels"
    assert everything.max() < 255 or (everything == 255).mean() < 0.01  # not washed out: every term can show


def test_specular_map_scales_colour_and_shininess(gl, no_gl_errors, tmp_path):
    """A grey specular map (rgb 128) halves the highlight's peak; its alpha scales the exponent,
    which the normalised lobe turns into a lower peak of (n' + 8) / (n + 8)."""
    from PIL import Image

    eye = (0.0, 3.0, 4.0)
    camera = Camera(mode="fixed", position=eye, target=(0.0, 0.0, 0.0), fov_deg=50.0)
    sun = DirectionalLight(direction=(0.0, -1.0, 1.0))

    def peak(map_rgba):
        path = None
        if map_rgba is not None:
            path = tmp_path / f"spec-{'-'.join(map(str, map_rgba))}.png"
            Image.fromarray(np.full((8, 8, 4), map_rgba, np.uint8), "RGBA").save(path)
        material = Material(albedo_color=(0.0, 0.0, 0.0), specular_color=(0.05,) * 3, shininess=400.0, specular_map=path)
        image = render(gl, floor_scene(sun=sun, camera=camera, floor_material=material), techniques("lighting", "specular"), size=SIZE)
        return float(image.mean(axis=2).max())

    full = peak(None)
    assert abs(peak((255, 255, 255, 255)) - full) <= 1.0  # a white map changes nothing
    assert abs(peak((128, 128, 128, 255)) - full * 128 / 255) <= 1.5
    n = 400.0 * 128 / 255
    assert abs(peak((255, 255, 255, 128)) - full * (n + 8) / (400 + 8)) <= 1.5


def two_lights_two_boxes(make_light):
    """Two shadow-casting lights 6 apart, each 2 above the floor with a small box under it, the
    boxes at mirrored offsets from their lights: read through the other light's map, each light's
    shadow would fall on its mirror image. Per light: (light, shadowed points, lit points); the
    lights' reach (range 2.5: 1.5 on the floor) does not overlap."""
    cases = []
    for centre, sign in ((-3.0, 1.0), (3.0, -1.0)):
        light = make_light((centre, 2.0, 0.0))
        # box x in [0.05, 0.55], z in [-0.1, 0.4] from the light (x, z mirrored for the second),
        # y in [0.5, 1.0]: its top face at half the light's height casts x [0.1, 1.1], z [-0.2, 0.8]
        box = SceneObject(f"box {centre}", primitive="box", primitive_args={"size": (0.5, 0.5, 0.5)},
                          transform=Transform(translation=(centre + sign * 0.3, 0.75, sign * 0.15)),
                          material=Material(albedo_color=(0.9, 0.2, 0.2)))
        at = lambda dx, dz: (centre + sign * dx, 0.0, sign * dz)
        cases.append((light, box, [at(0.75, 0.3), at(0.45, 0.55)], [at(-0.75, -0.3), at(-0.45, -0.55), at(0.75, -0.5)]))
    return cases


@pytest.mark.parametrize("kind", ["point", "spot"])
def test_two_shadowed_lights_each_read_their_own_map(gl, no_gl_errors, kind):
    """With two maps in use (POINT/SPOT_SHADOW_MAPS = 2) each light's lookups read its own;
    the one-map path (one light casting) is the footprint tests above."""
    def make_light(position):
        if kind == "point":
            return PointLight(position=position, intensity=12.0, range=2.5, casts_shadows=True)
        return SpotLight(position=position, direction=(0.0, -1.0, 0.0), intensity=12.0, range=2.5,
                         inner_deg=55.0, outer_deg=60.0, casts_shadows=True)
    cases = two_lights_two_boxes(make_light)
    lights = [light for light, *_ in cases]
    scene = floor_scene(objects=[box for _, box, *_ in cases], **{f"{kind}s": lights})
    image = render(gl, scene, techniques(f"{kind}lights", "shadows", pcf=True), size=SIZE).astype(float)
    for light, _, shadowed, lit in cases:
        for world in shadowed + lit:  # lit and shadowed stand apart: the check can tell them
            assert floor_value(floor_point(pixel_of(world, SIZE)), light.position, light.intensity, light.range) > 20
        shadow_check(image, shadowed, lit, light.position, light.intensity, light.range)


def test_light_edits_show_on_the_next_frame(gl, no_gl_errors):
    """The renderer reads the scene's lights live (the viewer's panel edits them in place)."""
    from tessera.gl.targets import OffscreenTarget
    from tessera.renderer import Renderer

    light = PointLight(position=(0.0, 1.5, 0.0), intensity=4.0, range=3.5)
    scene = floor_scene(points=[light])
    renderer = Renderer(gl, scene, techniques("pointlights", "shadows"))
    target = OffscreenTarget(gl.ctx, SIZE, 0)
    try:
        y, x = pixel_of((0.0, 0.0, 0.0), SIZE)
        renderer.render(target.fbo, target.size)
        before = target.read_rgb()[y, x].mean()
        light.intensity = 2.0
        light.casts_shadows = True  # also gains a cube map on the fly
        renderer.render(target.fbo, target.size)
        after = target.read_rgb()[y, x].mean()
        assert abs(after - before / 2) <= 1.0
    finally:
        target.release()
        renderer.release()


def test_spot_with_equal_inner_and_outer_angles_has_a_hard_edge(gl, no_gl_errors):
    spot = SpotLight(position=(0.0, 3.0, 0.0), direction=(0.0, -1.0, 0.0), intensity=20.0, range=30.0,
                     inner_deg=20.0, outer_deg=20.0)
    image = render(gl, floor_scene(spots=[spot]), techniques("spotlights"), size=SIZE).mean(axis=2)
    edge = 3.0 * math.tan(math.radians(20.0))
    for r, lit in ((0.9 * edge, True), (1.1 * edge, False)):
        y, x = pixel_of((r, 0.0, 0.0), SIZE)
        expected = floor_value(floor_point((y, x)), spot.position, spot.intensity, spot.range) if lit else 0.0
        assert abs(image[y, x] - expected) <= 1.0, (r, image[y, x], expected)


def reaching_lights(kind):
    """Three lights, red, green and blue, each reaching its own part of the floor, the green one
    (index 1) none of the points the other two share; the blue one (index 2) casts shadows, so
    its map slot (0) is not its index. The lit pass loops over the lights that reach a pixel
    (pointlights.glsl, spotlights.glsl): each pixel must get exactly those, each its own."""
    places = ((-1.0, 0.8, 0.0, 2.0), (0.0, 0.8, 1.6, 1.2), (1.0, 0.8, 0.0, 2.0))
    lights = []
    for (x, y, z, light_range), color in zip(places, ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))):
        if kind == "point":
            lights.append(PointLight(position=(x, y, z), color=color, intensity=2.0, range=light_range,
                                     casts_shadows=color[2] > 0))
        else:
            lights.append(SpotLight(position=(x, y, z), direction=(0.0, -1.0, 0.0), color=color, intensity=2.0,
                                    range=light_range, inner_deg=55.0, outer_deg=60.0, casts_shadows=color[2] > 0))
    return lights


@pytest.mark.parametrize("dispatch", ["variants", "subroutines"])  # counts compiled in / read at run time
@pytest.mark.parametrize("kind", ["point", "spot"])
def test_each_pixel_gets_the_lights_that_reach_it(gl, no_gl_errors, kind, dispatch):
    lights = reaching_lights(kind)
    image = render(gl, floor_scene(**{f"{kind}s": lights}),
                   techniques(f"{kind}lights", "shadows", pcf=True, dispatch=dispatch), size=SIZE).astype(float)
    # (0, 0): red and blue; (-1.5, 0): red; (1.5, 0): blue; (0, 1.6): green; (0, -1.8): none
    for world in ((0.0, 0.0, 0.0), (-1.5, 0.0, 0.0), (1.5, 0.0, 0.0), (0.0, 0.0, 1.6), (0.0, 0.0, -1.8)):
        y, x = pixel_of(world, SIZE)
        at = floor_point((y, x))
        for channel, light in enumerate(lights):
            offset = glm.vec3(*light.position) - glm.vec3(*at)
            cone = 1.0 if kind == "point" else cone_factor(offset.y / glm.length(offset), 55.0, 60.0)
            expected = floor_value(at, light.position, light.intensity, light.range, cone)
            assert abs(image[y, x, channel] - expected) <= 1.0, (world, channel, image[y, x], expected)
    reached = [sum(floor_value((wx, 0.0, wz), l.position, 1.0, l.range) > 0 for l in lights)
               for wx, wz in ((0.0, 0.0), (-1.5, 0.0), (0.0, 1.6), (0.0, -1.8))]
    assert reached == [2, 1, 1, 0]  # the points above are the cases they are meant to be
