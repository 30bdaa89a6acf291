"""What produced the numbers: GPU/driver, CPU, OS, Python and package versions, the settings
that move software-rasterizer results (llvmpipe thread count, CPU frequency governor), and how
busy the machine was while it measured (`CpuUsage`: other processes' CPU time, load average)."""

from __future__ import annotations

import os
import platform
import time
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

REPORTED_PACKAGES = ("moderngl", "glcontext", "PyOpenGL", "glfw", "numpy", "PyGLM", "Pillow", "matplotlib", "rich")
# Environment variables that change how fast Mesa's software rasterizer runs.
REPORTED_ENVIRONMENT = ("LP_NUM_THREADS", "GALLIUM_DRIVER", "LIBGL_ALWAYS_SOFTWARE", "MESA_GL_VERSION_OVERRIDE",
                        "__GL_SYNC_TO_VBLANK", "vblank_mode", "TESSERA_EGL_DEVICE")


def device_info(caps, context_kind: str) -> dict:
    return {
        "vendor": caps.vendor,
        "renderer": caps.renderer,
        "driver": getattr(caps, "driver", None) or "unknown",
        "gl_version": caps.gl_version,
        "glsl_version": caps.glsl_version,
        "software": bool(caps.software),
        "context": context_kind,
        "cpu": cpu_model(),
        "cpu_count": os.cpu_count() or 0,
        "cpu_governor": cpu_governor(),
        "load_average": load_average(),
        "os": platform.platform(),
        "python": platform.python_version(),
        "packages": package_versions(),
        "environment": {name: os.environ[name] for name in REPORTED_ENVIRONMENT if name in os.environ},
    }


def cpu_model() -> str:
    """The CPU's marketing name; platform.processor() is often empty or just 'x86_64' on Linux."""
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            key, _, value = line.partition(":")
            if key.strip() in ("model name", "Hardware", "Processor") and value.strip():
                return value.strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def load_average() -> list[float] | None:
    """1, 5 and 15 minute load averages now (bench stores the ones from before its run): a busy
    machine explains noisy numbers."""
    try:
        return [round(v, 2) for v in os.getloadavg()]
    except (OSError, AttributeError):
        return None


def cpu_governor() -> str | None:
    try:
        return Path("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor").read_text().strip() or None
    except OSError:
        return None  # containers and VMs often hide cpufreq


def package_versions() -> dict[str, str]:
    versions = {}
    for name in ("tessera", *REPORTED_PACKAGES):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


# /proc/stat columns that are CPU work (guest time is already inside user); idle and iowait are not.
_BUSY_COLUMNS = {"user": 0, "nice": 1, "system": 2, "irq": 5, "softirq": 6, "steal": 7}


@dataclass(frozen=True)
class CpuUsage:
    """A snapshot to subtract: busy CPU seconds on the CPUs this process may use, its own CPU
    seconds (every thread: llvmpipe's rasterizer threads are ours), and the wall clock."""

    wall_s: float
    busy_s: float | None  # None where /proc/stat is unreadable (not Linux)
    steal_s: float | None
    own_s: float
    cpus: int
    load_average: list[float] | None

    @classmethod
    def now(cls) -> "CpuUsage":
        cpus = _usable_cpus()
        busy, steal = _proc_stat_busy(cpus)
        times = os.times()
        return cls(time.monotonic(), busy, steal, times.user + times.system, len(cpus), load_average())

    def busy_since(self, start: "CpuUsage") -> dict:
        """What other processes did between `start` and this snapshot (device.busy in a result)."""
        wall = max(self.wall_s - start.wall_s, 1e-9)
        own = max(0.0, self.own_s - start.own_s)
        other = steal = share = None
        if self.busy_s is not None and start.busy_s is not None:
            other = max(0.0, self.busy_s - start.busy_s - own)  # clock ticks: ~10 ms granularity
            steal = max(0.0, self.steal_s - start.steal_s)
            share = other / (wall * self.cpus)
        return {"wall_s": round(wall, 3), "cpus": self.cpus, "own_cpu_s": round(own, 3),
                "other_cpu_s": None if other is None else round(other, 3),
                "other_cpu_share": None if share is None else round(share, 4),
                "steal_s": None if steal is None else round(steal, 3),
                "load_average_start": start.load_average, "load_average_end": self.load_average}


def _usable_cpus() -> list[int]:
    try:
        return sorted(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return list(range(os.cpu_count() or 1))


def _proc_stat_busy(cpus: list[int]) -> tuple[float | None, float | None]:
    """Busy and steal seconds summed over `cpus` (a container's CPUs, not the whole host's)."""
    try:
        lines = Path("/proc/stat").read_text().splitlines()
        ticks = os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, AttributeError):
        return None, None
    wanted = {f"cpu{i}" for i in cpus}
    busy = steal = found = 0
    for line in lines:
        name, *columns = line.split() or ("",)
        if name in wanted:
            found += 1
            values = [int(v) for v in columns]
            busy += sum(values[i] for i in _BUSY_COLUMNS.values() if i < len(values))
            steal += values[_BUSY_COLUMNS["steal"]] if len(values) > _BUSY_COLUMNS["steal"] else 0
    if not found:
        return None, None
    return busy / ticks, steal / ticks
