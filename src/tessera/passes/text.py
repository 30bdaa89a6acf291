"""Bitmap-font text (the `text` technique, shaders/text/): the baked atlas drawn as screen-space
quads.

The overlay says what is on screen and how fast it was drawn: the renderer, the active
techniques, view and LOD policy, and — when the caller measured them — FPS and frame time with
the way they were timed (a figure without its method is not reported).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import moderngl
import numpy as np

from tessera.errors import TesseraError
from tessera.gl.debug import label, pass_group
from tessera.gl.uniforms import set_uniforms
from tessera.passes.technique import NEVER, Technique

FONT_UNIT = 4
SHADOW_OFFSET = (1.0, 1.0)
MARGIN = 8


@dataclass(frozen=True)
class Glyph:
    x: int
    y: int
    w: int
    h: int
    bearing_x: float
    bearing_y: float
    advance: float


@dataclass
class FontMetrics:
    glyphs: dict[str, Glyph]
    line_height: float
    ascent: float
    atlas_size: tuple[int, int]


def load_metrics(path: Path) -> FontMetrics:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        glyphs = {chr(int(code)): Glyph(int(g["x"]), int(g["y"]), int(g["w"]), int(g["h"]), float(g["bearing_x"]),
                                        float(g["bearing_y"]), float(g["advance"])) for code, g in data["glyphs"].items()}
        return FontMetrics(glyphs, float(data["line_height"]), float(data["ascent"]), tuple(data["atlas_size"]))
    except (OSError, ValueError, KeyError, TypeError, OverflowError, RecursionError) as exc:
        raise TesseraError(path, f"not a tessera.font/1 metrics file ({exc.__class__.__name__}: {exc})") from None


def text_scale(height: int) -> float:
    """The atlas is baked for 720-line frames; smaller frames get proportionally smaller text."""
    return min(1.0, max(0.4, height / 720.0))


def layout(text_lines: list[str], font: FontMetrics, origin=(MARGIN, MARGIN), scale: float = 1.0) -> np.ndarray:
    """Two triangles per glyph: rows of (pixel x, pixel y, u, v), y down from the top-left."""
    aw, ah = font.atlas_size
    quads = []
    y = origin[1] + font.ascent * scale
    for line in text_lines:
        x = float(origin[0])
        for char in line:
            glyph = font.glyphs.get(char) or font.glyphs.get("?")
            if glyph is None:
                continue
            if glyph.w and glyph.h:
                x0, y0 = x + glyph.bearing_x * scale, y - glyph.bearing_y * scale
                x1, y1 = x0 + glyph.w * scale, y0 + glyph.h * scale
                u0, v0, u1, v1 = glyph.x / aw, glyph.y / ah, (glyph.x + glyph.w) / aw, (glyph.y + glyph.h) / ah
                quads += [(x0, y0, u0, v0), (x1, y0, u1, v0), (x0, y1, u0, v1),
                          (x1, y0, u1, v0), (x1, y1, u1, v1), (x0, y1, u0, v1)]
            x += glyph.advance * scale
        y += font.line_height * scale
    return np.array(quads, dtype=np.float32).reshape(-1, 4)


def hud_lines(frame, hud: dict, renderer_name: str, samples_used: int | None = None) -> list[str]:
    """The HUD's text. `samples_used`: the target's real MSAA (a driver may round the request)."""
    from tessera.gl.targets import msaa_text

    settings = frame.settings
    from tessera.passes import registry

    overlays = registry.overlays()
    techniques = "+".join(t for t in registry.names() if t not in overlays and t in settings.techniques) or "none"
    lines = [f"tessera on {renderer_name}"]
    if "fps" in hud and "timing" in hud:
        lines.append(f"{hud['fps']:.1f} FPS  {hud.get('frame_ms', 1000.0 / max(hud['fps'], 1e-9)):.2f} ms/frame ({hud['timing']})")
    lines.append(techniques)
    used = settings.msaa if samples_used is None else samples_used
    lines.append(f"view {settings.view}  lod {frame.lod}  normals {settings.normals}  {msaa_text(settings.msaa, used)}")
    for extra in hud.get("lines", ()):
        lines.append(str(extra))
    return lines


class TextPass:
    def __init__(self, glcontext, programs, atlas_path: Path, metrics_path: Path | None = None):
        from tessera.assets.images import load_image

        self.ctx = glcontext.ctx
        self.programs = programs
        metrics_path = metrics_path or Path(atlas_path).with_suffix(".json")
        self.font = load_metrics(metrics_path)
        coverage = load_image(atlas_path, mipmaps=False).levels[0][..., 0]  # the red channel holds coverage
        height, width = coverage.shape
        self.atlas = self.ctx.texture((width, height), 1, np.ascontiguousarray(coverage).tobytes())
        self.atlas.filter = (moderngl.LINEAR, moderngl.LINEAR)  # text is scaled with the frame
        label(self.atlas, f"font atlas {Path(atlas_path).name}")
        self.buffer = self.ctx.buffer(reserve=6 * 16 * 256, dynamic=True)
        self.vao = None
        self.shader = programs.technique("text")

    def render(self, fbo, frame, hud: dict, renderer_name: str) -> None:
        from tessera.gl.targets import samples_of

        lines = hud_lines(frame, hud, renderer_name, samples_of(self.ctx, fbo))
        vertices = layout(lines, self.font, scale=text_scale(frame.size[1]))
        if len(vertices) == 0:
            return
        data = vertices.tobytes()
        if len(data) > self.buffer.size:
            self.buffer.orphan(len(data))
        self.buffer.write(data)
        program = self.shader.program
        if self.vao is None or self.vao.program is not program:
            if self.vao is not None:
                self.vao.release()
            self.vao = self.ctx.vertex_array(program, [(self.buffer, "2f 2f", "in_pixel", "in_uv")])
        ctx = self.ctx
        with pass_group(ctx, "text"):
            fbo.use()
            ctx.viewport = (0, 0, *frame.size)
            ctx.enable_only(moderngl.BLEND)
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
            self.atlas.use(FONT_UNIT)
            common = {"u_atlas": FONT_UNIT, "u_viewport": (float(frame.size[0]), float(frame.size[1]))}
            for offset, color in ((SHADOW_OFFSET, (0.0, 0.0, 0.0, 0.8)), ((0.0, 0.0), (1.0, 1.0, 1.0, 1.0))):
                set_uniforms(program, common | {"u_offset": offset, "u_color": color})
                self.vao.render(moderngl.TRIANGLES, vertices=len(vertices))
            ctx.disable(moderngl.BLEND)

    def release(self) -> None:
        if self.vao is not None:
            self.vao.release()
        self.buffer.release()
        self.atlas.release()


class Text(Technique):
    """The HUD: what is on screen and how fast it was drawn, in the scene's bitmap font."""

    name = "text"
    summary = "the baked bitmap font as screen-space quads: renderer, techniques, view, LOD, FPS and how it was timed"
    short = "T"
    bench = NEVER

    def __init__(self, gpu):
        super().__init__(gpu)
        scene = gpu.scene
        self.text = TextPass(gpu.glcontext, gpu.programs, scene.font, getattr(scene, "font_metrics", None)) \
            if scene.font is not None else None

    @classmethod
    def scene_needs(cls, scene) -> str | None:
        return None if scene.font is not None else "the scene has no font"

    def overlay(self, fbo, frame, hud: dict) -> None:
        self.text.render(fbo, frame, hud, self.gpu.glcontext.caps.renderer)

    def release(self) -> None:
        if self.text is not None:
            self.text.release()


TECHNIQUE = Text
