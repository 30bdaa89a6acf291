"""Parallax displacement (`--lod parallax`): the per-pixel march must put each pixel where the
displaced surface is, shade it with that surface's normals, and not shadow it with its own shell."""

import math

import numpy as np
import pytest
from PIL import Image

from scenes import courtyard, render, write_textures
from tessera.bench.quality import psnr
from tessera.gl.targets import OffscreenTarget
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject

OBLIQUE = Camera(mode="fixed", position=(0.0, 1.2, 2.6), target=(0.0, 0.0, -0.3), fov_deg=40.0)


def checker_plane(tmp_path, height: np.ndarray, displacement: float, name: str) -> Scene:
    """A 4 m plane with a fine checker albedo and the given 16-bit height map (one repeat)."""
    checker = (np.indices((64, 64)).sum(axis=0) // 4 % 2 * 200 + 30).astype(np.uint8)
    Image.fromarray(np.stack([checker] * 3, axis=2)).save(tmp_path / "checker.png")
    Image.fromarray((height * 65535).round().astype(np.uint16)).save(tmp_path / f"{name}.png")
    material = Material(albedo=tmp_path / "checker.png", height=tmp_path / f"{name}.png", displacement=displacement)
    return Scene(path=None, camera=OBLIQUE, sun=None,
                 objects=[SceneObject("plane", primitive="plane", primitive_args={"size": 4.0, "divisions": 2}, material=material)])


@pytest.mark.parametrize("displacement", [0.6, -0.6])
def test_on_a_height_ramp_parallax_shows_exactly_the_displaced_surface(gl, no_gl_errors, tmp_path, displacement):
    # Height rising linearly along u, 0 to 1 over the plane, times +-0.6 m: a tilted plane, which
    # tessellation reproduces exactly, and on which the march's secant step is exact too. The
    # parallax shell lies flat at the mean height (+-0.3 m); the march must find the tilted
    # surface under and above it, which moves the checker by up to ~10 px at this angle.
    ramp = np.broadcast_to((np.arange(256) + 0.5) / 256, (256, 256))
    scene = checker_plane(tmp_path, ramp, displacement, "ramp")
    unlit = frozenset({"displacement"})
    size = (240, 160)
    displaced = render(gl, scene, RenderSettings(techniques=unlit, lod="fixed:8", msaa=0), size=size).astype(int)
    parallax = render(gl, scene, RenderSettings(techniques=unlit, lod="parallax", msaa=0), size=size).astype(int)
    flat = render(gl, scene, RenderSettings(techniques=frozenset(), msaa=0), size=size).astype(int)
    shell = render(gl, checker_plane(tmp_path, np.full((8, 8), 0.5), displacement, "half"),
                   RenderSettings(techniques=unlit, lod="fixed:1", msaa=0), size=size).astype(int)  # no march
    inside = (slice(80, 150), slice(45, 195))  # away from the silhouettes (parallax keeps the shell's) and the wrap
    error = np.abs(parallax[inside] - displaced[inside]).max(axis=2)
    assert (error > 40).mean() < 0.01, f"{(error > 40).mean():.2%} of pixels show the wrong checker square"
    assert np.abs(parallax[inside] - displaced[inside]).mean() < 2.5
    for other, what in ((flat, "flat plane"), (shell, "shell")):
        assert np.abs(other[inside] - displaced[inside]).mean() > 15.0, f"the test cannot tell parallax from a {what}"


def sub_pixel_truth(gl, scene, settings, size):
    renderer = Renderer(gl, scene, settings.with_changes(lod="screen:1", shadow_lod=None, normals="gs"), mesh_subdivision=2)
    target = OffscreenTarget(gl.ctx, size, settings.msaa)
    try:
        renderer.render(target.fbo, target.size, 0.0)
        return target.read_rgb()
    finally:
        target.release()
        renderer.release()


def test_parallax_bricks_come_closer_to_the_sub_pixel_truth_than_coarse_tessellation(gl, no_gl_errors, tmp_path):
    """Against the quality benchmark's ground truth (every edge <= 1 px), parallax on the bare
    mesh must beat tessellation at 16 px per edge and the mesh displaced at its vertices only."""
    scene = courtyard(write_textures(tmp_path))
    settings = RenderSettings(techniques=frozenset({"displacement", "lighting", "shadows", "normalmap"}))
    size = (320, 180)
    truth = sub_pixel_truth(gl, scene, settings, size)
    scores = {lod: psnr(render(gl, scene, settings.with_changes(lod=lod), size=size), truth)
              for lod in ("parallax", "screen:16", "fixed:1")}
    assert scores["parallax"] > scores["screen:16"] + 1.0, scores
    assert scores["parallax"] > scores["fixed:1"] + 1.0, scores


def test_the_shell_does_not_shadow_the_surface_under_it(gl, no_gl_errors, tmp_path):
    """The shadow pass draws parallax surfaces as their shells, up to one displacement above the
    surface each pixel shows; the lookup's bias covers that height. A floor alone under a low sun
    must look the same with shadows on as off (it fails without the bias: the shell shadows
    nearly all of it)."""
    textures = write_textures(tmp_path)
    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2},
                        material=Material(albedo=textures["albedo"], height=textures["height"], displacement=0.08, tiling=(2.0, 2.0)))
    sun = DirectionalLight(direction=(-0.8, -0.45, -0.4))
    scene = Scene(path=None, camera=OBLIQUE, ambient=Ambient(intensity=0.25), sun=sun, objects=[floor])
    lit = frozenset({"displacement", "lighting"})
    size = (240, 160)
    without = render(gl, scene, RenderSettings(techniques=lit, lod="parallax"), size=size).astype(int)
    with_shadows = render(gl, scene, RenderSettings(techniques=lit | {"shadows"}, lod="parallax"), size=size).astype(int)
    darker = (without - with_shadows).max(axis=2) > 12
    assert darker.mean() < 0.005, f"{darker.mean():.2%} of the floor shadowed by its own shell"


@pytest.mark.parametrize("view", ["wireframe", "tesslevel", "normals", "shadowmap", "tbn"])
def test_every_debug_view_draws_with_parallax(gl, no_gl_errors, tmp_path, view):
    scene = courtyard(write_textures(tmp_path))
    image = render(gl, scene, RenderSettings(view=view, lod="parallax"))
    assert image.std() > 5.0, f"{view}: a blank image"



def flag_floor(tmp_path, displacement: float = 0.04, camera: Camera | None = None) -> Scene:
    """Flags 32 texels wide with sharp 3-texel mortar grooves (height 0, albedo 40) between them
    (height 1, a noisy albedo around 190), tiled twice over a 4 m plane."""
    cells = np.arange(256) % 32 < 3
    mortar = cells[:, None] | cells[None, :]
    rng = np.random.default_rng(1)
    albedo = np.where(mortar, 40, 190 + rng.integers(-25, 25, (256, 256))).astype(np.uint8)
    Image.fromarray(np.stack([albedo] * 3, axis=2)).save(tmp_path / "flags.png")
    Image.fromarray(np.where(mortar, 0, 65535).astype(np.uint16)).save(tmp_path / "flags-height.png")
    material = Material(albedo=tmp_path / "flags.png", height=tmp_path / "flags-height.png", displacement=displacement,
                        tiling=(2.0, 2.0))
    camera = camera or Camera(mode="fixed", position=(1.5, 0.7, 1.2), target=(-0.6, 0.0, -0.5), fov_deg=50.0)
    return Scene(path=None, camera=camera, sun=None,
                 objects=[SceneObject("plane", primitive="plane", primitive_args={"size": 4.0, "divisions": 4}, material=material)])


def test_the_albedo_is_filtered_by_the_surface_footprint_not_the_hit_s(gl, no_gl_errors, tmp_path):
    """A parallax hit's uv jumps where a flag's lip hides the mortar behind it. Filtered by those
    jumps (the hit's own derivatives) the albedo blurred to its mean along every lip: 30.6 dB
    against the sub-pixel truth here, unlit; filtered by the rasterized surface's footprint
    (common/surface.glsl sample_map) 32.5 dB. Trilinear maps, as measured: with one mip level
    per lookup (`--texture-filter bilinear`, llvmpipe's default) the render is 31.4 dB against
    this truth, the level's seams adding their own error (benchmarks/README.md, 2026-12-22)."""
    scene = flag_floor(tmp_path)
    settings = RenderSettings(techniques=frozenset({"displacement"}), texture_filter="trilinear")
    size = (320, 180)
    truth = sub_pixel_truth(gl, scene, settings, size)
    score = psnr(render(gl, scene, settings.with_changes(lod="parallax"), size=size), truth)
    assert score > 31.6, f"{score:.2f} dB against the sub-pixel truth"
