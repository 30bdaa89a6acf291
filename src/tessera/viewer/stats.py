"""Live frame statistics for the panel: a ring of recent frame times and per-pass times.

Every figure carries the name of the clock that produced it, because on llvmpipe a "GPU time"
is really CPU time around glFinish and a reader must be able to tell which one they are seeing.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from tessera.ticks import Ticks, linear_ticks

HISTORY_FRAMES = 240  # about 4 s at 60 Hz: long enough for stable percentiles, short enough to react
WALL_CLOCK = "wall clock"
# The plot's y range spans at least this share of its largest frame time (and MIN_PLOT_SPAN_MS):
# frame-to-frame noise of a few per cent must not fill the plot as if it were a stutter.
MIN_PLOT_SPAN_SHARE = 0.1
MIN_PLOT_SPAN_MS = 0.5


class FrameStats:
    def __init__(self, history: int = HISTORY_FRAMES):
        self.frame_ms: deque[float] = deque(maxlen=history)
        self.pass_ms: dict[str, deque[float]] = {}
        self.pass_method: str | None = None  # the timer's own label ("gpu-timer", "cpu-finish", ...)
        self.primitives: int | None = None
        self.frames = 0

    def add_frame(self, interval_ms: float) -> None:
        """Frame-to-frame wall-clock interval (includes vsync waits and the panel)."""
        self.frame_ms.append(float(interval_ms))
        self.frames += 1

    def add_passes(self, times_ms: dict[str, float], method: str | None) -> None:
        self.pass_method = method
        for name, value in times_ms.items():
            self.pass_ms.setdefault(name, deque(maxlen=self.frame_ms.maxlen)).append(float(value))

    def percentiles(self) -> dict[str, float] | None:
        if not self.frame_ms:
            return None
        values = np.fromiter(self.frame_ms, dtype=np.float64)
        p50, p95, p99 = np.percentile(values, [50, 95, 99])
        return {"p50": float(p50), "p95": float(p95), "p99": float(p99)}

    def fps(self) -> float | None:
        if not self.frame_ms:
            return None
        mean = float(np.mean(np.fromiter(self.frame_ms, dtype=np.float64)))
        return 1000.0 / mean if mean > 0 else None

    def latest_ms(self) -> float | None:
        return self.frame_ms[-1] if self.frame_ms else None

    def pass_means(self) -> dict[str, float]:
        return {name: float(np.mean(np.fromiter(v, dtype=np.float64))) for name, v in self.pass_ms.items() if v}

    def history_array(self) -> np.ndarray:
        return np.fromiter(self.frame_ms, dtype=np.float32)

    def plot_axis(self) -> Ticks | None:
        """The frame-time plot's y limits and ticks, over the history and its percentile lines."""
        if not self.frame_ms:
            return None
        values = [*self.frame_ms, *(self.percentiles() or {}).values()]
        low, high = min(values), max(values)
        return linear_ticks(low, high, min_span=max(MIN_PLOT_SPAN_MS, MIN_PLOT_SPAN_SHARE * high))
