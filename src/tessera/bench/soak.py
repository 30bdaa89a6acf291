"""`tessera bench --soak SECONDS`: a long run that looks for leaks, not speed.

The camera orbits with every technique (text included) while the configuration is switched
and the offscreen target resized periodically. Before the clock starts, one full cycle of every
(configuration, size) pair is drawn, so program variants compiled on first use are in the caches
and the "start" figures describe the steady state: after that, any growth of GL objects or
memory between start and end is a leak.

GL object counts come from probing names: for each object kind, how many of the names
1..PROBE_NAMES the matching glIs* call reports as live. Drivers hand out small names first and
reuse freed ones, so a leak shows up as a higher count at the end.
"""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass
from pathlib import Path

from tessera.passes import registry

SOAK_SCHEMA = "tessera.soak/1"
PROBE_NAMES = 4096
SOAK_TECHNIQUES = registry.SOAK_CYCLE  # technique sets cycled through (text in most: the overlay too)
SIZE_FACTORS = (1.0, 0.5, 0.75)
_GL_IS = {"buffers": "glIsBuffer", "textures": "glIsTexture", "framebuffers": "glIsFramebuffer",
          "renderbuffers": "glIsRenderbuffer", "vertex_arrays": "glIsVertexArray", "programs": "glIsProgram",
          "shaders": "glIsShader", "queries": "glIsQuery", "samplers": "glIsSampler"}


def gl_object_counts(GL, probe: int = PROBE_NAMES) -> dict[str, int]:
    counts = {}
    for kind, name in _GL_IS.items():
        is_live = getattr(GL, name)
        counts[kind] = sum(1 for handle in range(1, probe + 1) if is_live(handle))
    return counts


def rss_mib() -> float:
    """Resident set size now, from /proc (Linux); ru_maxrss elsewhere (an upper bound)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return peak_rss_mib()


def settled_rss_mib() -> float:
    """rss_mib after handing the allocator's free memory back to the system (glibc's
    malloc_trim, where there is one): what the soak's start and end figures compare. Without
    it they compare what malloc happens to keep: llvmpipe's per-frame working set (its bins,
    more with more draws) is freed at the end of a frame but often stays resident, so two
    identical soaks in one process read 271 -> 298 MiB and then 272 -> 298 MiB again."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass
    return rss_mib()


def peak_rss_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # KiB on Linux


@dataclass(frozen=True)
class SoakPlan:
    seconds: float
    size: tuple[int, int]
    toggle_every_s: float = 1.0
    resize_every_s: float = 1.5

    def sizes(self) -> list[tuple[int, int]]:
        return [(max(16, round(self.size[0] * f)), max(16, round(self.size[1] * f))) for f in SIZE_FACTORS]


# What the soak's frames show in the HUD, drawn in the warm-up too: its text pass, buffers and
# program are then part of the steady state the start figures are taken in (without it they
# were made in the first measured frame, ~14 MiB of RSS the bound had to allow for).
WARM_UP_HUD = {"fps": 0.0, "frame_ms": 0.0, "timing": "soak"}


class Soak:
    """Drives the renderer through the soak; the caller owns the context, renderer and targets."""

    def __init__(self, plan: SoakPlan, renderer, base_settings, make_target, glcontext, timer=None,
                 clock=time.perf_counter):
        self.plan = plan
        # The benchmark's timer bounds the frames in flight, as a window's swap would: without it
        # llvmpipe queues frame after frame and memory grows with the queue, not with a leak.
        # It also puts the timer's own queries and fences under the soak.
        self.timer = timer
        self.renderer = renderer
        self.base_settings = base_settings
        self.make_target = make_target  # size -> target with .fbo, .size, .release()
        self.glcontext = glcontext
        self.clock = clock
        self.target = None
        self.toggles = 0
        self.resizes = 0

    def run(self) -> dict:
        sizes = self.plan.sizes()
        for size in sizes:  # the steady state: every variant compiled, every size seen, the HUD drawn
            self._resize(size)
            for techniques in SOAK_TECHNIQUES:
                self._use(techniques)
                self._draw(0.0, hud=WARM_UP_HUD)
        self._first_state()  # the state the end figures are taken in, not the warm-up's last size
        self._settle()
        start_objects = gl_object_counts(self.glcontext.GL)
        debug_before = self.glcontext.debug.counts()
        rss_start = settled_rss_mib()
        rss_max = rss_start
        self.toggles = self.resizes = 0
        frame_ms: list[float] = []
        start = previous = self.clock()
        next_toggle, next_resize = self.plan.toggle_every_s, self.plan.resize_every_s
        while previous - start < self.plan.seconds:
            elapsed = previous - start
            if elapsed >= next_toggle:
                self._use(SOAK_TECHNIQUES[(self.toggles + 1) % len(SOAK_TECHNIQUES)])
                self.toggles += 1
                next_toggle += self.plan.toggle_every_s
            if elapsed >= next_resize:
                self._resize(sizes[(self.resizes + 1) % len(sizes)])
                self.resizes += 1
                next_resize += self.plan.resize_every_s
            self._draw(elapsed, hud={"fps": 1000.0 / frame_ms[-1] if frame_ms else 0.0,
                                     "frame_ms": frame_ms[-1] if frame_ms else 0.0, "timing": "soak"})
            now = self.clock()
            frame_ms.append((now - previous) * 1000.0)
            previous = now
            rss_max = max(rss_max, rss_mib())
        self._first_state()  # end in the state the start figures were taken in
        self._settle()
        end_objects = gl_object_counts(self.glcontext.GL)
        rss_end = settled_rss_mib()
        debug_after = self.glcontext.debug.counts()
        return {
            "frames": len(frame_ms), "duration_s": previous - start, "toggles": self.toggles, "resizes": self.resizes,
            "rss_start_mib": round(rss_start, 2), "rss_end_mib": round(rss_end, 2),
            "rss_max_mib": round(max(rss_max, rss_end), 2),
            "gl_objects": {"start": start_objects, "end": end_objects},
            "gl_debug": {k: debug_after[k] - debug_before[k] for k in ("errors", "warnings")},
            "frame_ms_max": max(frame_ms) if frame_ms else 0.0,
        }

    def _first_state(self) -> None:
        self._resize(self.plan.sizes()[0])
        self._use(SOAK_TECHNIQUES[0])
        self._draw(0.0, hud=WARM_UP_HUD)

    def _settle(self) -> None:
        if self.timer is not None:
            self.timer.drain()
        self.glcontext.ctx.finish()

    def _use(self, techniques) -> None:
        self.renderer.settings = self.base_settings.with_changes(techniques=frozenset(techniques))

    def _resize(self, size) -> None:
        if self.target is not None and tuple(self.target.size) == tuple(size):
            return
        if self.target is not None:
            self.glcontext.ctx.detect_framebuffer(0).use()  # never release the bound framebuffer
            self.target.release()
        self.target = self.make_target(size)

    def _draw(self, t: float, hud: dict | None = None) -> None:
        self.renderer.render(self.target.fbo, self.target.size, t, hud=hud, timer=self.timer)
        # Reading the error clears GL's flag: KHR_debug has counted the error, and left set the
        # flag would make moderngl raise inside the next unrelated call instead of the soak reporting it.
        self.glcontext.ctx.error  # noqa: B018
        if self.timer is not None:
            self.timer.collect()

    def release(self) -> None:
        if self.target is not None:
            self.glcontext.ctx.detect_framebuffer(0).use()
            self.target.release()
            self.target = None
