"""Relief shadows (`--relief-shadows`) where physics gives the answer, and on bricks.

    .venv/bin/python benchmarks/relief_shadows.py

Two measurements, every variant in one process, llvmpipe, 320x180 (the step) and 240x160 (the
bricks), MSAA off (a pixel is shadowed or not):

1. The step (tests/gl/test_relief_shadows.py's scene and measurement): stripes of height 0.1
   and 0 under a sun at 18.4 degrees, whose shadow reaches exactly 0.3 world units (20.3 px)
   from each step. Per variant: how far the shadow reaches from the step (median and worst
   error over the low stripes of 10 rows) and the share of low-stripe pixels shadowed.
2. Bricks (tests/gl/test_shadow_casters.py's floor: V-grooves, bevels of 50 and 67 degrees),
   the sun along the bed joints at 45 and at 20 degrees: the share of brick tops, of bed joints
   (along the sun) and of head joints (across it) the shadows darken by more than 8/255. The
   classes come from a class texture drawn through the same march (no guessing from colours).

References: `--lod screen:1` (sub-pixel tessellation) with shadows cast by that geometry, as
`bench --quality`'s truth draws them (map 2048, bias 0.0015), and the same with a map that
resolves more of the relief (8192, bias 0.0003: the default bias on a grazing receiver is about
0.1 world units along the light, more than the relief is deep; smaller biases bring acne).
"""

from __future__ import annotations

import math
import statistics
import sys
import tempfile
from pathlib import Path

import numpy as np
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "gl"))

import test_relief_shadows as step_test  # noqa: E402  (the test's scene and measurement)
from scenes import brick_height, relief_floor, render, step_height, write_textures  # noqa: E402

FINE_TRUTH = {"shadow_map_size": 8192, "shadow_bias": 0.0003}
VARIANTS = (  # label, settings
    ("parallax, shells, no relief shadows", {"lod": "parallax", "relief_shadows": "off"}),
    ("parallax, shells + relief shadows", {"lod": "parallax", "relief_shadows": "on"}),
    ("parallax, displaced casters screen:16", {"lod": "parallax", "shadow_casters": "displaced", "relief_shadows": "off"}),
    ("screen:1, shadows as the camera sees (the truth's)", {"lod": "screen:1", "shadow_lod": None}),
    ("screen:1, the same, map 8192, bias 0.0003", {"lod": "screen:1", "shadow_lod": None, **FINE_TRUTH}),
)


def step_row(gl, scene, settings: dict) -> str:
    from tessera.renderer import RenderSettings

    def draw(techniques, **changes):
        return render(gl, scene, RenderSettings(techniques=techniques, msaa=0, **{**settings, **changes}),
                      size=step_test.SIZE).astype(int)

    red = draw(frozenset({"displacement"}), lod="parallax")[..., 0]
    stripes = []
    for row in range(step_test.SIZE[1] // 2 - 20, step_test.SIZE[1] // 2 + 20, 4):
        for start, end in step_test.runs(red[row] > 150):
            high = red[row, start:end] > 176
            stripes += [(row, start + a, start + b) for a, b in step_test.runs(~high) if a > 0 and b < end - start]
    dark = (draw(step_test.LIT) - draw(step_test.SHADOWED)).max(axis=2) > 8
    length, sun_side = step_test.expected_shadow_pixels()
    reaches, shadowed = [], []
    for row, start, end in stripes:
        line = dark[row, start:end][::-sun_side]
        pieces = step_test.runs(line)
        reaches.append(pieces[0][1] if pieces else 0)
        shadowed.append(line.mean())
    errors = [reach - length for reach in reaches]
    worst = max(errors, key=abs)
    return (f"{statistics.median(reaches):.0f} px (exact {length:.1f}) | {worst:+.1f} px | "
            f"{100 * statistics.mean(shadowed):.0f} % (exact {100 * length / statistics.mean(e - s for _, s, e in stripes):.0f} %)")


def brick_classes(folder: Path) -> Path:
    """A texture of the brick map's classes: red 255 on tops (height 1), green 255 in bed joints
    (rows of mortar, along u), blue 255 in head joints (along v), black on the bevels between."""
    size, rows, columns = 128, 4, 2
    height = brick_height(size, rows, columns)
    y, x = np.mgrid[0:size, 0:size] / size
    row = np.floor(y * rows)
    fx = (x * columns + 0.5 * (row % 2)) % 1.0
    fy = (y * rows) % 1.0
    to_head = np.minimum(fx, 1 - fx) * columns * 2  # the edge distances brick_height takes the least of
    to_bed = np.minimum(fy, 1 - fy) * rows
    classes = np.zeros((size, size, 3), np.uint8)
    mortar = height < 0.35
    classes[height >= 0.999, 0] = 255
    classes[mortar & (to_bed < to_head), 1] = 255
    classes[mortar & (to_head < to_bed), 2] = 255
    path = folder / "brick-classes.png"
    Image.fromarray(classes).save(path)
    return path


def brick_floor(textures: dict, albedo: Path, elevation: float):
    from tessera.scene.scene import Ambient, Camera, DirectionalLight, Material, Scene, SceneObject

    floor = SceneObject("floor", primitive="plane", primitive_args={"size": 4.0, "divisions": 2},
                        material=Material(albedo=albedo, height=textures["height"], displacement=0.08, tiling=(1.9, 1.9)))
    camera = Camera(mode="fixed", position=(0.0, 6.0, 0.01), target=(0.0, 0.0, 0.0), fov_deg=10.0)  # grooves 6 px wide
    sun = DirectionalLight(direction=(-math.cos(elevation), -math.sin(elevation), 0.0))
    return Scene(path=None, camera=camera, ambient=Ambient(intensity=0.25), sun=sun, objects=[floor])


def brick_row(gl, textures: dict, classes: Path, elevation: float, settings: dict) -> str:
    from tessera.renderer import RenderSettings

    size = (240, 160)
    lit = brick_floor(textures, textures["albedo"], elevation)
    labels = render(gl, brick_floor(textures, classes, elevation),
                    RenderSettings(techniques=frozenset({"displacement"}), lod="parallax", msaa=0), size=size).astype(int)
    tops, bed, head = (labels[..., channel] > 128 for channel in range(3))  # 255 shows as about 204 unlit

    def draw(techniques):
        return render(gl, lit, RenderSettings(techniques=techniques, msaa=0, **settings), size=size).astype(int)

    base = frozenset({"displacement", "lighting"})
    dark = (draw(base) - draw(base | {"shadows"})).max(axis=2) > 8
    return " | ".join(f"{100 * dark[mask].mean():.0f} %" for mask in (tops, bed, head))


def main() -> int:
    from tessera.gl.context import create_headless

    gl = create_headless()
    print(f"relief shadows on {gl.caps.renderer}; a pixel is shadowed where the shadows darken it by more than 8/255, MSAA off")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        step = relief_floor(folder / "step", step_height(), math.atan2(0.1, step_test.SHADOW_LENGTH))
        print("\nThe step (320x180): 0.1 high, sun at 18.4 degrees, shadow 0.3 world units from each step\n")
        print("| variant | shadow reaches (median) | worst error | low stripe shadowed |")
        print("|---|---|---|---|")
        for label, settings in VARIANTS:
            print(f"| {label} | {step_row(gl, step, settings)} |", flush=True)
        textures = write_textures(folder / "bricks")
        classes = brick_classes(folder / "bricks")
        for degrees in (45.0, 20.0):
            print(f"\nBricks (240x160), the sun along the bed joints at {degrees:g} degrees\n")
            print("| variant | brick tops | bed joints (along the sun) | head joints (across it) |")
            print("|---|---|---|---|")
            for label, settings in VARIANTS:
                print(f"| {label} | {brick_row(gl, textures, classes, math.radians(degrees), settings)} |", flush=True)
    gl.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())
