"""The tesslevel and tbn views say what displacement does under every LOD policy (issue 13 §4):
tesslevel colours the work -- triangles per patch, march lookups per pixel -- on one scale, and
tbn draws the frame of the surface shown (a parallax hit's too) at a density that stays readable."""

import math

import numpy as np
import pytest
from PIL import Image

from scenes import courtyard, render, write_textures
from tessera.passes.displacement import TESSLEVEL_SCALE_MAX, tesslevel_legend, triangles_per_patch
from tessera.renderer import RenderSettings
from tessera.scene.scene import Camera, Material, Scene, SceneObject

UNLIT = frozenset({"displacement"})


def heat(count: float) -> np.ndarray:
    """common/debug_colors.glsl's heat() at u_view_max_count = TESSLEVEL_SCALE_MAX, in 0..255."""
    x = min(max(math.log2(max(count, 1.0)) / math.log2(TESSLEVEL_SCALE_MAX), 0.0), 1.0)
    rgb = np.clip([2.0 * x - 0.5, 1.5 - abs(2.0 * x - 1.0) * 1.5, 1.5 - 2.0 * x], 0.0, 1.0)
    return rgb * 255.0


SCALE = np.array([heat(2.0 ** (e / 8.0)) for e in range(8 * 12 + 1)])  # the ramp, 8 entries per doubling


def counts_of(pixels: np.ndarray) -> np.ndarray:
    """Each pixel's count, read back from its colour by the nearest entry of the ramp."""
    distances = np.linalg.norm(pixels.reshape(-1, 1, 3).astype(float) - SCALE[None], axis=2)
    return 2.0 ** (distances.argmin(axis=1) / 8.0)


def brick_plane(tmp_path, camera: Camera, height: str = "height") -> Scene:
    """A 4 m floor of displaced bricks; `height="waves"`: a smooth height field instead, mostly
    below the slab's top, where the march has to walk down to it (on bricks, at the top, it
    stops at its first lookup)."""
    textures = write_textures(tmp_path)
    if height == "waves":
        y, x = np.mgrid[0:128, 0:128] * (2.0 * np.pi / 128)
        Image.fromarray((((np.sin(x) * np.sin(y)) * 0.4 + 0.4) * 65535).round().astype(np.uint16)).save(tmp_path / "waves.png")
        textures["waves"] = tmp_path / "waves.png"
    material = Material(albedo=textures["albedo"], height=textures[height], displacement=0.08, tiling=(2.0, 2.0))
    return Scene(path=None, camera=camera, sun=None,
                 objects=[SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2}, material=material)])


STEEP = Camera(mode="fixed", position=(0.0, 3.0, 0.3), target=(0.0, 0.0, 0.0), fov_deg=40.0)
GRAZING = Camera(mode="fixed", position=(0.0, 0.45, 2.4), target=(0.0, 0.0, -0.4), fov_deg=40.0)


def test_tesslevel_under_parallax_counts_the_march_s_lookups(gl, no_gl_errors, tmp_path):
    """Seen from above the ray crosses the height slab within a texel or two: 1-3 lookups. At a
    grazing angle it crosses many texels: the march takes more lookups, and the view must show
    it (it was uniform blue, level 1, whatever the march did)."""
    size = (160, 90)
    settings = RenderSettings(techniques=UNLIT, view="tesslevel", lod="parallax", msaa=0)
    steep = render(gl, brick_plane(tmp_path, STEEP, "waves"), settings, size=size)
    grazing = render(gl, brick_plane(tmp_path, GRAZING, "waves"), settings, size=size)
    floor = (slice(50, 90), slice(20, 140))  # the plane fills the lower half in both views
    steep_counts, grazing_counts = counts_of(steep[floor]), counts_of(grazing[floor])
    assert np.median(steep_counts) <= 3.0, np.percentile(steep_counts, [5, 50, 95])
    assert np.median(grazing_counts) >= 2.5 * np.median(steep_counts), (np.median(steep_counts), np.median(grazing_counts))
    assert grazing_counts.max() >= 8.0
    assert grazing_counts.std() > 1.0, "the march's work varies over the bricks and with the distance"


@pytest.mark.parametrize("level", [2, 8])
def test_tesslevel_colours_a_tessellated_patch_by_its_triangles(gl, no_gl_errors, tmp_path, level):
    """fixed:N gives every patch N^2-ish triangles (triangles_per_patch): that count's colour on
    the one scale, the same scale the march's lookups use."""
    settings = RenderSettings(techniques=UNLIT, view="tesslevel", lod=f"fixed:{level}", msaa=0)
    image = render(gl, brick_plane(tmp_path, STEEP), settings, size=(160, 90))
    centre = image[30:60, 50:110].reshape(-1, 3).astype(float)
    expected = heat(triangles_per_patch(level))
    assert np.abs(centre - expected).max() <= 2.0, (centre.mean(axis=0), expected)


def test_the_tesslevel_legend_names_the_scale_s_colours():
    """The HUD's legend says which count each colour stands for: its counts are where the ramp
    is pure blue, cyan-ish, green-ish, orange and red."""
    legend = tesslevel_legend()
    entries = dict(part.split() for part in legend.split(" (")[0].rstrip("+").split(", "))
    assert list(entries) == ["blue", "cyan", "green", "orange", "red"]
    dominant = {"blue": (0, 0, 255), "cyan": (0, 191, 255), "green": (128, 255, 128), "orange": (255, 191, 0), "red": (255, 0, 0)}
    for colour, count in entries.items():
        assert np.abs(heat(int(count)) - dominant[colour]).max() < 1.0, (colour, count, heat(int(count)))
    assert "triangles per patch" in legend and "march lookups per pixel" in legend


def line_mask(gl, scene, lod: str, size, covered: bool = False):
    """Where the tbn view's lines are: the pixels it changed over the lit image (and, with
    `covered`, where the lit image shows the scene rather than the sky)."""
    settings = RenderSettings(techniques=UNLIT, lod=lod, msaa=0)
    lit = render(gl, scene, settings, size=size).astype(int)
    tbn = render(gl, scene, settings.with_changes(view="tbn"), size=size).astype(int)
    lines = np.abs(tbn - lit).max(axis=2) > 40
    return (lines, np.abs(lit - lit[0, 0]).max(axis=2) > 0) if covered else lines


def grown(mask: np.ndarray, pixels: int) -> np.ndarray:
    out = np.zeros_like(mask)
    for dy in range(-pixels, pixels + 1):
        for dx in range(-pixels, pixels + 1):
            out |= np.roll(np.roll(mask, dy, 0), dx, 1)
    return out


def test_tbn_under_parallax_draws_frames_on_the_floor(gl, no_gl_errors, tmp_path):
    """Under parallax the displaced floor is two triangles drawn as a shell: there were no lines
    on it at all. A frame in each cell of the lattice over it now."""
    size = (240, 135)
    mask = line_mask(gl, brick_plane(tmp_path, GRAZING), "parallax", size)
    floor = mask[80:135, 10:230]
    cells = floor.reshape(floor.shape[0] // 11, 11, floor.shape[1] // 11, 11).any(axis=(1, 3))  # 9 px cells
    assert cells.mean() > 0.6, f"lines in {cells.mean():.0%} of the floor's 11 px cells"


def test_tbn_under_fine_tessellation_is_not_a_carpet(gl, no_gl_errors, tmp_path):
    """screen:2 makes triangles 2 px wide; one frame per triangle covered the floor with lines.
    One frame per lattice cell keeps the lines to a small share of the picture at any LOD."""
    size = (240, 135)
    scene = brick_plane(tmp_path, GRAZING)
    shares = {lod: line_mask(gl, scene, lod, size)[40:].mean() for lod in ("screen:2", "fixed:1", "parallax")}
    assert all(0.01 < share < 0.12 for share in shares.values()), shares
    assert max(shares.values()) < 2.0 * min(shares.values()), f"the density depends on the LOD: {shares}"


def test_tbn_frames_under_parallax_sit_where_tessellation_puts_them(gl, no_gl_errors, tmp_path):
    """A 2 m plane displaced to a ramp (height rising along u, times 1 m): the surface is tilted
    by 27 degrees and up to 0.5 m off the parallax shell. The frame at a cell's centre must be
    the displaced surface's -- under parallax at the hit, tilted as the ramp is -- as
    tessellation draws it: 99 % of the line pixels agree within a pixel. The shell's own frames
    (the rasterized point's, before the march) agree for 82 % only."""
    ramp = np.broadcast_to((np.arange(256) + 0.5) / 256, (256, 256))
    Image.fromarray((ramp * 65535).round().astype(np.uint16)).save(tmp_path / "ramp.png")
    Image.fromarray(np.full((8, 8, 3), 128, np.uint8)).save(tmp_path / "grey.png")
    material = Material(albedo=tmp_path / "grey.png", height=tmp_path / "ramp.png", displacement=1.0)
    camera = Camera(mode="fixed", position=(0.0, 1.2, 2.6), target=(0.0, 0.0, -0.3), fov_deg=40.0)
    scene = Scene(path=None, camera=camera, sun=None,
                  objects=[SceneObject("plane", primitive="plane", primitive_args={"size": 2.0, "divisions": 2}, material=material)])
    size = (240, 160)
    tessellated, tessellated_covers = line_mask(gl, scene, "fixed:8", size, covered=True)
    parallax, parallax_covers = line_mask(gl, scene, "parallax", size, covered=True)
    # Compared where both draw the plane (parallax keeps the shell's silhouette), 3 px inside.
    inside = ~grown(~(tessellated_covers & parallax_covers), 3)
    lines = parallax & inside
    agreement = (lines & grown(tessellated, 1)).sum() / max(lines.sum(), 1)
    assert lines.sum() > 200
    assert agreement > 0.93, f"{agreement:.0%} of parallax's line pixels within 1 px of tessellation's"


def test_the_tbn_view_draws_on_the_courtyard_under_every_lod(gl, no_gl_errors, tmp_path):
    scene = courtyard(write_textures(tmp_path))
    for lod in ("parallax", "seed", "screen:4"):
        settings = RenderSettings(lod=lod, msaa=0)
        lit = render(gl, scene, settings, size=(160, 90)).astype(int)
        tbn = render(gl, scene, settings.with_changes(view="tbn"), size=(160, 90)).astype(int)
        share = (np.abs(tbn - lit).max(axis=2) > 40).mean()
        assert 0.01 < share < 0.15, (lod, share)


@pytest.mark.parametrize("view, legend", [("tesslevel", True), ("lit", False)])
def test_the_hud_prints_the_tesslevel_legend_in_that_view_only(gl, monkeypatch, view, legend):
    import tessera.passes.text as text
    from tessera.assets.bake import default_scene_path
    from tessera.scene.loader import load_scene

    shown = []
    real = text.hud_lines
    monkeypatch.setattr(text, "hud_lines", lambda *a, **k: shown.append(real(*a, **k)) or shown[-1])
    scene = load_scene(default_scene_path())  # it has the font
    scene.objects = scene.objects[:1]
    render(gl, scene, RenderSettings(techniques=frozenset({"text", "displacement"}), view=view, msaa=0), size=(64, 36))
    assert shown
    assert (tesslevel_legend() in [line.text for line in shown[-1]]) == legend, shown[-1]
