"""Offscreen render targets: a multisampled colour+depth framebuffer resolved into a texture.

The window path renders into the same kind of target and blits it to the screen, so headless
images and window screenshots go through one code path.
"""

from __future__ import annotations

import moderngl
import numpy as np

from tessera.errors import TesseraError
from tessera.gl.debug import label


GL_SRGB8_ALPHA8 = 0x8C43


class OffscreenTarget:
    """`srgb`: colour stored as sRGB (GL_SRGB8_ALPHA8), so a pass drawing with
    GL_FRAMEBUFFER_SRGB on writes linear light encoded for display (the linear colour
    pipeline, renderer.py); with it off, values are written and read back as they are."""

    def __init__(self, ctx, size: tuple[int, int], samples: int = 4, name: str = "main", srgb: bool = False):
        self.ctx = ctx
        self.size = (max(1, int(size[0])), max(1, int(size[1])))
        self.samples = min(int(samples), ctx.max_samples) if samples > 1 else 0  # what was asked for
        self.srgb = srgb
        if srgb:  # moderngl's renderbuffers take no internal format; a (multisample) texture does
            self.color_rb = ctx.texture(self.size, 4, samples=self.samples, internal_format=GL_SRGB8_ALPHA8)
        else:
            self.color_rb = ctx.renderbuffer(self.size, 4, samples=self.samples)
        self.depth_rb = ctx.depth_renderbuffer(self.size, samples=self.samples)
        self.fbo = complete_framebuffer(ctx, self.size, self.samples, [self.color_rb], self.depth_rb)
        self.samples_used = samples_of(ctx, self.fbo)  # what the driver made of it (llvmpipe: 2 -> 4)
        # Single-sample resolve target that later passes (and readback) can sample.
        self.resolved = ctx.texture(self.size, 4, internal_format=GL_SRGB8_ALPHA8 if srgb else None)
        self.resolve_fbo = complete_framebuffer(ctx, self.size, 0, [self.resolved])
        label(self.fbo, f"{name} target ({self.samples}x)")
        label(self.resolved, f"{name} resolved")

    def use(self) -> None:
        self.fbo.use()
        self.ctx.viewport = (0, 0, *self.size)

    def resolve(self) -> None:
        self.ctx.copy_framebuffer(self.resolve_fbo, self.fbo)

    def read_rgb(self) -> np.ndarray:
        """The resolved image, top row first, as an (H, W, 3) uint8 array."""
        self.resolve()
        return rgb_top_row_first(self.resolve_fbo.read(components=3, alignment=1), self.size)

    def release(self) -> None:
        unbind_framebuffers(self.ctx)
        for obj in (self.fbo, self.resolve_fbo, self.color_rb, self.depth_rb, self.resolved):
            obj.release()


def check_target_size(ctx, size: tuple[int, int]) -> None:
    """A frame of `size` must fit the driver's largest renderbuffer, texture and viewport: past
    them GL fails later and less clearly (an incomplete framebuffer, a clipped viewport)."""
    limits = {"GL_MAX_RENDERBUFFER_SIZE": ctx.info["GL_MAX_RENDERBUFFER_SIZE"],
              "GL_MAX_TEXTURE_SIZE": ctx.info["GL_MAX_TEXTURE_SIZE"],
              "GL_MAX_VIEWPORT_DIMS": min(ctx.info["GL_MAX_VIEWPORT_DIMS"])}
    name, limit = min(limits.items(), key=lambda item: item[1])
    if max(size) > limit:
        raise TesseraError("--size", f"{size[0]}x{size[1]} is larger than this renderer allows ({name} is {limit})")


def complete_framebuffer(ctx, size: tuple[int, int], samples: int, colors: list, depth=None):
    """A framebuffer of the attachments, or a one-line error saying the frame is too large for the
    driver: within the GL limits a driver may still refuse the memory (llvmpipe: one resource
    must stay under a few GiB, so 16384x16384 with MSAA 4 is refused)."""
    check_target_size(ctx, size)
    try:
        return ctx.framebuffer(color_attachments=colors, depth_attachment=depth)
    except moderngl.Error as exc:
        per_pixel = (4 + (4 if depth is not None else 0)) * max(samples, 1)
        gib = size[0] * size[1] * per_pixel / 2**30
        msaa = f", MSAA {samples}x" if samples > 1 else ""
        raise TesseraError("--size", f"the renderer could not make a {size[0]}x{size[1]} frame{msaa} "
                                     f"(~{gib:.1f} GiB: {exc}); use a smaller --size or --msaa 0") from None


def rgb_top_row_first(data: bytes, size: tuple[int, int]) -> np.ndarray:
    """Tightly packed RGB rows as GL reads them (bottom row first) as an (H, W, 3) uint8 array, top row first."""
    width, height = size
    image = np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)
    return np.ascontiguousarray(image[::-1])


def samples_of(ctx, fbo) -> int:
    """The samples per pixel GL gave `fbo`: a driver may round a request up (llvmpipe makes
    every multisampled target 4x), so what is reported is read back, not what was asked."""
    from OpenGL import GL

    previous = ctx.fbo
    fbo.use()
    samples = int(GL.glGetIntegerv(GL.GL_SAMPLES))
    if previous is not None:
        previous.use()
    return samples


def msaa_text(asked: int, used: int) -> str:
    """`MSAA 4x`, with what was asked for where the driver gave another count: `MSAA 4x (asked 8x)`."""
    def name(samples: int) -> str:
        return f"{samples}x" if samples > 1 else "off"

    shown = f"MSAA {name(used)}"
    return shown if name(asked) == name(used) else f"{shown} (asked {name(asked)})"


def unbind_framebuffers(ctx) -> None:
    """Bind framebuffer 0 before releasing a framebuffer: moderngl re-binds "the current
    framebuffer" after creating the next one, and a deleted name there is a GL error."""
    ctx.detect_framebuffer(0).use()


def blit(ctx, source, source_size: tuple[int, int], destination, destination_size: tuple[int, int]) -> None:
    """Copy `source`'s colour into `destination` (framebuffers), scaled to its size with bilinear
    filtering, or a multisample resolve where the sizes agree (GL allows no scaling from a
    multisampled source). moderngl's copy_framebuffer does not scale; this is glBlitFramebuffer."""
    from OpenGL import GL

    GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, source.glo)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, destination.glo)
    GL.glBlitFramebuffer(0, 0, *source_size, 0, 0, *destination_size, GL.GL_COLOR_BUFFER_BIT,
                         GL.GL_LINEAR if source_size != destination_size else GL.GL_NEAREST)
    destination.use()  # both bindings back to one framebuffer moderngl knows is bound
