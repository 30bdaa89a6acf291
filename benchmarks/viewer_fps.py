"""The viewer's frame rate as `tessera demo` opens it, counted without reading anything back.

`--log-frames` reads the window image twice a frame (its CRCs), which costs a software renderer
several milliseconds a frame; this counts swaps instead. It runs the viewer in this process with
`tessera demo`'s arguments (every technique), starts it at 25 % with MSAA off (or at `--scale`;
`--msaa` keeps MSAA on there), the render scale free to move from there (`--pin`: it stays),
lets `--settle` seconds pass and then counts frames over `--seconds` of wall clock, the
process' CPU time per frame (all its threads, llvmpipe's included: on a busy machine the
steadier cost), the main thread's alone (Python, GL calls, llvmpipe's vertex stages and
binning; the rest is llvmpipe's rasterizer threads), the load average at the end, the
(scale, multisampled) states drawn, and the `present` pass' times (the timer the panel shows:
cpu-finish on llvmpipe) over the same frames. One JSON line on stdout. Needs a display (Xvfb).

    xvfb-run -s '-screen 0 1280x720x24' python benchmarks/viewer_fps.py --seconds 15
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=15.0, help="wall clock counted (default 15)")
    parser.add_argument("--settle", type=float, default=8.0, help="wall clock before counting (JIT, targets; default 8)")
    parser.add_argument("--scale", type=float, default=0.25, help="start scale (default 0.25)")
    parser.add_argument("--msaa", action="store_true", help="MSAA on at the start scale (default off)")
    parser.add_argument("--pin", action="store_true", help="the render scale stays at the start scale")
    parser.add_argument("--size", default="1280x720")
    options = parser.parse_args()

    import tessera
    from tessera.cli import build_parser
    from tessera.commands.demo import _viewer_args
    from tessera.gl.window import Window
    from tessera.viewer import app

    counted = {"swaps": [], "cpu": [], "main": [], "present": [], "scales": set()}
    started = time.perf_counter()
    original_swap, original_add_passes = Window.swap_and_poll, app.FrameStats.add_passes
    original_ensure, original_scale = app.Viewer._ensure_targets, app.RenderScale

    def swap_and_poll(window):
        original_swap(window)
        now = time.perf_counter()
        if now - started > options.settle:
            counted["swaps"].append(now)
            counted["cpu"].append(time.process_time())
            counted["main"].append(time.thread_time())
        if now - started > options.settle + options.seconds:
            viewer.stop_signal = True

    def add_passes(stats, times_ms, method):
        original_add_passes(stats, times_ms, method)
        if counted["swaps"] and "present" in times_ms:
            counted["present"].append(float(times_ms["present"]))
            counted["method"] = method

    def ensure_targets(self, size, scene_size):
        global viewer
        viewer = self
        if counted["swaps"]:
            counted["scales"].add((self.render_scale.scale, self.render_scale.state[1]))
        original_ensure(self, size, scene_size)

    def render_scale(*a, **k):  # the viewer's, started at the rung asked for
        scale = original_scale(*a, **k)
        scale.scale, scale.multisample = options.scale, options.msaa
        if options.pin:
            scale.add_frame = lambda frame_ms: False
        return scale

    Window.swap_and_poll, app.FrameStats.add_passes = swap_and_poll, add_passes
    app.Viewer._ensure_targets, app.RenderScale = ensure_targets, render_scale
    args = build_parser().parse_args(["demo", "--size", options.size])
    app.run_viewer(_viewer_args(args))
    swaps = counted["swaps"]
    fps = (len(swaps) - 1) / (swaps[-1] - swaps[0]) if len(swaps) > 1 else None
    print(json.dumps({"code": tessera.__file__, "frames": len(swaps), "fps": fps,
                      "cpu_ms_per_frame": _ms_per_frame(counted["cpu"]),
                      "main_thread_ms_per_frame": _ms_per_frame(counted["main"]), "load_average": os.getloadavg()[0],
                      "present_ms_median": statistics.median(counted["present"]) if counted["present"] else None,
                      "present_ms_min": min(counted["present"]) if counted["present"] else None,
                      "present_timing": counted.get("method"),
                      "states": sorted(counted["scales"])}), flush=True)


def _ms_per_frame(clock_at_swaps: list[float]) -> float | None:
    """A clock's (seconds) advance per frame between the first and last counted swap, in ms."""
    if len(clock_at_swaps) < 2:
        return None
    return 1000.0 * (clock_at_swaps[-1] - clock_at_swaps[0]) / (len(clock_at_swaps) - 1)


if __name__ == "__main__":
    main()
