"""The `pbr` technique checked where physics or the glTF specification gives the answer: the
BRDF of passes/pbr.py (the GLSL's twin) on screen for the sun, a point and a spot light; energy
(a rough dielectric never reflects more than it receives); a metal's highlight tinted by its base
colour, a rough one wider; the alpha modes (MASK's cutoff, in the shadow pass too; BLEND in back
to front order without depth writes); double-sided back faces; vertex colours and TEXCOORD_1;
and the thesis' materials untouched by it.

Scenes use the stored colour pipeline unless a test is about the linear one: a pixel is then
255 x the shader's sum.
"""

from __future__ import annotations

import math

from pyglm import glm
import numpy as np
import pytest

from model_files import png_bytes, quad_writer
from scenes import render
from test_lights import floor_point
from tessera.passes.pbr import ambient_reflectance, brdf
from tessera.passes.pointlights import attenuation
from tessera.passes.spotlights import cone_factor
from tessera.renderer import RenderSettings
from tessera.scene.scene import (Ambient, Camera, DirectionalLight, Material, PointLight, Scene, SceneObject,
                                 SpotLight, Transform)

SIZE = (160, 90)
OBLIQUE = Camera(mode="fixed", position=(0.0, 2.0, 2.5), target=(0.0, 0.0, 0.0), fov_deg=40.0)
PBR_LIT = RenderSettings(techniques=frozenset({"lighting", "pbr", "pointlights", "spotlights"}), msaa=0)
CLASSIC_LIT = RenderSettings(techniques=frozenset({"lighting", "pointlights", "spotlights"}), msaa=0)


def pbr_material(base, metallic, roughness, **keys) -> Material:
    return Material(albedo_color=tuple(base), metallic=metallic, roughness=roughness, shading="metallic_roughness",
                    **keys)


def plane_scene(material, *, sun=None, points=(), spots=(), ambient=0.0, camera=OBLIQUE, size=6.0) -> Scene:
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": size}, material=material)
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=ambient), sun=sun, point_lights=list(points),
                 spot_lights=list(spots), objects=[floor])


def sun_towards(to_light, intensity=1.0) -> DirectionalLight:
    to_light = np.asarray(to_light, float) / np.linalg.norm(to_light)
    return DirectionalLight(direction=tuple(-to_light), intensity=intensity, casts_shadows=False)


# ---------------------------------------------------------------- the BRDF on screen


@pytest.mark.parametrize("base, metallic, roughness", [((0.8, 0.5, 0.3), 0.0, 0.7), ((0.9, 0.6, 0.2), 1.0, 0.4),
                                                       ((0.2, 0.4, 0.8), 0.5, 0.3), ((1.0, 1.0, 1.0), 0.0, 1.0)])
def test_the_sun_reflects_what_the_brdf_says(gl, no_gl_errors, base, metallic, roughness):
    """Pixels across a lit plane against passes/pbr.brdf x I + the ambient reflectance x I_a,
    from a light near the mirror direction of the view (a highlight in the frame) and one from
    the side."""
    for to_light in ((0.0, 1.0, -1.2), (1.0, 0.8, 0.3)):
        sun = sun_towards(to_light, intensity=0.6)
        image = render(gl, plane_scene(pbr_material(base, metallic, roughness), sun=sun, ambient=0.2), PBR_LIT,
                       SIZE).astype(float)
        for pixel in ((45, 80), (30, 40), (60, 120), (75, 20)):
            world = np.asarray(floor_point(pixel, SIZE, OBLIQUE))
            to_eye = np.asarray(OBLIQUE.position) - world
            expected = brdf(base, metallic, roughness, (0, 1, 0), to_light, to_eye) * 0.6 \
                + ambient_reflectance(base, metallic) * 0.2
            assert np.abs(image[pixel] - 255 * np.minimum(expected, 1.0)).max() <= 1.5, (to_light, pixel,
                                                                                          image[pixel], 255 * expected)


def test_point_and_spot_lights_reflect_what_the_brdf_says(gl, no_gl_errors):
    base, metallic, roughness = (0.7, 0.7, 0.7), 0.3, 0.5
    point = PointLight(position=(0.6, 1.2, -0.4), intensity=1.5, range=6.0)
    spot = SpotLight(position=(-0.8, 1.5, 0.3), direction=(0.3, -1.0, -0.1), intensity=1.2, range=8.0,
                     inner_deg=25.0, outer_deg=40.0)
    for light in (point, spot):
        scene = plane_scene(pbr_material(base, metallic, roughness), points=[light] if light is point else [],
                            spots=[light] if light is spot else [])
        image = render(gl, scene, PBR_LIT, SIZE).astype(float)
        for pixel in ((45, 80), (35, 60), (55, 100), (50, 70)):
            world = np.asarray(floor_point(pixel, SIZE, OBLIQUE))
            offset = np.asarray(light.position) - world
            distance = float(np.linalg.norm(offset))
            radiance = light.intensity * attenuation(distance, light.range)
            if light is spot:
                direction = np.asarray(spot.direction) / np.linalg.norm(spot.direction)
                radiance *= cone_factor(float(np.dot(-offset / distance, direction)), spot.inner_deg, spot.outer_deg)
            expected = brdf(base, metallic, roughness, (0, 1, 0), offset, np.asarray(OBLIQUE.position) - world) * radiance
            assert np.abs(image[pixel] - 255 * expected).max() <= 1.5, (type(light).__name__, pixel, image[pixel],
                                                                         255 * expected)


# ---------------------------------------------------------------- physics


def directional_albedo(base, metallic, roughness, view_angle, steps=48) -> float:
    """The share of light from a uniform sky the BRDF reflects towards a view at `view_angle`
    from the normal: (1/pi) x the integral of pbr.brdf over the hemisphere of light directions
    (it is f x pi x N.L). A white furnace test."""
    to_eye = (math.sin(view_angle), 0.0, math.cos(view_angle))
    total = 0.0
    for i in range(steps):
        cos_theta = (i + 0.5) / steps  # uniform in cos(theta): d(omega) = d(cos) d(phi)
        sin_theta = math.sqrt(1.0 - cos_theta * cos_theta)
        for j in range(2 * steps):
            phi = (j + 0.5) / (2 * steps) * 2.0 * math.pi
            to_light = (sin_theta * math.cos(phi), sin_theta * math.sin(phi), cos_theta)
            total += brdf(base, metallic, roughness, (0, 0, 1), to_light, to_eye)[0]
    return total * (1.0 / steps) * (math.pi / steps) / math.pi


def test_a_rough_dielectric_never_reflects_more_than_it_receives(gl, no_gl_errors):
    """White, rough (roughness 1), metallic 0: its directional albedo stays at or below 1 from
    every view (a uniform sky is reflected at most as bright as it is), and on screen no point
    of a sphere lit by one sun of intensity I is brighter than I -- what a perfect white
    Lambertian facing the light shows. (glTF's fresnel_mix is not energy conserving for every
    roughness at grazing views, as the specification says; the rough dielectric is.)"""
    for angle in (0.0, 0.6, 1.1, 1.45):
        assert directional_albedo((1.0, 1.0, 1.0), 0.0, 1.0, angle) <= 1.0
    ball = SceneObject("ball", primitive="sphere", primitive_args={"radius": 0.8, "segments": 64, "rings": 32},
                       material=pbr_material((1.0, 1.0, 1.0), 0.0, 1.0))
    camera = Camera(mode="fixed", position=(0.0, 0.3, 3.0), target=(0.0, 0.0, 0.0), fov_deg=40.0)
    for to_light in ((0.0, 0.0, 1.0), (1.0, 0.2, -0.6), (0.3, 1.0, 0.2)):
        scene = Scene(path=None, camera=camera, ambient=Ambient(intensity=0.0), sun=sun_towards(to_light, 0.9),
                      objects=[ball])
        image = render(gl, scene, PBR_LIT, SIZE).astype(float)
        sky = image[0, 0]
        lit = np.abs(image - sky).max(axis=2) > 3
        assert lit.mean() > 0.05
        assert image[lit].max() <= 255 * 0.9 + 1.5, (to_light, image[lit].max())


def highlight(gl, base, metallic, roughness, peak=0.8, size=(240, 135)):
    """A plane seen with the sun at the mirror direction of the view at its centre, the sun's
    intensity chosen so that the brightest point is `peak` (nothing clips in 8 bits)."""
    eye = np.asarray(OBLIQUE.position, float)
    mirror = eye * np.array([-1.0, 1.0, -1.0])
    intensity = peak / brdf(base, metallic, roughness, (0, 1, 0), mirror, eye).max()
    image = render(gl, plane_scene(pbr_material(base, metallic, roughness), sun=sun_towards(mirror, intensity)),
                   PBR_LIT, size).astype(float)
    return image, intensity


def test_a_metal_tints_its_highlight_by_its_base_colour_a_dielectric_does_not(gl, no_gl_errors):
    red = (0.9, 0.15, 0.1)
    metal, _ = highlight(gl, red, 1.0, 0.3)
    plastic, _ = highlight(gl, red, 0.0, 0.3)
    peak = np.unravel_index(np.argmax(metal[..., 0]), metal.shape[:2])  # red: brighter than the sky's
    assert metal[peak][1] < 0.3 * metal[peak][0]  # the highlight itself is red
    # A dielectric's highlight is white: it adds about as much to green as to red.
    corner = plastic[-1, plastic.shape[1] // 2]  # the plane, far from the highlight
    added = plastic[peak] - corner
    assert added[1] > 20 and abs(added[1] - added[0]) < 0.25 * added[1], (plastic[peak], corner)


def test_roughness_widens_the_highlight_and_lowers_its_peak(gl, no_gl_errors):
    """The highlight's area at half its height grows with roughness, and its height per unit
    of light falls (the lobe spreads the same energy wider)."""
    white_metal = (1.0, 1.0, 1.0)
    areas, heights = [], []
    for roughness in (0.2, 0.35, 0.6):
        image, intensity = highlight(gl, white_metal, 1.0, roughness)
        image = image[..., 1]
        floor = image[-1].min()
        peak = image.max()
        areas.append(int((image - floor > 0.5 * (peak - floor)).sum()))
        heights.append(peak / intensity)
    assert areas[0] * 1.5 < areas[1] and areas[1] * 1.5 < areas[2], areas
    assert heights[0] > heights[1] > heights[2], heights


def test_the_thesis_materials_are_untouched_by_pbr(gl, no_gl_errors):
    """A classic material (the default scene's kind) gives the same pixels with pbr on and off."""
    material = Material(albedo_color=(0.6, 0.5, 0.4), specular_color=(0.3, 0.3, 0.3), shininess=40.0)
    scene = plane_scene(material, sun=sun_towards((0.2, 1.0, -0.8)), ambient=0.2)
    settings = RenderSettings(techniques=frozenset({"lighting", "specular", "pbr"}), msaa=0)
    with_pbr = render(gl, scene, settings, SIZE)
    without = render(gl, scene, settings.with_changes(techniques=frozenset({"lighting", "specular"})), SIZE)
    assert np.array_equal(with_pbr, without)


def test_pbr_off_lights_a_metallic_roughness_material_like_the_thesis(gl, no_gl_errors):
    """Without pbr a metallic-roughness material is Lambert-lit from its base colour (its
    metalness and roughness ignored); with pbr on a rough dielectric is within a few percent."""
    base = (0.7, 0.6, 0.5)
    sun = sun_towards((0.3, 1.0, 0.2))
    lambert = render(gl, plane_scene(Material(albedo_color=base), sun=sun, ambient=0.25), CLASSIC_LIT, SIZE)
    metal = render(gl, plane_scene(pbr_material(base, 1.0, 0.2), sun=sun, ambient=0.25), CLASSIC_LIT, SIZE)
    assert np.array_equal(lambert, metal)
    rough = render(gl, plane_scene(pbr_material(base, 0.0, 1.0), sun=sun, ambient=0.25), PBR_LIT, SIZE).astype(float)
    assert np.abs(rough - lambert).max() < 0.06 * 255


# ---------------------------------------------------------------- alpha modes


FRONT = Camera(mode="fixed", position=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), fov_deg=30.0)
UNLIT = RenderSettings(techniques=frozenset(), msaa=0)


def alpha_ramp_quad(tmp_path, mode: str, cutoff: float = 0.5, factor=(1.0, 1.0, 1.0, 1.0), name="ramp") -> "Path":
    """The unit quad facing +Z, its base colour texture white with alpha rising left to right."""
    ramp = np.zeros((4, 64, 4), np.uint8)
    ramp[..., :3] = 255
    ramp[..., 3] = np.round(np.linspace(0, 255, 64)).astype(np.uint8)
    writer = quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    (tmp_path / f"{name}.png").write_bytes(png_bytes(ramp))
    writer.doc["images"], writer.doc["textures"] = [{"uri": f"{name}.png"}], [{"source": 0}]
    writer.doc["samplers"] = [{"magFilter": 9728, "minFilter": 9728, "wrapS": 33071, "wrapT": 33071}]
    writer.doc["textures"][0]["sampler"] = 0
    writer.doc["materials"] = [{"alphaMode": mode, "alphaCutoff": cutoff, "pbrMetallicRoughness": {
        "baseColorTexture": {"index": 0}, "baseColorFactor": list(factor)}}]
    return writer.write_gltf(tmp_path / f"{name}.gltf")


def model(path, transform=None, casts=True) -> SceneObject:
    return SceneObject(path.stem, model=path, material=Material(explicit=frozenset()),
                       transform=transform or Transform(), casts_shadows=casts)


def test_mask_draws_only_where_alpha_reaches_the_cutoff(gl, no_gl_errors, tmp_path):
    from test_models_gl import pixel_of

    for cutoff in (0.25, 0.7):
        scene = Scene(path=None, camera=FRONT, sun=None, ambient=Ambient(intensity=0.0),
                      objects=[model(alpha_ramp_quad(tmp_path, "MASK", cutoff))])
        image = render(gl, scene, UNLIT, SIZE).astype(float)
        for u in np.linspace(0.05, 0.95, 10):
            y, x = pixel_of((u, 0.5, 0.0), SIZE, FRONT)
            drawn = image[y, x].min() > 250  # the white quad, not the sky
            alpha = (np.floor(u * 64) / 63)
            if abs(alpha - cutoff) > 0.05:
                assert drawn == (alpha >= cutoff), (cutoff, u, image[y, x])


def test_a_masked_surface_casts_the_shadow_of_what_is_drawn(gl, no_gl_errors, tmp_path):
    """A quad lying flat 1 m over a floor (x in -0.5..0.5, its u along +x), the sun slanting
    along +x at 45 degrees: its shadow falls on x in 0.5..1.5. Cut at alpha 0.5 (MASK), its left
    half is gone, and so is that half's shadow: the floor at x = 0.75 is lit, at 1.25 shadowed;
    opaque, both are shadowed."""
    from test_models_gl import pixel_of

    placed = Transform(translation=(-0.5, 1.0, 0.5), rotation_deg=(-90.0, 0.0, 0.0))  # lying flat, facing up
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 6.0}, material=Material(albedo_color=(0.8,) * 3))
    camera = Camera(mode="fixed", position=(0.0, 6.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=50.0)
    sun = DirectionalLight(direction=(1.0, -1.0, 0.0))
    settings = RenderSettings(techniques=frozenset({"lighting", "shadows"}), msaa=0)
    size = (160, 160)
    lit, shadowed = 255 * 0.8 * (0.2 + 1 / math.sqrt(2)), 255 * 0.8 * (0.2 + 0.25 / math.sqrt(2))
    for mode, expected in (("MASK", (lit, shadowed)), ("OPAQUE", (shadowed, shadowed))):
        quad = model(alpha_ramp_quad(tmp_path, mode, 0.5, name=mode.lower()), placed)
        scene = Scene(path=None, camera=camera, sun=sun, ambient=Ambient(intensity=0.2), objects=[floor, quad])
        image = render(gl, scene, settings, size).astype(float)
        for x_world, value in zip((0.75, 1.25), expected):
            y, x = pixel_of((x_world, 0.0, 0.0), size, camera)
            assert abs(image[y, x].mean() - value) < 4, (mode, x_world, image[y, x], value)


def blended_quad(tmp_path, name, colour, alpha) -> "Path":
    writer = quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    writer.doc["materials"] = [{"alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [*colour, alpha]}}]
    return writer.write_gltf(tmp_path / f"{name}.gltf")


def test_blended_surfaces_are_drawn_back_to_front(gl, no_gl_errors, tmp_path):
    """Two half-transparent quads over an opaque one, listed nearest first: the image is the
    back-to-front composite (red over blue over grey) whatever the order in the scene."""
    back = SceneObject("back", primitive="box", primitive_args={"size": (4.0, 4.0, 0.1)},
                       transform=Transform(translation=(0.5, 0.5, -0.6)), material=Material(albedo_color=(0.5, 0.5, 0.5)))
    red = model(blended_quad(tmp_path, "red", (1.0, 0.0, 0.0), 0.5), Transform(translation=(0.0, 0.0, 0.2)))
    blue = model(blended_quad(tmp_path, "blue", (0.0, 0.0, 1.0), 0.5), Transform(translation=(0.25, 0.25, -0.2)))
    from test_models_gl import pixel_of

    for order in ((red, blue, back), (back, blue, red)):
        scene = Scene(path=None, camera=FRONT, sun=None, ambient=Ambient(intensity=0.0), objects=list(order))
        image = render(gl, scene, UNLIT, SIZE).astype(float)
        y, x = pixel_of((0.6, 0.6, 0.2), SIZE, FRONT)  # where all three overlap
        grey = np.array([0.5, 0.5, 0.5])
        expected = 0.5 * np.array([1.0, 0.0, 0.0]) + 0.5 * (0.5 * np.array([0.0, 0.0, 1.0]) + 0.5 * grey)
        assert np.abs(image[y, x] - 255 * expected).max() <= 2, ([o.name for o in order], image[y, x], 255 * expected)


# ---------------------------------------------------------------- double sided, vertex colours, UV sets


def tilted_normal_quad(tmp_path, double_sided: bool) -> "Path":
    writer = quad_writer()
    writer.doc["meshes"][0]["primitives"][0]["material"] = 0
    texel = np.round((np.array([0.6, 0.0, 0.8]) * 0.5 + 0.5) * 255).astype(np.uint8)
    (tmp_path / "n.png").write_bytes(png_bytes(np.tile(texel, (4, 4, 1))))
    writer.doc["images"], writer.doc["textures"] = [{"uri": "n.png"}], [{"source": 0}]
    writer.doc["materials"] = [{"normalTexture": {"index": 0}, "doubleSided": double_sided,
                                "pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0.0}}]
    return writer.write_gltf(tmp_path / f"tilted{double_sided}.gltf")


def test_a_double_sided_back_face_is_lit_on_its_own_side_with_its_bumps(gl, no_gl_errors, tmp_path):
    """Seen from behind (-Z), a double-sided quad whose normal map leans its normal towards +u
    (= +x) on the front: the back side is the same sheet, so there its normal is the front's
    reversed, (-0.6, 0, -0.8). A light from behind and -x lights it by that Lambert term; a
    single-sided quad is not drawn from behind at all."""
    from test_models_gl import pixel_of

    behind = Camera(mode="fixed", position=(0.5, 0.5, -2.0), target=(0.5, 0.5, 0.0), fov_deg=30.0)
    to_light = np.array([-1.0, 0.0, -1.0]) / math.sqrt(2.0)
    settings = RenderSettings(techniques=frozenset({"lighting", "normalmap"}), msaa=0)
    y, x = pixel_of((0.5, 0.5, 0.0), SIZE, behind)
    shown = {}
    for sided in (True, False):
        scene = Scene(path=None, camera=behind, sun=sun_towards(to_light), ambient=Ambient(intensity=0.0),
                      objects=[model(tilted_normal_quad(tmp_path, sided))])
        shown[sided] = render(gl, scene, settings, SIZE)[y, x].astype(float)
    expected = 255 * 0.5 * float(np.dot([-0.6, 0.0, -0.8], to_light))
    assert np.abs(shown[True] - expected).max() <= 1.5, (shown[True], expected)
    assert shown[False][2] > shown[False][0]  # the sky: culled


def test_vertex_colours_multiply_the_base_colour(gl, no_gl_errors, tmp_path):
    from test_models_gl import pixel_of

    writer = quad_writer()
    primitive = writer.doc["meshes"][0]["primitives"][0]
    corners = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 1]], np.float32)
    primitive["attributes"]["COLOR_0"] = writer.accessor(corners, "VEC4")
    primitive["material"] = 0
    writer.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0]}}]
    path = writer.write_gltf(tmp_path / "coloured.gltf")
    image = render(gl, Scene(path=None, camera=FRONT, sun=None, objects=[model(path)]), UNLIT, SIZE).astype(float)
    for u, v in ((0.03, 0.03), (0.97, 0.03), (0.97, 0.97), (0.03, 0.97), (0.6, 0.3)):
        # Interpolated over the triangle the point lies in: (0, 1, 2) below the diagonal, else (0, 2, 3).
        weights = (1 - u, u - v, v, 0.0) if v <= u else (1 - v, 0.0, u, v - u)
        expected = 255 * 0.8 * np.asarray(weights) @ corners[:, :3]
        y, x = pixel_of((u, v, 0.0), SIZE, FRONT)
        assert np.abs(image[y, x] - expected).max() <= 3, ((u, v), image[y, x], expected)


def test_each_map_reads_its_own_uv_set_and_transform(gl, no_gl_errors, tmp_path):
    """The base colour reads TEXCOORD_1 (the quad's UVs halved: its lower-left quarter of the
    image), the emissive map TEXCOORD_0 with a KHR_texture_transform offset of half the image:
    both show as the file says, unlit (no light: base colour plus emission)."""
    from model_files import QUAD_UVS, quadrants
    from test_models_gl import pixel_of

    writer = quad_writer()
    primitive = writer.doc["meshes"][0]["primitives"][0]
    primitive["attributes"]["TEXCOORD_1"] = writer.accessor(QUAD_UVS * np.float32(0.5), "VEC2")
    primitive["material"] = 0
    image = quadrants(16)
    (tmp_path / "q.png").write_bytes(png_bytes(image))
    writer.doc["images"], writer.doc["textures"] = [{"uri": "q.png"}], [{"source": 0}]
    writer.doc["extensionsUsed"] = ["KHR_texture_transform"]
    writer.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 1}}}]
    path = writer.write_gltf(tmp_path / "uv1.gltf")
    settings = RenderSettings(techniques=frozenset({"pbr"}), msaa=0)
    shown = render(gl, Scene(path=None, camera=FRONT, sun=None, objects=[model(path)]), settings, SIZE).astype(float)
    y, x = pixel_of((0.5, 0.5, 0.0), SIZE, FRONT)
    assert np.abs(shown[y, x] - image[0, 0]).max() <= 1  # glTF uv (0..0.5): the image's top-left quadrant
    writer.doc["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1]}, "emissiveFactor": [1, 1, 1],
                                "emissiveTexture": {"index": 0, "extensions": {"KHR_texture_transform": {
                                    "offset": [0.5, 0.0]}}}}]
    path = writer.write_gltf(tmp_path / "shifted.gltf")
    shown = render(gl, Scene(path=None, camera=FRONT, sun=None, objects=[model(path)]), settings, SIZE).astype(float)
    y, x = pixel_of((0.25, 0.75, 0.0), SIZE, FRONT)  # glTF uv (0.25, 0.25) + offset: the top-right quadrant
    assert np.abs(shown[y, x] - image[0, 15]).max() <= 1, shown[y, x]
    assert own_map_uvs(gl, Scene(path=None, camera=FRONT, sun=None, objects=[model(path)])) == [True]


def own_map_uvs(gl, scene) -> list[bool]:
    """Per draw batch of `scene`: whether its material's maps read coordinates of their own."""
    from tessera.gpu_scene import GpuScene

    gpu_scene = GpuScene(gl, scene)
    try:
        return [batch.material.own_map_uvs for batch in gpu_scene.batches]
    finally:
        gpu_scene.release()


def test_thesis_materials_compile_map_uv_out(gl, no_gl_errors):
    """The default scene's materials read every map at the base colour's coordinates, so their
    lit programs compile map_uv's per-map transform out (MAPS_ON_BASE_UV, a llvmpipe cost); the
    transformed emissive map above keeps it (its test fails with it compiled out)."""
    from tessera.assets.bake import default_scene_path
    from tessera.gpu_scene import MaterialVariant
    from tessera.scene.loader import load_scene

    assert not any(own_map_uvs(gl, load_scene(default_scene_path())))
    assert MaterialVariant(own_map_uvs=False).defines() == {"MAPS_ON_BASE_UV": True}
    assert "MAPS_ON_BASE_UV" not in MaterialVariant().defines()


# ---------------------------------------------------------------- the five maps (Done when)


PANEL_CAMERA = Camera(mode="fixed", position=(0.0, 0.0, 3.0), target=(0.0, 0.0, 0.0), fov_deg=40.0)
ALL_ON = RenderSettings(techniques=frozenset({"lighting", "normalmap", "pbr"}), msaa=0)


def panel(gl, path, settings=ALL_ON, size=(160, 160)) -> np.ndarray:
    """The five-map panel, lit by a sun from the upper left front and a grey sky, linear pipeline."""
    scene = Scene(path=None, camera=PANEL_CAMERA, sun=sun_towards((-0.5, 0.6, 1.0), 0.9), ambient=Ambient(intensity=0.4),
                  objects=[model(path)], color_pipeline="linear")
    return render(gl, scene, settings, size).astype(float)


def panel_region(u0, u1, v0, v1, size=(160, 160)) -> tuple[slice, slice]:
    """Pixels of the panel between glTF u0..u1, v0..v1 (v down), a pixel in from each edge."""
    from test_models_gl import pixel_of

    top, left = pixel_of((2 * u0 - 1, 1 - 2 * v0, 0.0), size, PANEL_CAMERA)
    bottom, right = pixel_of((2 * u1 - 1, 1 - 2 * v1, 0.0), size, PANEL_CAMERA)
    return slice(top + 1, bottom - 1), slice(left + 1, right - 1)


def test_the_five_maps_are_each_applied_where_they_are(gl, no_gl_errors, tmp_path):
    """A glTF with base colour, normal, occlusion, emissive and metallic-roughness maps: leaving
    out one map changes the image, and only where that map has its pattern (the ridges and the
    metal-rough halves cover the panel; the occlusion disc and emissive square do not)."""
    from model_files import FIVE_MAPS, five_maps_gltf

    full = panel(gl, five_maps_gltf(tmp_path))
    without = {slot: panel(gl, five_maps_gltf(tmp_path, leave_out=slot)) for slot in FIVE_MAPS}
    whole = panel_region(0.0, 1.0, 0.0, 1.0)
    disc, emissive = panel_region(0.4, 0.6, 0.4, 0.6), panel_region(0.78, 0.97, 0.03, 0.22)
    away = panel_region(0.05, 0.25, 0.75, 0.95)  # bottom left: no disc, no emission
    difference = {slot: np.abs(full - image).max(axis=2) for slot, image in without.items()}
    for slot in ("baseColorTexture", "normalTexture", "metallicRoughnessTexture"):
        assert difference[slot][whole].mean() > 8, slot
    assert difference["occlusionTexture"][disc].mean() > 15 and difference["occlusionTexture"][away].max() <= 1
    assert difference["emissiveTexture"][emissive].mean() > 60 and difference["emissiveTexture"][away].max() <= 1
    assert (full[disc] < without["occlusionTexture"][disc] + 1).all()  # occlusion only darkens
    assert (full[emissive] > without["emissiveTexture"][emissive] - 1).all()  # emission only adds
    # The ridges: within one quadrant, columns alternate bright and dark where the normal map
    # leans to and from the sun; flat, they do not.
    quadrant = panel_region(0.55, 0.95, 0.75, 0.95)
    ridged, flat = full[quadrant].mean(axis=(0, 2)), without["normalTexture"][quadrant].mean(axis=(0, 2))
    assert ridged.std() > 4 * flat.std() + 5, (ridged.std(), flat.std())


def test_techniques_toggle_the_maps_effects(gl, no_gl_errors, tmp_path):
    """`--techniques` without normalmap draws the panel as if it had no normal map; without pbr
    its metalness, roughness, occlusion and emission have no effect (Lambert from the base
    colour), and its base colour texture still shows."""
    from model_files import five_maps_gltf

    path = five_maps_gltf(tmp_path)
    no_normals = ALL_ON.with_changes(techniques=frozenset({"lighting", "pbr"}))
    # (Not exact: a part without a normal map gets the 1x1 stand-in (128, 128, 255), 0.2 degrees
    # off flat, which a sharp highlight shows by a few levels.)
    off = np.abs(panel(gl, path, no_normals) - panel(gl, five_maps_gltf(tmp_path, "normalTexture")))
    assert off.max() <= 6 and off.mean() < 0.5
    no_pbr = ALL_ON.with_changes(techniques=frozenset({"lighting", "normalmap"}))
    classic = panel(gl, path, no_pbr)
    for slot in ("occlusionTexture", "emissiveTexture", "metallicRoughnessTexture"):
        assert np.abs(classic - panel(gl, five_maps_gltf(tmp_path, slot), no_pbr)).max() <= 1, slot
    assert np.abs(classic - panel(gl, path)).max() > 60  # pbr on: another image
    assert np.abs(classic - panel(gl, five_maps_gltf(tmp_path, "baseColorTexture"), no_pbr)).max() > 60


def test_a_real_gltf_shows_its_maps_and_techniques_toggle_them(testdata, tmp_path):
    """Khronos' ClearCoatTest, opened directly on the command line: its label plates are emissive
    (white text plates with pbr on, black without), the spheres of rows 4 and 6 normal-mapped
    (normalmap off changes them, and hardly anything in rows 1-3, which have no normal map)."""
    import subprocess
    import sys

    from PIL import Image

    path = testdata / "gltf" / "ClearCoatTest" / "ClearCoatTest.gltf"

    def rendered(techniques: str) -> np.ndarray:
        out = tmp_path / f"{techniques.replace(',', '_')}.png"
        result = subprocess.run([sys.executable, "-m", "tessera", "render", str(path), "--size", "320x180",
                                 "--msaa", "0", "--techniques", techniques, "--out", str(out)],
                                capture_output=True, text=True, timeout=180)
        assert result.returncode == 0, result.stderr
        return np.asarray(Image.open(out).convert("RGB"), float)

    everything = rendered("lighting,shadows,normalmap,pbr")
    no_pbr = rendered("lighting,shadows,normalmap")
    no_normals = rendered("lighting,shadows,pbr")
    labels = (slice(40, 130), slice(105, 152))  # the plates left of the spheres at 320x180
    white_then_black = (everything[labels].min(axis=2) > 180) & (no_pbr[labels].max(axis=2) < 60)
    assert white_then_black.sum() > 150, white_then_black.sum()
    changed = np.abs(everything - no_normals).max(axis=2) > 2
    mapped, plain = (slice(90, 112), slice(150, 185)), (slice(40, 88), slice(150, 185))  # rows 4-5, rows 1-3
    assert changed[mapped].mean() > 0.05 and changed[plain].mean() < 0.02, (changed[mapped].mean(),
                                                                             changed[plain].mean())


# ---------------------------------------------------------------- goldens per material feature


def spheres_scene() -> Scene:
    """Spheres of metalness 0 (front row) and 1 (back row), roughness 0.1 .. 1 left to right,
    the base colour a warm gold: the metallic-roughness plane at a glance."""
    objects = [SceneObject("floor", primitive="plane", primitive_args={"size": 8.0},
                           material=Material(albedo_color=(0.5, 0.5, 0.5), shading="metallic_roughness", roughness=0.9))]
    for row, metallic in enumerate((0.0, 1.0)):
        for column, roughness in enumerate((0.1, 0.3, 0.5, 0.75, 1.0)):
            objects.append(SceneObject(f"ball{row}{column}", primitive="sphere",
                                       primitive_args={"radius": 0.3, "segments": 48, "rings": 24},
                                       transform=Transform(translation=(-1.4 + 0.7 * column, 0.3, 0.4 - 0.8 * row)),
                                       material=pbr_material((1.0, 0.78, 0.34), metallic, roughness)))
    camera = Camera(mode="fixed", position=(0.0, 1.6, 3.0), target=(0.0, 0.25, -0.1), fov_deg=42.0)
    return Scene(path=None, camera=camera, sun=DirectionalLight(direction=(-0.3, -0.8, -0.6)),
                 ambient=Ambient(intensity=0.25), objects=objects, color_pipeline="linear")


def alpha_scene(tmp_path) -> Scene:
    """A MASK ramp cut at 0.5, two BLEND quads over it, a double-sided quad seen from behind."""
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 6.0}, material=Material(albedo_color=(0.7,) * 3))
    mask = model(alpha_ramp_quad(tmp_path, "MASK", 0.5, factor=(0.9, 0.9, 0.3, 1.0)), Transform(translation=(-1.3, 0.2, 0.0)))
    red = model(blended_quad(tmp_path, "red", (1.0, 0.1, 0.1), 0.5), Transform(translation=(-0.2, 0.3, 0.3)))
    blue = model(blended_quad(tmp_path, "blue", (0.1, 0.2, 1.0), 0.5), Transform(translation=(0.1, 0.5, -0.1)))
    back = model(tilted_normal_quad(tmp_path, True), Transform(translation=(1.7, 0.2, 0.0), rotation_deg=(0.0, 180.0, 0.0)))
    camera = Camera(mode="fixed", position=(0.0, 1.4, 3.2), target=(0.1, 0.6, 0.0), fov_deg=45.0)
    return Scene(path=None, camera=camera, sun=DirectionalLight(direction=(-0.4, -1.0, -0.5)),
                 ambient=Ambient(intensity=0.3), objects=[floor, mask, red, blue, back], color_pipeline="linear")


def golden_scene(case, testdata, tmp_path) -> Scene:
    from model_files import five_maps_gltf

    from tessera.assets.model_scene import open_scene

    if case == "pbr-spheres":
        return spheres_scene()
    if case == "pbr-alpha":
        return alpha_scene(tmp_path)
    if case == "pbr-five-maps":
        return Scene(path=None, camera=PANEL_CAMERA, sun=sun_towards((-0.5, 0.6, 1.0), 0.9),
                     ambient=Ambient(intensity=0.4), objects=[model(five_maps_gltf(tmp_path))], color_pipeline="linear")
    if case == "pbr-clearcoat":
        return open_scene(testdata / "gltf" / "ClearCoatTest" / "ClearCoatTest.gltf")
    if case == "pbr-box-textured":
        return open_scene(testdata / "gltf" / "BoxTextured.glb")
    raise AssertionError(case)


@pytest.mark.parametrize("case", ["pbr-spheres", "pbr-alpha", "pbr-five-maps", "pbr-clearcoat", "pbr-box-textured"])
def test_pbr_golden(gl, no_gl_errors, golden, testdata, tmp_path, case):
    """Every technique on (the default settings: pbr, shadows, AO, ...), 4x MSAA."""
    golden(case, render(gl, golden_scene(case, testdata, tmp_path), RenderSettings(), (160, 90)))
