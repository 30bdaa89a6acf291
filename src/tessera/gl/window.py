"""A GLFW window with an OpenGL 4.3 core context (4x MSAA, vsync switchable, resizable).

The window owns its `GLContext`; the viewer asks it each frame for the framebuffer size, which
is 0x0 while minimised: callers skip drawing then instead of creating zero-sized targets.

The sizes are remembered from GLFW's resize callbacks (delivered by `poll_events`), not asked of
the display: on X11 each glfwGetWindowSize / glfwGetFramebufferSize is a round trip to the X
server, and the viewer's frame asked four times -- a wait on another process each, the longer
the busier the machine (under Xvfb, ~0.5 ms apiece with the CPUs loaded).
"""

from __future__ import annotations

import os

import moderngl

from tessera.errors import TesseraError
from tessera.gl.context import REQUIRED_GL, GLContext, require_capabilities

NO_DISPLAY_MESSAGE = "no display ($DISPLAY and $WAYLAND_DISPLAY are unset); use `tessera render` for a headless image"


def display_available() -> bool:
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


class Window:
    def __init__(self, width: int, height: int, title: str = "tessera", *, msaa: int = 4,
                 vsync: bool = True, debug: bool = True, visible: bool = True):
        if not display_available():
            raise TesseraError("view", NO_DISPLAY_MESSAGE)
        import glfw

        self.glfw = glfw
        if not glfw.init():
            raise TesseraError("view", f"GLFW could not open the display {os.environ.get('DISPLAY', '')!r}; "
                               "use `tessera render` for a headless image")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, REQUIRED_GL[0])
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, REQUIRED_GL[1])
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.OPENGL_DEBUG_CONTEXT, debug)
        glfw.window_hint(glfw.SAMPLES, msaa)
        glfw.window_hint(glfw.RESIZABLE, True)
        glfw.window_hint(glfw.VISIBLE, visible)
        self.handle = glfw.create_window(width, height, title, None, None)
        if not self.handle:
            glfw.terminate()
            raise TesseraError("view", "the display offers no OpenGL %d.%d core context" % REQUIRED_GL)
        glfw.make_context_current(self.handle)
        self.refresh_sizes()
        glfw.set_framebuffer_size_callback(self.handle, self._on_framebuffer_size)
        glfw.set_window_size_callback(self.handle, self._on_window_size)
        self.set_vsync(vsync)
        self.context = GLContext(moderngl.create_context(require=330), "window-glfw", "glx", debug)
        require_capabilities(self.context.caps)

    def set_vsync(self, on: bool) -> None:
        self.vsync = on
        self.glfw.swap_interval(1 if on else 0)

    def framebuffer_size(self) -> tuple[int, int]:
        """In pixels, as of the last poll (or `refresh_sizes`)."""
        return self._framebuffer_size

    def window_size(self) -> tuple[int, int]:
        """In screen coordinates (a HiDPI screen has two pixels to one), as of the last poll."""
        return self._window_size

    def framebuffer_scale(self) -> tuple[float, float]:
        """Framebuffer pixels per screen coordinate in x and y (1 where the window has no size)."""
        (fb_w, fb_h), (w, h) = self._framebuffer_size, self._window_size
        return (fb_w / w, fb_h / h) if w > 0 and h > 0 else (1.0, 1.0)

    def refresh_sizes(self) -> None:
        """Ask the display now, e.g. right after asking it for a new size, before the event of
        the change has been polled."""
        self._framebuffer_size = tuple(self.glfw.get_framebuffer_size(self.handle))
        self._window_size = tuple(self.glfw.get_window_size(self.handle))

    def _on_framebuffer_size(self, handle, width: int, height: int) -> None:
        self._framebuffer_size = (int(width), int(height))

    def _on_window_size(self, handle, width: int, height: int) -> None:
        self._window_size = (int(width), int(height))

    def minimised(self) -> bool:
        width, height = self.framebuffer_size()
        return width == 0 or height == 0

    def should_close(self) -> bool:
        return bool(self.glfw.window_should_close(self.handle))

    def swap_and_poll(self) -> None:
        self.glfw.swap_buffers(self.handle)
        self.glfw.poll_events()

    def close(self) -> None:
        if self.handle:
            self.context.release()
            self.glfw.destroy_window(self.handle)
            self.glfw.terminate()
            self.handle = None
