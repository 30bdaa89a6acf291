"""LOD settings and march knobs against `tessera bench --quality`'s truth, interleaved in one process.

    .venv/bin/python benchmarks/lod_sweep.py --size 640x360 --views 8 --rounds 3 \\
        parallax contour:8 contour:16@0.15-0.30 parallax+step_mode=1

Each variant is `LOD[@LO-HI][+NAME=VALUE...]`: a `--lod` setting, optionally contour's grazing
band (|cos| of the view angle where displacement is full .. none; default CONTOUR_GRAZING) and
uniform overrides for the displaced draws. The ground truth (sub-pixel tessellation, as `bench
--quality` renders it) is rendered once and kept in --truth-dir, so a sweep can be split over
several runs against the very same truth; the file's name carries the size, the view count and
a hash of what the truth depends on (the scene, the render settings, tessera's shaders and
Python), so a changed tree or setting renders a new one. Quality is scored once per variant (the images are
deterministic); timing runs --rounds times over all variants, interleaved, and the table gives
per variant the median over rounds of each round's mean frame time (wall clock around glFinish:
the renderer's cpu-finish on llvmpipe) and of its process CPU time per frame (all of llvmpipe's
threads, less sensitive to other jobs on a shared machine than the wall clock).
"""

from __future__ import annotations

import argparse
import hashlib
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from tessera.bench.quality import QualityRig, ViewRenderer, measure_setting, render_truths, time_views


def parse_variant(text: str) -> tuple[str, tuple[float, float] | None, dict]:
    lod, *overrides = text.split("+")
    grazing = None
    if "@" in lod:
        lod, band = lod.split("@")
        low, high = band.split("-")
        grazing = (float(low), float(high))
    uniforms = {}
    for item in overrides:
        name, value = item.split("=")
        uniforms[name if name.startswith("u_") else f"u_{name}"] = float(value) if "." in value else int(value)
    return lod, grazing, uniforms


def truth_key(args, settings) -> str:
    """A hash of what the truth's pixels depend on besides size and views: a truth kept from
    another tree (a shader change, another texture filter) would score every variant against
    the wrong image."""
    import tessera

    fields = {name: sorted(value) if isinstance(value, frozenset) else value  # a set's order varies per run
              for name, value in vars(settings).items()}
    digest = hashlib.sha256(repr((args.scene, sorted(fields.items()))).encode())
    source = Path(tessera.__file__).parent
    for path in sorted(source.rglob("*")):
        if path.suffix in (".py", ".glsl", ".vert", ".frag", ".geom", ".tesc", ".tese", ".comp"):
            digest.update(str(path.relative_to(source)).encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()[:12]


def truths_for(args, scene, settings, glcontext, target, timer, times) -> list[np.ndarray]:
    path = Path(args.truth_dir) / f"truth-{args.size}-{args.views}-{truth_key(args, settings)}.npz"
    if path.exists():
        stored = np.load(path)
        return [stored[f"v{i}"] for i in range(len(times))]
    images = render_truths(glcontext, scene, settings, target, timer, times)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **{f"v{i}": image for i, image in enumerate(images)})
    return images


def apply_variant(renderer, settings, variant: str) -> None:
    """Point the renderer at the variant: its LOD, grazing band and uniform overrides."""
    from tessera.passes import displacement

    lod, grazing, uniforms = parse_variant(variant)
    displacement.CONTOUR_GRAZING = grazing or DEFAULT_GRAZING
    displacement.lod_uniforms = lambda *a, **k: {**DEFAULT_LOD_UNIFORMS(*a, **k), **uniforms}
    renderer.settings = settings.with_changes(lod=lod)


def main(argv=None) -> int:
    from tessera.renderer import Renderer

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("variants", nargs="+")
    parser.add_argument("--scene", default=None, help="scene file (default: the baked default scene)")
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--views", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=2, help="timed frames per view and round")
    parser.add_argument("--rounds", type=int, default=3, help="timing rounds over every variant (median of round means)")
    parser.add_argument("--truth-dir", default="/tmp/tessera-lod-sweep")
    parser.add_argument("--images", default=None, help="folder: write each variant's first view and its error map")
    args = parser.parse_args(argv)
    rig = QualityRig.open(args.scene, args.size, args.views)
    scene, settings, times, glcontext, target, timer = rig.scene, rig.settings, rig.times, rig.glcontext, rig.target, rig.timer
    truths = truths_for(args, scene, settings, glcontext, target, timer, times)
    print(f"{args.size}, {args.views} views, {args.repeats} timed frames each, {args.rounds} rounds, MSAA {target.samples_used}, "
          f"{glcontext.caps.renderer}, timing {timer.method} (wall) and process CPU; load average {os.getloadavg()[0]:.1f}",
          flush=True)
    renderer = Renderer(glcontext, scene, settings)
    view = ViewRenderer(glcontext, renderer, target, timer)
    scores = {}
    wall = {v: [] for v in args.variants}
    cpu = {v: [] for v in args.variants}
    for variant in args.variants:  # warm-up and quality
        apply_variant(renderer, settings, variant)
        scores[variant] = measure_setting(view, times, truths, 1)
        if args.images:
            write_images(Path(args.images), variant, view, times, truths)
    for round_index in range(args.rounds):
        order = args.variants[round_index % len(args.variants):] + args.variants[:round_index % len(args.variants)]
        for variant in order:
            apply_variant(renderer, settings, variant)
            start = time.process_time()
            time_views(view, times, args.repeats)
            cpu[variant].append((time.process_time() - start) * 1000.0 / (len(times) * (args.repeats + 1)))
            timer.drain()
            wall[variant].append(statistics.mean(view.frame_ms))
    base = args.variants[0]
    print(f"load average at the end {os.getloadavg()[0]:.1f}; x = against {base}")
    print("| variant | PSNR dB | SSIM | primitives | wall ms (x) | CPU ms/frame (x) |")
    print("|---|---|---|---|---|---|")
    for variant in args.variants:
        w, c = statistics.median(wall[variant]), statistics.median(cpu[variant])
        print(f"| {variant} | {scores[variant]['psnr_db']:.2f} | {scores[variant]['ssim']:.4f} | {scores[variant]['primitives']} | "
              f"{w:.1f} ({w / statistics.median(wall[base]):.2f}) | {c:.1f} ({c / statistics.median(cpu[base]):.2f}) |", flush=True)
    renderer.release()
    rig.release()
    return 0


def write_images(folder: Path, variant: str, view, times, truths) -> None:
    from PIL import Image

    folder.mkdir(parents=True, exist_ok=True)
    name = variant.replace(":", "_").replace("@", "_").replace("+", "_").replace("=", "")
    for index in range(len(times)):
        image = view.image(times[index], timed=False)
        error = np.abs(image.astype(np.int16) - truths[index].astype(np.int16)).max(axis=2)
        Image.fromarray(image).save(folder / f"{name}-v{index}.png")
        Image.fromarray(np.clip(error * 4, 0, 255).astype(np.uint8)).save(folder / f"{name}-v{index}-error.png")


from tessera.passes.displacement import CONTOUR_GRAZING as DEFAULT_GRAZING  # noqa: E402
from tessera.passes.displacement import lod_uniforms as DEFAULT_LOD_UNIFORMS  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())
