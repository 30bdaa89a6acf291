"""What produced the numbers: GPU/driver, CPU, OS, Python and package versions, and the
settings that move software-rasterizer results (llvmpipe thread count, CPU frequency governor)."""

from __future__ import annotations

import os
import platform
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
    """1, 5 and 15 minute load averages when the run started: a busy machine explains noisy numbers."""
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
