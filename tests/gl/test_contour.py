"""The contour LOD (`--lod contour`): tessellated, displaced geometry where the camera sees the
surface at a grazing angle, the parallax march from a flat shell elsewhere, in one draw; and the
silhouette LOD (`--lod silhouette`): the march from a hull at the field's top, clipped per pixel.
Their silhouettes must be the displaced geometry's, the seams between their patches closed, and
what the march draws must occlude and be occluded as the displaced surface would."""

import math

import numpy as np
import pytest
from PIL import Image
from pyglm import glm

from scenes import render
from tessera.passes.frame import CameraView
from tessera.renderer import RenderSettings
from tessera.scene.scene import Camera, Material, Scene, SceneObject, Transform

UNLIT = frozenset({"displacement"})
RED = (1.0, 0.0, 0.0)


def covered(image: np.ndarray) -> np.ndarray:
    """Pixels of the (unlit, pure red) object rather than the sky."""
    return (image[..., 0] > 150) & (image[..., 2] < 60)


def write_maps(tmp_path, name: str, height: np.ndarray) -> Material:
    Image.fromarray((np.clip(height, 0.0, 1.0) * 65535).round().astype(np.uint16)).save(tmp_path / f"{name}.png")
    Image.fromarray(np.full((8, 8, 3), 255, np.uint8)).save(tmp_path / "white.png")
    return Material(albedo=tmp_path / "white.png", albedo_color=RED, height=tmp_path / f"{name}.png", displacement=0.1)


# --- the silhouette of a displaced box seen edge-on ---------------------------------------------

BOX = (1.0, 0.5, 1.0)
BOX_TOP = 0.5 * BOX[1]
RIDGES = 3  # ridges along x across the top, from front to back, their crests rising and falling along x
EDGE_ON = Camera(mode="fixed", position=(0.0, BOX_TOP + 0.01, 2.2), target=(0.0, BOX_TOP + 0.01, 0.0), fov_deg=40.0)
SIZE = (240, 135)


def ridge_height(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Zero at the face's front and back borders (v = 0, 1): the silhouette is where the view
    ray grazes a crest, never an open border whose crest would face away from the camera."""
    return (0.5 - 0.5 * np.cos(2.0 * np.pi * RIDGES * v)) * (0.6 + 0.4 * np.sin(2.0 * np.pi * 2.0 * u))


def exact_top_silhouette(displacement: float) -> np.ndarray:
    """Per pixel column, the image row (continuous, 0 at the top) of the displaced top face's
    silhouette: its surface sampled densely, projected exactly as the renderer projects, the
    highest point over each column's centre kept."""
    view = CameraView.look_at(glm.vec3(EDGE_ON.position), glm.vec3(EDGE_ON.target), EDGE_ON.fov_deg,
                              SIZE[0] / SIZE[1], 0.05, 50.0)
    m = np.array(view.view_proj.to_list(), dtype=np.float64)  # column-major rows = columns
    u, v = np.meshgrid(np.linspace(0.0, 1.0, 4001), np.linspace(0.0, 1.0, 201))
    x = -0.5 * BOX[0] + u * BOX[0]
    z = 0.5 * BOX[2] - v * BOX[2]  # the top face's v runs along -z (primitives.box)
    y = BOX_TOP + displacement * ridge_height(u, v)
    points = np.stack([x, y, z, np.ones_like(x)], axis=-1).reshape(-1, 4)
    clip = points @ m
    ndc = clip[:, :2] / clip[:, 3:4]
    column = (ndc[:, 0] + 1.0) * 0.5 * SIZE[0]
    row = (1.0 - ndc[:, 1]) * 0.5 * SIZE[1]
    top = np.full(SIZE[0], np.inf)
    nearest = np.floor(column).astype(int)
    near_centre = np.abs(column - (nearest + 0.5)) < 0.05
    np.minimum.at(top, nearest[near_centre & (nearest >= 0) & (nearest < SIZE[0])],
                  row[near_centre & (nearest >= 0) & (nearest < SIZE[0])])
    return top


def rendered_top_silhouette(image: np.ndarray) -> np.ndarray:
    """Per column, the centre row of its first covered pixel (inf where none): the silhouette
    lies between that pixel's centre and the one above."""
    mask = covered(image)
    first = np.where(mask.any(axis=0), mask.argmax(axis=0), -1)
    return np.where(first >= 0, first + 0.5, np.inf)


def box_scene(tmp_path) -> Scene:
    texel = (np.arange(256) + 0.5) / 256
    height = ridge_height(texel[None, :], 1.0 - texel[:, None])  # row 0 is the image's top, v = 1 (image_uv.glsl)
    material = write_maps(tmp_path, "ridges", height)
    return Scene(path=None, camera=EDGE_ON, sun=None,
                 objects=[SceneObject("box", primitive="box", primitive_args={"size": BOX}, material=material)])


def silhouette_error(gl, tmp_path, lod: str) -> np.ndarray:
    image = render(gl, box_scene(tmp_path), RenderSettings(techniques=UNLIT, lod=lod, msaa=0), size=SIZE)
    expected, actual = exact_top_silhouette(0.1), rendered_top_silhouette(image)
    inside = np.isfinite(expected)
    inside[:3] = inside[-3:] = False
    assert inside.sum() > 100, "the box must span the picture"
    return np.abs(np.where(np.isfinite(actual), actual, 0.0) - expected)[inside]


def test_the_edge_on_check_tells_the_parallax_shell_from_the_geometry(gl, no_gl_errors, tmp_path):
    """The same check fails for parallax, whose silhouette is its shell's (the crests rise up
    to 8 px above the face here): the test can see what it claims to."""
    error = silhouette_error(gl, tmp_path, "parallax")
    assert error.max() > 3.0, f"parallax within {error.max():.2f} px"


def test_the_march_clipped_in_a_hull_draws_the_edge_on_box_to_the_pixel(gl, no_gl_errors, tmp_path):
    """The ridged top face seen edge-on. `silhouette` tessellates nothing, and contour (at any
    pixels per edge; 32 is what `--lod auto` picks on llvmpipe, passes/lod_table.json) draws its
    edge-on patches as `silhouette` does (tess_lod.glsl contour_hull_patch): their silhouette
    is the march's, clipped where the ray leaves the slab. The camera here is inside the top
    face's slab (0.01 above the face, the crests 0.1 high), so every ray to the crests enters
    the slab through its side: the patch's walls at the open border must catch them. A pixel is
    covered when its centre's ray meets the surface, so its centre lies up to a pixel below an
    exact edge by construction; the height map's texels and mip add a tenth. Measured: median
    0.52, max 1.08 px for each (before the hulls, contour's own tessellation: 0.52 / 0.99 at
    2 px per edge, 2.04 / 8.95 at 32; without the walls 4.5 / 9.8)."""
    for lod in ("silhouette", "contour", "contour:32", "contour:64"):
        error = silhouette_error(gl, tmp_path, lod)
        assert error.max() <= 1.1, f"{lod}: silhouette off by up to {error.max():.2f} px (median {np.median(error):.2f})"
        assert np.median(error) <= 0.6, f"{lod}: median {np.median(error):.2f} px"


def test_the_silhouette_lod_leaves_no_hole_under_the_edge_on_silhouette(gl, no_gl_errors, tmp_path):
    """Below the silhouette every column must stay covered down to the front face: a ray that
    the march wrongly discards (passing between two faces' hulls at the box's edge) shows the
    sky there, which the first-covered-pixel check above cannot see."""
    expected = exact_top_silhouette(0.1)
    columns = np.nonzero(np.isfinite(expected))[0][3:-3]
    for lod in ("silhouette", "contour:32"):
        mask = covered(render(gl, box_scene(tmp_path), RenderSettings(techniques=UNLIT, lod=lod, msaa=0), size=SIZE))
        holes = sum(int((~mask[int(np.ceil(expected[c])) + 1:int(mask[:, c].nonzero()[0].max()), c]).sum()) for c in columns)
        assert holes == 0, f"{lod}: {holes} sky pixels below the silhouette"


def test_the_silhouette_march_writes_the_depth_of_its_hit(gl, no_gl_errors, tmp_path):
    """A plain green block stands on a displaced floor whose field is low everywhere but one
    ridge: the floor's hull lies at the ridge's height, above the block's top, and the surface
    beside the block at the slab's bottom. The block must show in full from above: were the
    hull's depth kept, the floor would cover it."""
    height = np.zeros((64, 64))
    height[:, 60:] = 1.0  # one ridge along the floor's far edge: the field's top, where the hull lies
    floor = write_maps(tmp_path, "ridge", height)
    green = Material(albedo=tmp_path / "white.png", albedo_color=(0.0, 1.0, 0.0))
    camera = Camera(mode="fixed", position=(0.0, 2.0, 1.2), target=(0.0, 0.0, 0.0), fov_deg=40.0)
    scene = Scene(path=None, camera=camera, sun=None, objects=[
        SceneObject("floor", primitive="plane", primitive_args={"size": 2.0}, material=floor),
        SceneObject("block", primitive="box", primitive_args={"size": (0.4, 0.05, 0.4)}, material=green,
                    transform=Transform(translation=(0.0, 0.025, 0.0)))])
    size = (160, 120)
    shown = {}
    for name, techniques in (("flat", frozenset()), ("silhouette", UNLIT)):  # flat: no displacement, the reference
        image = render(gl, scene, RenderSettings(techniques=techniques, lod="silhouette", msaa=0), size=size)
        shown[name] = int(((image[..., 1] > 150) & (image[..., 0] < 60)).sum())
    assert shown["flat"] > 500, shown
    assert abs(shown["silhouette"] - shown["flat"]) <= 0.02 * shown["flat"], shown


# --- seams between the two methods ---------------------------------------------------------------

def test_no_crack_opens_between_tessellated_and_marched_patches(gl, no_gl_errors, tmp_path):
    """A bumpy sphere (a closed surface) close up: its rim is seen at grazing angles and
    tessellated, its middle faces the camera and is drawn flat at the shell; rings of patches
    in between change from one to the other. Nothing behind it but the sky: a crack along any
    seam shows the sky through the sphere."""
    y, x = np.mgrid[0:256, 0:256] / 256.0
    bumps = 0.5 + 0.5 * np.sin(2.0 * np.pi * 8.0 * x) * np.sin(2.0 * np.pi * 4.0 * y)
    material = write_maps(tmp_path, "bumps", bumps)
    camera = Camera(mode="fixed", position=(0.3, 0.4, 2.4), target=(0.0, 0.0, 0.0), fov_deg=45.0)
    scene = Scene(path=None, camera=camera, sun=None, objects=[
        SceneObject("ball", primitive="sphere", primitive_args={"radius": 0.8, "segments": 24, "rings": 12},
                    material=material, transform=Transform(rotation_deg=(20.0, 35.0, 0.0)))])
    size = (240, 160)
    for lod in ("contour", "contour:8", "contour:48", "parallax", "silhouette", "fixed:8"):
        mask = covered(render(gl, scene, RenderSettings(techniques=UNLIT, lod=lod, msaa=0), size=size))
        rows = np.nonzero(mask.sum(axis=1) > 0.5 * mask.sum(axis=1).max())[0]  # the sphere's wide middle band
        holes = 0
        for r in rows:
            columns = np.nonzero(mask[r])[0]
            holes += int((~mask[r, columns[0] + 3:columns[-1] - 2]).sum())
        assert holes == 0, f"{lod}: {holes} sky pixels inside the sphere"


# --- `--lod auto` says what it chose ----------------------------------------------------------------

def test_render_says_which_lod_auto_chose_and_why(gl, tmp_path):
    import subprocess
    import sys

    from tessera.passes.lod_choice import choose

    expected = choose(gl.caps.renderer, gl.caps.software)
    out = tmp_path / "auto.png"
    done = subprocess.run([sys.executable, "-m", "tessera", "render", "--size", "32x18", "--out", str(out)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"lod {expected.lod}" in done.stdout and f"({expected.describe()})" in done.stdout, done.stdout
