"""Honest accounting: a frame's GPU work is timed as GPU work, so `host` (frame time not spent
waiting for the GPU: what Python and driver submission cost) does not grow with the pixels.

On llvmpipe the rasterizer works in its own threads while the calling thread queues; a call
that reads what queued work writes -- a pass sampling the texture the pass before rendered, a
resolve blit -- waits inside that call, where the wait looked like Python's (issue 16: `host`
195 ms with AO on at 1280x720). Passes now wait at `Frame.gpu_barrier`, which the cpu-finish
timer counts as GPU time. The check: the same frames at 80x45 and 640x360 (57x the pixels)
with every timed technique on; Python and submission are the same at both sizes, the GPU's
work is not. AO is run at full resolution here (its passes are what read each other), so a
leak is tens of milliseconds; 640x360 because at 320x180 that leak comes too close to a busy
machine's noise.
"""

import statistics
import time

from scenes import courtyard, write_textures
from tessera.gl.targets import OffscreenTarget
from tessera.gl.timing import CpuFinishTimer
from tessera.passes import registry
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import PointLight, SpotLight

SMALL, LARGE = (80, 45), (640, 360)
FRAMES = 5


def host_and_wait(renderer, timer, target, size):
    """Median (host ms, GPU wait ms) over FRAMES frames, as tessera bench computes them."""
    hosts, waits = [], []
    for i in range(FRAMES + 1):
        start = time.perf_counter()
        renderer.render(target.fbo, size, 0.5 * i, timer=timer)
        total = (time.perf_counter() - start) * 1000.0
        record = timer.drain()[-1]
        if i:  # the first frame draws shadow maps and compiles llvmpipe's variants
            hosts.append(total - record.wait_ms)
            waits.append(record.wait_ms)
    return statistics.median(hosts), statistics.median(waits)


def test_gpu_work_is_not_billed_to_host(gl, no_gl_errors, tmp_path):
    scene = courtyard(write_textures(tmp_path))
    scene.point_lights = [PointLight(position=(1.1, 0.7, 0.5), intensity=2.5, range=3.5, casts_shadows=True)]
    scene.spot_lights = [SpotLight(position=(-1.8, 2.2, -1.5), direction=(1.6, -2.2, 2.1), intensity=14.0,
                                   range=8.0, casts_shadows=True)]
    renderer = Renderer(gl, scene, RenderSettings(techniques=frozenset(registry.timed_techniques())))
    renderer.techniques["ao"].ao.downscale = 1
    timer = CpuFinishTimer(gl)
    targets = {size: OffscreenTarget(gl.ctx, size, 4) for size in (SMALL, LARGE)}
    try:
        small_host, _ = host_and_wait(renderer, timer, targets[SMALL], SMALL)
        large_host, large_wait = host_and_wait(renderer, timer, targets[LARGE], LARGE)
    finally:
        for target in targets.values():
            target.release()
        timer.release()
        renderer.release()
    # The large frames must hold enough GPU work that leaking it would pass the tolerance below
    # several times over. (Not measured against small_host: on a loaded CI machine Python's own
    # share grows to ~4 ms, which says nothing about the GPU work there is to leak.)
    tolerance = 0.1 * large_wait + 3.0
    assert large_wait > 3 * tolerance, f"GPU wait {large_wait:.1f} ms at {LARGE}: too little work to test with"
    leaked = large_host - small_host
    assert leaked < tolerance, (f"host {small_host:.1f} ms at {SMALL}, {large_host:.1f} ms at {LARGE} "
                                            f"(GPU wait {large_wait:.1f} ms): GPU work is being billed to host")


def test_the_viewers_resolve_and_upscale_are_a_timed_pass_and_the_hud_draws_at_the_window_size(gl, no_gl_errors):
    """Renderer.render(present=): what the viewer does after the 3D passes (MSAA resolve, the
    render scale's upscale blit) runs inside the timed `present` section -- outside every section
    it was host time, and on llvmpipe a blit waits there for the pass before -- and the overlays
    draw into the presented image at its own size, not the 3D passes' smaller one."""
    from tessera.assets.bake import default_scene_path
    from tessera.gl.targets import blit
    from tessera.renderer import Present
    from tessera.scene.loader import load_scene

    small, window = (80, 45), (320, 180)
    renderer = Renderer(gl, load_scene(default_scene_path()), RenderSettings(techniques=frozenset({"lighting", "text"})))
    timer = CpuFinishTimer(gl)
    scene_target, shown, resolved = (OffscreenTarget(gl.ctx, small, 4), OffscreenTarget(gl.ctx, window, 0),
                                     OffscreenTarget(gl.ctx, small, 0))

    def run() -> None:
        blit(gl.ctx, scene_target.fbo, small, resolved.resolve_fbo, small)
        blit(gl.ctx, resolved.resolve_fbo, small, shown.resolve_fbo, window)

    try:
        renderer.render(scene_target.fbo, small, 0.0, timer=timer, hud={"lines": ["x"]},
                        present=Present(run, shown.resolve_fbo, window))
        record = timer.drain()[-1]
        hud = renderer.overlay_extent
    finally:
        for target in (scene_target, shown, resolved):
            target.release()
        timer.release()
        renderer.release()
    assert list(record.passes_ms) == ["shadow", "main", "present", "overlay"], record.passes_ms
    assert hud is not None and hud[0] + hud[2] > small[0], f"the HUD {hud} was laid out for {small}, not {window}"
