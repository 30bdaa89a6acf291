"""Cold-start accounting for `tessera render --startup`: where the time to the first frame goes.

Stages are wall-clock milliseconds. "process start + imports" is the age of the process when
the render command begins (interpreter start-up and every import up to there), read from Linux'
/proc; elsewhere it is left out rather than guessed.
"""

from __future__ import annotations

import os
import time


def process_age_ms() -> float | None:
    """Milliseconds since this process started (Linux), or None where /proc cannot say."""
    try:
        with open("/proc/self/stat", "rb") as handle:
            fields = handle.read().rsplit(b")", 1)[1].split()
        start_ticks = int(fields[19])  # field 22 of stat(5), counted after the command name
        ticks = os.sysconf("SC_CLK_TCK")
        return (time.clock_gettime(time.CLOCK_BOOTTIME) - start_ticks / ticks) * 1000.0
    except (OSError, ValueError, IndexError, AttributeError):
        return None


class StartupClock:
    def __init__(self):
        self.stages: dict[str, float] = {}
        age = process_age_ms()
        if age is not None:
            self.stages["process start + imports"] = age
        self._last = time.perf_counter()

    def stage(self, name: str) -> None:
        now = time.perf_counter()
        self.stages[name] = (now - self._last) * 1000.0
        self._last = now

    def split(self, name: str, parts: dict[str, float]) -> None:
        """Replace stage `name` by its measured parts plus what is left of it."""
        total = self.stages.pop(name)
        for part, ms in parts.items():
            self.stages[part] = ms
        self.stages[f"{name} (rest)"] = max(0.0, total - sum(parts.values()))

    def line(self, renderer_name: str) -> str:
        parts = ", ".join(f"{name} {ms:.0f} ms" for name, ms in self.stages.items())
        return f"startup on {renderer_name} (wall clock): {parts}; total {sum(self.stages.values()) / 1000.0:.2f} s"
