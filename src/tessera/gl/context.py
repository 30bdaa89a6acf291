"""OpenGL contexts: a GLFW window and a headless EGL context behind one `GLContext` type.

The rest of tessera only sees `GLContext`: a moderngl context, the renderer's capabilities, and
the KHR_debug log. Whether pixels end up in a window or an offscreen framebuffer is decided by
the caller (the viewer or `tessera render`), never by the passes.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass

import moderngl

from tessera.errors import TesseraError
from tessera.gl.debug import DebugLog, opengl_module

REQUIRED_GL = (4, 3)
REQUIRED_VERSION_CODE = REQUIRED_GL[0] * 100 + REQUIRED_GL[1] * 10

# Renderer-string fragments of software rasterizers. On these, tessellated draws are chunked
# and frames are timed with the CPU clock around glFinish (see tessera.gl.timing).
SOFTWARE_RENDERERS = ("llvmpipe", "softpipe", "swrast", "swiftshader", "lavapipe", "software")

# The extensions `tessera info` reports, by what they give us.
REPORTED_EXTENSIONS = {
    "s3tc": "GL_EXT_texture_compression_s3tc",
    "rgtc": "GL_ARB_texture_compression_rgtc",
    "bptc": "GL_ARB_texture_compression_bptc",
    "timer_query": "GL_ARB_timer_query",
    "pipeline_statistics": "GL_ARB_pipeline_statistics_query",
    "khr_debug": "GL_KHR_debug",
    "tessellation": "GL_ARB_tessellation_shader",
}

_GL_MAX_TESS_GEN_LEVEL = 0x8E7E
_GL_MAX_PATCH_VERTICES = 0x8E7D
_GL_MAX_TEXTURE_SIZE = 0x0D33
_GL_MAX_SAMPLES = 0x8D57
_GL_SHADING_LANGUAGE_VERSION = 0x8B8C


@dataclass(frozen=True)
class Capabilities:
    vendor: str
    renderer: str
    gl_version: str
    version_code: int
    glsl_version: str
    context_kind: str
    driver: str
    software: bool
    max_tess_gen_level: int
    max_patch_vertices: int
    max_texture_size: int
    max_samples: int
    extensions: dict

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def has_tessellation(self) -> bool:
        # Core since 4.0; a context below that may still expose the ARB extension.
        return self.version_code >= 400 or self.extensions["tessellation"]


class GLContext:
    """A moderngl context with its capabilities and debug log; release() frees it."""

    def __init__(self, ctx: moderngl.Context, kind: str, platform: str, debug: bool):
        self.ctx = ctx
        self.kind = kind
        self.GL = opengl_module(platform)
        self.debug = DebugLog()
        if debug:
            self.debug.install(self.GL)
        self.caps = read_capabilities(ctx, kind, self.GL)

    @property
    def software(self) -> bool:
        return self.caps.software

    def release(self) -> None:
        if self.ctx is not None:
            self.ctx.release()
            self.ctx = None


def read_capabilities(ctx: moderngl.Context, kind: str, GL) -> Capabilities:
    info = ctx.info
    renderer = info.get("GL_RENDERER", "unknown")
    extensions = ctx.extensions

    def integer(name: int) -> int:
        value = GL.glGetIntegerv(name)
        return int(value if not hasattr(value, "__len__") else value[0])

    return Capabilities(
        vendor=info.get("GL_VENDOR", "unknown"),
        renderer=renderer,
        gl_version=info.get("GL_VERSION", "unknown"),
        version_code=ctx.version_code,
        glsl_version=_gl_string(GL, _GL_SHADING_LANGUAGE_VERSION),
        context_kind=kind,
        driver=driver_name(info.get("GL_VENDOR", ""), renderer, info.get("GL_VERSION", "")),
        software=any(s in renderer.lower() for s in SOFTWARE_RENDERERS),
        max_tess_gen_level=integer(_GL_MAX_TESS_GEN_LEVEL),
        max_patch_vertices=integer(_GL_MAX_PATCH_VERTICES),
        max_texture_size=integer(_GL_MAX_TEXTURE_SIZE),
        max_samples=integer(_GL_MAX_SAMPLES),
        extensions={key: name in extensions for key, name in REPORTED_EXTENSIONS.items()},
    )


# Renderer-string fragments that name a Mesa driver, checked in order (zink wraps another name).
_MESA_DRIVERS = ("llvmpipe", "softpipe", "swrast", "virgl", "d3d12", "radeonsi", "r600", "nouveau", "iris", "crocus",
                 "panfrost", "freedreno", "v3d", "asahi")


def driver_name(vendor: str, renderer: str, gl_version: str) -> str:
    """Which OpenGL driver this is, from the strings every context reports.

    GL has no query for the driver itself; Mesa's renderer strings name it (llvmpipe, zink's
    "zink (…)" around the Vulkan device it runs on), and vendors' own drivers name the vendor."""
    lowered = renderer.lower()
    if lowered.startswith("zink"):
        inner = renderer[renderer.find("(") + 1:renderer.rfind(")")] if "(" in renderer else ""
        on = "lavapipe" if "llvmpipe" in inner.lower() else inner or "Vulkan"
        return f"zink (GL on Vulkan: {on})"
    for name in _MESA_DRIVERS:
        if name in lowered or name == vendor.lower():
            return name
    if "swiftshader" in lowered:
        return "swiftshader"
    if "nvidia" in vendor.lower():
        return "nvidia"
    if "mesa" in gl_version.lower():
        if "amd" in vendor.lower() or "radeon" in lowered:
            return "radeonsi"
        if "intel" in lowered or "intel" in vendor.lower():
            return "iris or crocus (Mesa Intel)"
        return "mesa"
    return vendor or "unknown"


def _gl_string(GL, name: int) -> str:
    value = GL.glGetString(name)
    return value.decode("ascii", "replace") if value else "unknown"


def require_capabilities(caps: Capabilities) -> None:
    """Stop with one line naming what is missing and what the renderer offers."""
    missing = []
    if caps.version_code < REQUIRED_VERSION_CODE:
        missing.append("OpenGL %d.%d core" % REQUIRED_GL)
    if not caps.has_tessellation:
        missing.append("tessellation shaders")
    if missing:
        raise TesseraError(
            caps.renderer,
            f"tessera needs {' and '.join(missing)}; this renderer offers OpenGL {caps.gl_version}"
            f" (GLSL {caps.glsl_version})",
        )


ZINK_ENVIRONMENT = {"LIBGL_ALWAYS_SOFTWARE": "1", "MESA_LOADER_DRIVER_OVERRIDE": "zink"}


def _context_hint() -> str:
    """What to install or set, for the driver the environment asks Mesa for."""
    asked = os.environ.get("MESA_LOADER_DRIVER_OVERRIDE") or os.environ.get("GALLIUM_DRIVER")
    if asked == "zink":
        missing = [f"{k}={v}" for k, v in ZINK_ENVIRONMENT.items() if os.environ.get(k) != v]
        return ("zink (GL on Vulkan) needs Mesa's Vulkan drivers (Debian: mesa-vulkan-drivers)"
                + (f" and, headless on lavapipe, {' '.join(missing)}" if missing else ""))
    return "install Mesa's EGL (libegl1 libegl-mesa0 libgl1-mesa-dri)"


def create_headless(*, debug: bool = True, check: bool = True) -> GLContext:
    """A headless EGL context: Mesa's surfaceless/software device or a GPU's EGL device.

    TESSERA_EGL_DEVICE picks the EGL device by index when a machine has several. `debug=True`
    turns KHR_debug output on and counts its messages; it is not a debug *context* (glcontext's
    EGL backend offers no such option), which Mesa does not need to report errors.
    """
    device_index = int(os.environ.get("TESSERA_EGL_DEVICE", "0"))
    try:
        # Ask for the lowest version moderngl accepts so an old renderer can be *reported*,
        # not just refused with moderngl's own message.
        ctx = moderngl.create_context(standalone=True, backend="egl", require=330, device_index=device_index)
    except Exception as exc:  # glcontext raises plain Exceptions with EGL's reason
        raise TesseraError("EGL", f"cannot create a headless OpenGL context ({exc}); {_context_hint()}") from None
    context = GLContext(ctx, "headless-egl", "egl", debug)
    if check:
        try:
            require_capabilities(context.caps)
        except TesseraError:
            context.release()
            raise
    return context
