"""Frame cost of a tree in CPU time, for A/B runs across commits in alternating processes.

    PYTHONPATH=<tree>/src .venv/bin/python benchmarks/frame_cpu.py 320x180 base,lighting+shadows+normalmap 40

Per configuration (techniques joined by +, `base` for none), default scene: 3 frames unmeasured
(shader JIT, shadow maps), then N frames on the orbit (t = 0, 0.05, ...), each timed around
renderer.render + glFinish. Prints one JSON line: per configuration the median of [wall ms
(cpu-finish), process CPU ms (every llvmpipe thread), main-thread CPU ms (Python, GL calls and
llvmpipe's vertex stages)]. Process CPU time is what a busy machine disturbs least; the paired
ratios of a round are the figures to read.
"""

from __future__ import annotations

import json
import statistics
import sys
import time


def measure(glcontext, scene, size, techniques, frames: int) -> list[float]:
    from tessera.gl.targets import OffscreenTarget
    from tessera.renderer import Renderer, RenderSettings

    settings = RenderSettings.from_values(techniques=frozenset(techniques))
    renderer = Renderer(glcontext, scene, settings)
    target = OffscreenTarget(glcontext.ctx, size, settings.msaa)
    ctx = glcontext.ctx
    for i in range(3):
        renderer.render(target.fbo, target.size, i * 0.05)
    ctx.finish()
    wall, process, main = [], [], []
    for i in range(frames):
        ctx.finish()
        w0, p0, m0 = time.perf_counter(), time.process_time(), time.thread_time()
        renderer.render(target.fbo, target.size, i * 0.05)
        ctx.finish()
        wall.append((time.perf_counter() - w0) * 1e3)
        process.append((time.process_time() - p0) * 1e3)
        main.append((time.thread_time() - m0) * 1e3)
    target.release()
    renderer.release()
    return [round(statistics.median(values), 2) for values in (wall, process, main)]


def main(argv: list[str]) -> int:
    from tessera.assets.bake import default_scene_path
    from tessera.gl.context import create_headless
    from tessera.scene.loader import load_scene

    size = tuple(int(v) for v in argv[0].split("x"))
    frames = int(argv[2]) if len(argv) > 2 else 30
    glcontext = create_headless()
    scene = load_scene(default_scene_path())
    out = {config: measure(glcontext, scene, size, [] if config == "base" else config.split("+"), frames)
           for config in argv[1].split(",")}
    glcontext.release()
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
