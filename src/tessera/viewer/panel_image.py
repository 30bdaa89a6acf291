"""The panel's last rendered image, composited again on frames where nothing it shows changed.

imgui redraws its windows from scratch every frame: on llvmpipe the panel (a 0.85-alpha window
over a third of the window, its glyphs and the frame-time plot) cost ~7 ms of a ~38 ms frame
(benchmarks/README.md), 5 of them rasterizing. Between inputs the viewer rebuilds it a few times
a second (its figures) and otherwise draws this image: one textured rectangle, only where the
panel's windows are.

The image is imgui's output with premultiplied alpha over a transparent target: colour blended
as imgui blends it (SRC_ALPHA, ONE_MINUS_SRC_ALPHA), alpha accumulated with (ONE,
ONE_MINUS_SRC_ALPHA), so that drawing it with (ONE, ONE_MINUS_SRC_ALPHA) over the scene gives
what imgui drawn over the scene gives (to 8-bit rounding). imgui_bundle's renderer sets its own
blend function, so while it draws into the image its module sees a GL whose glBlendFunc also
sets that alpha function (`_SeparateAlphaGL`).
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from tessera.gl.debug import label
from tessera.gl.programs import SHADER_ROOT
from tessera.gl.targets import unbind_framebuffers

FRAGMENT = """#version 430
uniform sampler2D u_image;
out vec4 color;
void main() { color = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0); }
"""


@dataclass
class PanelRebuilds:
    """When the panel must be built afresh rather than its image drawn again: in the frames
    after an input (`fresh` of them: imgui answers a click in the frame after it), when what it
    shows changed (`showing`: anything comparable), and every `period_s` for its figures."""

    period_s: float
    fresh_frames: int
    fresh: int = 0
    built: tuple | None = None  # (when, showing) of the last build

    def input(self) -> None:
        self.fresh = self.fresh_frames

    def needed(self, now: float, showing) -> bool:
        """For this frame; a True counts as this frame's build."""
        fresh, self.fresh = self.fresh, max(0, self.fresh - 1)
        if not fresh and self.built is not None and self.built[1] == showing and now - self.built[0] < self.period_s:
            return False
        self.built = (now, showing)
        return True


class PanelImage:
    """A window-sized premultiplied RGBA image of imgui's windows and the rectangle they cover."""

    def __init__(self, ctx):
        self.ctx = ctx
        vertex = (SHADER_ROOT / "debug" / "fullscreen.vert").read_text()  # the shared full-screen triangle
        self.program = ctx.program(vertex_shader=vertex, fragment_shader=FRAGMENT)
        self.vao = ctx.vertex_array(self.program, [])
        self.texture = self.fbo = None
        self.size: tuple[int, int] | None = None
        self.covered: tuple[int, int, int, int] | None = None  # x, y, w, h from the bottom left

    def capture(self, backend, draw_data, size: tuple[int, int]) -> None:
        """Render imgui's draw data into the image (a new one where the window's size changed)."""
        if size != self.size:
            self._make(size)
        previous = self.ctx.fbo
        self.fbo.use()
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)
        _render_with_separate_alpha(backend, draw_data)
        self.covered = _covered(draw_data, size)
        previous.use()

    def composite(self) -> None:
        """Draw the image over the bound framebuffer, where the panel's windows were."""
        if self.covered is None:
            return
        ctx = self.ctx
        ctx.viewport = (0, 0, *self.size)
        ctx.enable_only(moderngl.BLEND)
        ctx.blend_func = moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA
        ctx.scissor = self.covered
        self.texture.use(0)
        self.program["u_image"] = 0
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.scissor = None
        ctx.disable(moderngl.BLEND)

    def _make(self, size: tuple[int, int]) -> None:
        self._release_target()
        self.texture = self.ctx.texture(size, 4)
        self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = self.ctx.framebuffer(color_attachments=[self.texture])
        label(self.texture, "panel image")
        self.size = size

    def _release_target(self) -> None:
        if self.fbo is not None:
            unbind_framebuffers(self.ctx)
            self.fbo.release()
            self.texture.release()
        self.texture = self.fbo = self.size = None

    def release(self) -> None:
        self._release_target()
        self.vao.release()
        self.program.release()


def _covered(draw_data, size: tuple[int, int]) -> tuple[int, int, int, int] | None:
    """The box around every vertex imgui drew (framebuffer pixels), as a GL scissor box. Not the
    commands' clip rectangles: a window's first command is clipped to the whole display."""
    import ctypes

    import numpy as np
    from imgui_bundle import imgui

    x0 = y0 = float("inf")
    x1 = y1 = float("-inf")
    for commands in draw_data.cmd_lists:
        count = commands.vtx_buffer.size()
        if not count:
            continue
        raw = (ctypes.c_ubyte * (count * imgui.VERTEX_SIZE)).from_address(commands.vtx_buffer.data_address())
        first = imgui.VERTEX_BUFFER_POS_OFFSET // 4  # ImDrawVert's pos: two floats
        positions = np.frombuffer(raw, dtype=np.float32).reshape(count, imgui.VERTEX_SIZE // 4)[:, first:first + 2]
        (left, top), (right, bottom) = positions.min(axis=0), positions.max(axis=0)
        x0, y0, x1, y1 = min(x0, left), min(y0, top), max(x1, right), max(y1, bottom)
    scale_x, scale_y = draw_data.framebuffer_scale.x, draw_data.framebuffer_scale.y
    width, height = size
    x0, y0 = max(0, int(x0 * scale_x)), max(0, int(y0 * scale_y))
    x1, y1 = min(width, int(x1 * scale_x) + 1), min(height, int(y1 * scale_y) + 1)
    if x0 >= x1 or y0 >= y1:
        return None
    return x0, height - y1, x1 - x0, y1 - y0


class _SeparateAlphaGL:
    """PyOpenGL's GL module as imgui_bundle's renderer uses it, but for glBlendFunc, which also
    sets the alpha blend function the premultiplied image needs."""

    def __init__(self, gl):
        self._gl = gl

    def __getattr__(self, name):
        return getattr(self._gl, name)

    def glBlendFunc(self, source, destination):
        self._gl.glBlendFuncSeparate(source, destination, self._gl.GL_ONE, self._gl.GL_ONE_MINUS_SRC_ALPHA)


def _render_with_separate_alpha(backend, draw_data) -> None:
    from imgui_bundle.python_backends import opengl_backend_programmable as renderer_module

    gl = renderer_module.gl
    assert not isinstance(gl, _SeparateAlphaGL)
    renderer_module.gl = _SeparateAlphaGL(gl)
    try:
        backend.render(draw_data)
    finally:
        renderer_module.gl = gl
