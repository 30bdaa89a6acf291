"""What casts displaced surfaces' shadows under the marching LODs: quality and cost in one run.

    .venv/bin/python benchmarks/shadow_casters.py [--size 640x360] [--views 4] [--rounds 3] [--scene FILE]

Renders `tessera bench --quality`'s ground truth once (sub-pixel tessellation, shadows cast by
that same geometry), then every variant below over the same views, interleaved in one process:
PSNR/SSIM against the truth, the mean frame time with the shadow cache on (maps drawn once, as
the default renders), and the mean frame time with it off (every map redrawn each frame: the
cost a moving light pays). Every variant first renders each view once untimed (programs compiled,
maps drawn); quality is scored once; timing runs `--rounds` times over all variants, interleaved,
and the tables give the median of the round means. Timing: the renderer's method (cpu-finish
on llvmpipe), printed with the renderer.
"""

from __future__ import annotations

import argparse
import statistics
import sys

from tessera.bench.quality import QualityRig, ViewRenderer, measure_setting, render_truths, time_views

VARIANTS = (  # label, settings changes
    ("parallax, shell casters", {"lod": "parallax", "shadow_casters": "shell", "relief_shadows": "off"}),
    ("parallax, displaced casters screen:16", {"lod": "parallax", "shadow_casters": "displaced", "shadow_lod": "screen:16", "relief_shadows": "off"}),
    ("parallax, displaced casters screen:4", {"lod": "parallax", "shadow_casters": "displaced", "shadow_lod": "screen:4", "relief_shadows": "off"}),
    ("parallax, displaced casters fixed:16", {"lod": "parallax", "shadow_casters": "displaced", "shadow_lod": "fixed:16", "relief_shadows": "off"}),
    ("contour:8, shell casters", {"lod": "contour:8", "shadow_casters": "shell", "relief_shadows": "off"}),
    ("contour:8, displaced casters screen:16", {"lod": "contour:8", "shadow_casters": "displaced", "shadow_lod": "screen:16", "relief_shadows": "off"}),
    # relief shadows: the shells' map plus a ray through the height map
    ("parallax, shells + relief shadows", {"lod": "parallax", "shadow_casters": "shell", "relief_shadows": "on"}),
    ("contour:8, shells + relief shadows", {"lod": "contour:8", "shadow_casters": "shell", "relief_shadows": "on"}),
)


def main(argv=None) -> int:
    from tessera.renderer import Renderer

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scene", default=None, help="scene file (default: the baked default scene)")
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--views", type=int, default=4)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=3, help="timing rounds over every variant (median of round means)")
    parser.add_argument("--only", default=None, help="comma-separated variant indices (default: all)")
    parser.add_argument("--truth-shadow-map-size", type=int, default=None,
                        help="the truth's sun map size (default: the variants'); with a small --truth-depth-bias, a "
                             "truth whose map resolves the relief's own shadows (the default bias on a grazing "
                             "receiver is about 0.1 world units along the light, more than the relief is deep)")
    parser.add_argument("--truth-depth-bias", type=float, default=None, help="the truth's constant depth bias")
    parser.add_argument("--truth-slope-bias", type=float, default=None, help="the truth's slope-scaled bias")
    args = parser.parse_args(argv)
    rig = QualityRig.open(args.scene, args.size, args.views)
    scene, settings, times, glcontext, target, timer = rig.scene, rig.settings, rig.times, rig.glcontext, rig.target, rig.timer
    truth_changes = {}  # the truth's own shadow map and biases, where asked (render_truths sets its LOD)
    if args.truth_shadow_map_size:
        truth_changes["shadow_map_size"] = args.truth_shadow_map_size
    if args.truth_depth_bias is not None:
        truth_changes["shadow_bias"] = args.truth_depth_bias
    if args.truth_slope_bias is not None:
        truth_changes["shadow_slope_bias"] = args.truth_slope_bias
    variants = VARIANTS if args.only is None else [VARIANTS[int(i)] for i in args.only.split(",")]
    truths = render_truths(glcontext, scene, settings.with_changes(**truth_changes), target, timer, times)
    print(f"{args.size}, {args.views} views, {args.repeats} timed frames each, {args.rounds} rounds, MSAA {target.samples_used}, "
          f"{glcontext.caps.renderer}, timing {timer.method}, truth's shadow changes {truth_changes or 'none'}")
    print("| variant | PSNR dB | SSIM | frame ms, cache on | frame ms, cache off |")
    print("|---|---|---|---|---|")
    renderer = Renderer(glcontext, scene, settings)
    view = ViewRenderer(glcontext, renderer, target, timer)
    scores, cached, redrawn = {}, {label: [] for label, _ in variants}, {label: [] for label, _ in variants}
    for label, changes in variants:  # warm-up and quality
        renderer.settings = settings.with_changes(**changes)
        scores[label] = measure_setting(view, times, truths, 1)
    for _ in range(args.rounds):
        for label, changes in variants:
            for cache, into in ((True, cached), (False, redrawn)):
                renderer.settings = settings.with_changes(**changes, shadow_cache=cache)
                time_views(view, times, args.repeats)
                timer.drain()
                into[label].append(statistics.mean(view.frame_ms))
    for label, _ in variants:
        print(f"| {label} | {scores[label]['psnr_db']:.2f} | {scores[label]['ssim']:.4f} | "
              f"{statistics.median(cached[label]):.1f} | {statistics.median(redrawn[label]):.1f} |", flush=True)
    renderer.release()
    rig.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())
