"""Measure each performance lever of issue 7 as an A/B pair on the default scene.

    .venv/bin/python benchmarks/levers.py [--size 640x360] [--frames 4] [--only NAME]

Each lever renders the same orbit times with the setting off (A) and on (B) and prints the
mean per-pass times (shadow, main, overlay) and primitives. Timing: the renderer's frame timer
(cpu-finish on a software rasterizer, gpu-timer on hardware), labelled in the output with the
renderer; the first frame of each side is discarded (driver JIT, uploads).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from dataclasses import dataclass, field

ALL_FOUR = frozenset({"displacement", "lighting", "shadows", "normalmap"})


@dataclass
class Side:
    label: str
    settings: dict
    env: dict = field(default_factory=dict)  # environment for texture loading (TESSERA_TEXTURES)
    anisotropy: float | None = None  # force every material texture to this anisotropy
    parallax_trilinear: bool = False  # the parallax march's height lookups blend two mips


@dataclass
class Lever:
    name: str
    a: Side
    b: Side


def levers() -> list[Lever]:
    # Shadow maps redrawn every frame, so each lever's effect on the shadow pass shows; the
    # cache itself is the last lever.
    base = dict(techniques=ALL_FOUR, lod="screen:4", normals="height", shadow_lod="screen:16", shadow_cache=False)
    parallax = dict(techniques=ALL_FOUR, lod="parallax", shadow_lod="screen:16", shadow_cache=False)
    return [
        Lever("textures: compressed vs decoded once (software)",
              Side("BC7/BC5 sampled", base, {"TESSERA_TEXTURES": "compressed"}),
              Side("decoded RGBA8/RG8", base, {"TESSERA_TEXTURES": "decoded"})),
        Lever("anisotropic filtering 16x vs off",
              Side("16x", base, {"TESSERA_TEXTURES": "decoded"}, anisotropy=16.0),
              Side("off", base, {"TESSERA_TEXTURES": "decoded"}, anisotropy=1.0)),
        Lever("shadow-pass LOD: as the camera vs its own (screen:16 texels)",
              Side("as camera", {**base, "shadow_lod": None}), Side("screen:16", base)),
        Lever("normals: geometry shader vs height derivatives",
              Side("gs", {**base, "normals": "gs"}), Side("height", base)),
        Lever("patch culling: seed (unculled) vs screen:4 (culled)",
              Side("seed", {**base, "lod": "seed"}), Side("screen:4", base)),
        Lever("MSAA 4x vs off",
              Side("4x", {**base, "msaa": 4}), Side("off", {**base, "msaa": 0})),
        Lever("PCF 3x3 vs one hardware 2x2 lookup",
              Side("3x3", base), Side("2x2", {**base, "pcf": False})),
        Lever("shadow map 2048 vs 1024",
              Side("2048", base), Side("1024", {**base, "shadow_map_size": 1024})),
        Lever("displacement: tessellated (screen:5, GS normals) vs per-pixel parallax",
              Side("screen:5", {**base, "lod": "screen:5", "normals": "gs"}), Side("parallax", parallax)),
        Lever("parallax height lookups: trilinear vs nearest mip",
              Side("trilinear", parallax, parallax_trilinear=True), Side("nearest mip", parallax)),
        Lever("parallax march step: 1 vs 2 texels",
              Side("1 texel", parallax), Side("2 texels", {**parallax, "lod": "parallax:2"})),
        Lever("shadow maps: redrawn every frame vs drawn once (static light), parallax",
              Side("redrawn", parallax), Side("cached", {**parallax, "shadow_cache": True})),
        Lever("shadow maps: redrawn every frame vs drawn once (static light), seed",
              Side("redrawn", {**base, "lod": "seed", "normals": "gs"}),
              Side("cached", {**base, "lod": "seed", "normals": "gs", "shadow_cache": True})),
    ]


def measure(glcontext, scene, side: Side, size, frames: int) -> dict:
    from tessera.gl.targets import OffscreenTarget
    from tessera.gl.timing import choose_timer
    from tessera.renderer import Renderer, RenderSettings

    saved = {k: os.environ.get(k) for k in side.env}
    os.environ.update(side.env)
    try:
        renderer = Renderer(glcontext, scene, RenderSettings(**side.settings))
    finally:
        for key, value in saved.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    if side.anisotropy is not None:
        for obj in renderer.gpu_scene.objects:
            for texture in (obj.albedo, obj.normal):
                texture.anisotropy = side.anisotropy
    if side.parallax_trilinear:
        import moderngl

        renderer.gpu_scene.parallax_sampler.filter = (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
    target = OffscreenTarget(glcontext.ctx, size, side.settings.get("msaa", 4))
    timer = choose_timer(glcontext)
    for i in range(frames + 1):
        renderer.render(target.fbo, target.size, 3.0 * i, timer=timer)
    records = timer.drain()[1:]
    timer.release()
    target.release()
    renderer.release()
    passes = {k: statistics.mean(r.passes_ms[k] for r in records) for k in records[0].passes_ms}
    primitives = statistics.median(sum(r.primitives.values()) for r in records)
    return {"passes": passes, "total": sum(passes.values()), "primitives": primitives, "method": timer.method}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--size", default="640x360")
    parser.add_argument("--frames", type=int, default=4)
    parser.add_argument("--only", default=None, help="run the levers whose name contains this text")
    args = parser.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))

    from tessera.assets.bake import default_scene_path
    from tessera.gl.context import create_headless
    from tessera.scene.loader import load_scene

    glcontext = create_headless()
    scene = load_scene(default_scene_path())
    print(f"levers on {glcontext.caps.renderer}, {size[0]}x{size[1]}, {args.frames} frames per side, "
          f"LP_NUM_THREADS={os.environ.get('LP_NUM_THREADS', 'unset')}, load average {os.getloadavg()[0]:.1f}")
    for lever in levers():
        if args.only and args.only not in lever.name:
            continue
        a = measure(glcontext, scene, lever.a, size, args.frames)
        b = measure(glcontext, scene, lever.b, size, args.frames)
        def fmt(side, m):
            parts = " ".join(f"{k} {v:.1f}" for k, v in m["passes"].items())
            return f"{side.label}: {m['total']:.1f} ms ({parts}; {m['primitives']:.0f} primitives)"
        print(f"{lever.name} [{a['method']}]\n  A {fmt(lever.a, a)}\n  B {fmt(lever.b, b)}\n"
              f"  B/A = {b['total'] / a['total']:.2f}", flush=True)
    glcontext.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())
