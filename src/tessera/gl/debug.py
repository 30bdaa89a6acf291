"""KHR_debug output routed to Python logging, with counts tests can assert on.

moderngl gives us debug groups (`ctx.debug_scope`) and object labels (`obj.label`) but not the
message callback, so that one call goes through PyOpenGL. Mesa emits messages without a debug
context once GL_DEBUG_OUTPUT is enabled; NVIDIA only reliably does with one, so the GLFW window
asks for a debug context when `debug=True`. The headless context cannot: glcontext's EGL
backend creates it from fixed attributes (version, core profile) with no debug flag, so there
`debug=True` enables the output and installs the callback only (enough on Mesa; see
tests/gl/test_gl_hygiene.py).
"""

from __future__ import annotations

import logging
import os
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field

log = logging.getLogger("tessera.gl")

_GL_DEBUG_TYPE_ERROR = 0x824C
_GL_DEBUG_SOURCE_SHADER_COMPILER = 0x8248
_GL_DEBUG_SEVERITY_HIGH = 0x9146
_GL_DEBUG_SEVERITY_MEDIUM = 0x9147
_GL_DEBUG_SEVERITY_LOW = 0x9148
_GL_DEBUG_SEVERITY_NOTIFICATION = 0x826B
_WARNING_SEVERITIES = {_GL_DEBUG_SEVERITY_HIGH, _GL_DEBUG_SEVERITY_MEDIUM}


def opengl_module(platform: str):
    """Import PyOpenGL's GL for the given window-system platform ('egl' or 'glx').

    PyOpenGL picks its function loader once, at first import, from PYOPENGL_PLATFORM; a headless
    EGL context needs eglGetProcAddress. Per-call error checking is off: the debug callback and
    moderngl's own checks report errors, and checking would raise inside unrelated calls.
    """
    previous = os.environ.get("PYOPENGL_PLATFORM")
    if previous is None:
        os.environ["PYOPENGL_PLATFORM"] = platform
    try:
        import OpenGL

        OpenGL.ERROR_CHECKING = False
        from OpenGL import GL
    finally:
        # Only this process' first import reads it; left set, it would leak into every child
        # process (a `tessera view` started from here would load GL through EGL for GLX).
        if previous is None:
            del os.environ["PYOPENGL_PLATFORM"]
    return GL


@dataclass
class DebugLog:
    """Receives KHR_debug messages; keeps counts and the most recent messages."""

    errors: int = 0
    warnings: int = 0
    recent: deque = field(default_factory=lambda: deque(maxlen=64))
    _callback: object = None

    def install(self, GL) -> bool:
        if not bool(GL.glDebugMessageCallback):
            return False

        @GL.GLDEBUGPROC
        def on_message(source, type_, id_, severity, length, message, user):
            self.record(type_, severity, _as_text(message, length), source)

        self._callback = on_message  # keep the ctypes thunk alive as long as the context
        GL.glEnable(GL.GL_DEBUG_OUTPUT)
        GL.glEnable(GL.GL_DEBUG_OUTPUT_SYNCHRONOUS)  # messages arrive inside the failing call
        GL.glDebugMessageCallback(on_message, None)
        return True

    def record(self, type_: int, severity: int, text: str, source: int = 0) -> None:
        if source == _GL_DEBUG_SOURCE_SHADER_COMPILER:
            # The shader pipeline reports these with the real file and line; counting them as
            # GL errors too would blame the driver for the user's shader.
            log.debug("GL shader compiler: %s", text)
            return
        if type_ == _GL_DEBUG_TYPE_ERROR:
            self.errors += 1
            self.recent.append(("error", text))
            log.error("GL: %s", text)
        elif severity in _WARNING_SEVERITIES:
            self.warnings += 1
            self.recent.append(("warning", text))
            log.warning("GL: %s", text)
        elif severity != _GL_DEBUG_SEVERITY_NOTIFICATION:
            log.info("GL: %s", text)
        else:
            log.debug("GL: %s", text)

    def note_error_flag(self, flag: str) -> None:
        """glGetError's flag after a frame. With the callback installed the error was already
        counted and logged when it happened; without it, this is the only trace, so count it."""
        if flag != "GL_NO_ERROR" and self._callback is None:
            self.errors += 1
            self.recent.append(("error", flag))
            log.error("GL error flag after a frame: %s", flag)

    def counts(self) -> dict[str, int]:
        return {"errors": self.errors, "warnings": self.warnings}

    def reset(self) -> None:
        self.errors = self.warnings = 0
        self.recent.clear()


def _as_text(message, length: int) -> str:
    raw = message if isinstance(message, bytes) else bytes(message)
    if length >= 0:
        raw = raw[:length]
    # Drivers end some messages with a newline (Mesa's "FBO incomplete"): one log line each.
    return raw.decode("utf-8", "replace").rstrip("\x00").strip()


def label(gl_object, name: str) -> None:
    """Name a GL object for RenderDoc/apitrace; a no-op where labels are unsupported."""
    if gl_object is not None and gl_object.ctx.supports_labels:
        # moderngl raises if glGetError reports anything after labelling, even an earlier
        # call's error (already counted by the KHR_debug log): clear the flag first.
        gl_object.ctx.error
        gl_object.label = name[: gl_object.ctx.max_label_length - 1]


@contextmanager
def pass_group(mgl_ctx, name: str):
    """One debug group per pass, so a captured frame reads as its passes."""
    with mgl_ctx.debug_scope(name):
        yield
