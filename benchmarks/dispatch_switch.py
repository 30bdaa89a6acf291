"""Switch cost of the lit pass' two dispatch modes (`--dispatch variants|subroutines`): how long
a change of technique or debug view takes before its first frame is on screen.

    .venv/bin/python benchmarks/dispatch_switch.py [--size 320x180] [--rounds 5]

One process, one context, the default scene. Each round makes a fresh renderer per mode (so
the variants' programs are cold, as in a viewer session that has not shown them yet), draws the
starting frame, then times each switch below: the settings change (Renderer.settings: compiles
what the new settings draw with) plus the first frame after it, CPU clock around both and
glFinish (`cpu-finish`). A switch is timed twice: the first time (a variant compiles and
llvmpipe JITs its program) and again after switching away and back (every program cached).
The modes alternate within a round, and their order alternates between rounds. Printed per
switch and mode: the median over rounds and its min..max. Mesa's shader disk cache is off.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

START = frozenset({"displacement", "lighting", "shadows", "normalmap"})
SWITCHES = (
    ("view normals", {"view": "normals"}),
    ("+specular", {"techniques": START | {"specular"}}),
    ("-normalmap", {"techniques": START - {"normalmap"}}),
    ("+pointlights+spotlights", {"techniques": START | {"pointlights", "spotlights"}}),
    ("view tesslevel", {"view": "tesslevel"}),
)


def timed_switch(renderer, target, settings) -> float:
    ctx = renderer.ctx
    ctx.finish()
    started = time.perf_counter()
    renderer.settings = settings
    renderer.render(target.fbo, target.size, 0.0)
    ctx.finish()
    return (time.perf_counter() - started) * 1000.0


def one_round(glcontext, scene, size, mode: str) -> dict:
    from tessera.gl.targets import OffscreenTarget
    from tessera.renderer import Renderer, RenderSettings

    start = RenderSettings(techniques=START, dispatch=mode)
    renderer = Renderer(glcontext, scene, start)
    target = OffscreenTarget(glcontext.ctx, size, start.msaa, srgb=renderer.output_srgb)
    try:
        renderer.render(target.fbo, target.size, 0.0)
        timings = {}
        for label, change in SWITCHES:
            switched = start.with_changes(**change)
            first = timed_switch(renderer, target, switched)
            timed_switch(renderer, target, start)  # back (cached now)
            again = timed_switch(renderer, target, switched)
            timed_switch(renderer, target, start)
            timings[label] = (first, again)
        programs = len(renderer.programs.programs())
        return {"timings": timings, "programs": programs}
    finally:
        target.release()
        renderer.release()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="320x180")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))

    # Every compile cold, as the first time a user shows a view: Mesa's on-disk shader cache
    # would otherwise hand back programs an earlier round (or run) compiled.
    os.environ.setdefault("MESA_SHADER_CACHE_DISABLE", "true")
    from tessera.assets.bake.default_scene import default_scene_path
    from tessera.gl.context import create_headless
    from tessera.scene.loader import load_scene

    glcontext = create_headless(debug=False)
    scene = load_scene(default_scene_path())
    modes = ("variants", "subroutines")
    results = {mode: [] for mode in modes}
    for number in range(args.rounds):
        for mode in (modes if number % 2 == 0 else modes[::-1]):
            results[mode].append(one_round(glcontext, scene, size, mode))
    print(f"switch cost on {glcontext.caps.renderer}, {size[0]}x{size[1]}, default scene, {args.rounds} rounds; "
          "cpu-finish (settings change + first frame + glFinish), ms: median [min..max]")
    print(f"{'switch':26s} {'variants first':>22s} {'subroutines first':>22s} {'variants again':>22s} {'subroutines again':>22s}")
    for label, _ in SWITCHES:
        cells = []
        for which in (0, 1):
            for mode in modes:
                values = [r["timings"][label][which] for r in results[mode]]
                cells.append(f"{statistics.median(values):7.1f} [{min(values):.1f}..{max(values):.1f}]")
        print(f"{label:26s} " + " ".join(f"{c:>22s}" for c in (cells[0], cells[1], cells[2], cells[3])))
    for mode in modes:
        print(f"programs compiled by the end of a round, {mode}: {results[mode][0]['programs']}")


if __name__ == "__main__":
    main()
