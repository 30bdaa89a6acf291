"""Bitmap-font text (the `text` technique, shaders/text/): the baked atlas drawn as screen-space
quads.

The overlay says what is on screen and how fast it was drawn: the renderer, the active
techniques, view and LOD policy, and — when the caller measured them — FPS and frame time with
the way they were timed (a figure without its method is not reported).

The HUD fits the frame (or the width the viewer's panel leaves it): a line too wide wraps at a
space or between techniques, and a HUD taller than MAX_HEIGHT_SHARE of the frame switches lines
to their short forms ("D+L+S+N" for the techniques) until it fits. It says what it covered, so
the viewer can lay its panel out around it.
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


def layout(text_lines: list[str], font: FontMetrics, origin=(MARGIN, MARGIN), scale: float = 1.0,
           line_quads=None) -> np.ndarray:
    """Two triangles per glyph: rows of (pixel x, pixel y, u, v), y down from the top-left.
    `line_quads`: what lays out one line (`line_layout`'s arguments), e.g. a cached one."""
    line_quads = line_quads or line_layout
    y = origin[1] + font.ascent * scale
    rows = []
    for line in text_lines:
        rows.append(line_quads(line, font, float(origin[0]), y, scale))
        y += font.line_height * scale
    return np.concatenate(rows) if rows else np.zeros((0, 4), dtype=np.float32)


def line_layout(line: str, font: FontMetrics, x: float, y: float, scale: float) -> np.ndarray:
    """One line's glyph quads (see `layout`), its baseline at `y`, starting at `x`."""
    aw, ah = font.atlas_size
    quads = []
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
    return np.array(quads, dtype=np.float32).reshape(-1, 4)


class LayoutCache:
    """`wrap` and `line_layout` remembered per argument set for one font. Most of the viewer's
    HUD reads the same from frame to frame (only the FPS and the orbit time change), and laying
    it out glyph by glyph in Python cost ~1.3 ms of every frame; the lines that did not change
    now cost a lookup. Bounded: a HUD whose every line changes each frame only refills it.
    What it answers is shared between calls: not to be changed in place."""

    LIMIT = 256  # entries per table; the viewer's HUD holds about ten lines

    def __init__(self, font: FontMetrics):
        self.font = font
        self._wrapped: dict = {}
        self._quads: dict = {}

    def wrap(self, text: str, font: FontMetrics, scale: float, max_width: float) -> list[str]:
        assert font is self.font
        return self._remember(self._wrapped, (text, scale, max_width), lambda: wrap(text, font, scale, max_width))

    def line_layout(self, line: str, font: FontMetrics, x: float, y: float, scale: float) -> np.ndarray:
        assert font is self.font
        return self._remember(self._quads, (line, x, y, scale), lambda: line_layout(line, font, x, y, scale))

    def _remember(self, table: dict, key, make):
        value = table.get(key)
        if value is None:
            if len(table) >= self.LIMIT:
                table.clear()
            value = table[key] = make()
        return value


@dataclass(frozen=True)
class HudLine:
    text: str
    short: str = ""  # the same, abbreviated, for a HUD that must save lines (empty: none)


def hud_lines(frame, hud: dict, renderer_name: str, samples_used: int | None = None) -> list[HudLine]:
    """The HUD's text. `samples_used`: the 3D target's real MSAA (a driver may round the request);
    `hud["render_scale"]` (and its short form) adds a line."""
    from tessera.gl.targets import msaa_text
    from tessera.gpu_materials import chosen_texture_filter, texture_filter_text

    settings = frame.settings
    from tessera.passes import registry

    overlays = registry.overlays()
    on = [t for t in registry.names() if t not in overlays and t in settings.techniques]
    lines = [HudLine(f"tessera on {renderer_name}", renderer_name)]
    if "fps" in hud and "timing" in hud:
        frame_ms = hud.get("frame_ms", 1000.0 / max(hud["fps"], 1e-9))
        lines.append(HudLine(f"{hud['fps']:.1f} FPS  {frame_ms:.2f} ms/frame ({hud['timing']})",
                             f"{hud['fps']:.1f} FPS {frame_ms:.1f} ms ({hud['timing']})"))
    lines.append(HudLine("+".join(on) or "none", "+".join(registry.short_name(t) for t in on) or "none"))
    used = settings.msaa if samples_used is None else samples_used
    msaa = msaa_text(settings.msaa, used)
    maps = texture_filter_text(settings.texture_filter, frame.software)
    lines.append(HudLine(f"view {settings.view}  lod {frame.lod.label}  normals {settings.normals}  {maps}  {msaa}",
                         f"{settings.view} {frame.lod} {settings.normals} "
                         f"{chosen_texture_filter(settings.texture_filter, frame.software)} {msaa}"))
    if "render_scale" in hud:  # the viewer's dynamic render scale: at what size the 3D passes drew
        lines.append(HudLine(str(hud["render_scale"]), str(hud.get("render_scale_short", ""))))
    view = frame.view
    if view is not None and view.legend is not None:
        lines.append(HudLine(view.legend(frame)))
    for extra in hud.get("lines", ()):
        lines.append(HudLine(str(extra)))
    return lines


# --- fitting the HUD into the frame (or the column the viewer leaves it) ----------------------

BREAK_AFTER = " +,/"  # a HUD line wraps after a space, a '+' between techniques, a ',' or a '/'
MAX_HEIGHT_SHARE = 0.35  # of the frame: a taller HUD abbreviates its lines until it fits


def text_width(text: str, font: FontMetrics, scale: float) -> float:
    """Pixels across, as `layout` advances: the sum of the glyphs' advances."""
    return sum(_advance(char, font) for char in text) * scale


def _advance(char: str, font: FontMetrics) -> float:
    glyph = font.glyphs.get(char) or font.glyphs.get("?")
    return glyph.advance if glyph is not None else 0.0


def wrap(text: str, font: FontMetrics, scale: float, max_width: float) -> list[str]:
    """Greedy wrap after BREAK_AFTER characters; a word wider than a line is cut between glyphs."""
    pieces = [piece for piece in _pieces(text) if piece]
    lines, current = [], ""
    for piece in pieces:
        candidate = current + piece
        if current and text_width(candidate.rstrip(), font, scale) > max_width:
            lines.append(current.rstrip())
            candidate = piece.lstrip()
        while len(candidate) > 1 and text_width(candidate.rstrip(), font, scale) > max_width:
            cut = _fitting_prefix(candidate, font, scale, max_width)
            lines.append(candidate[:cut])
            candidate = candidate[cut:]
        current = candidate
    if current.strip():
        lines.append(current.rstrip())
    return lines


def _pieces(text: str) -> list[str]:
    pieces, start = [], 0
    for index, char in enumerate(text):
        if char in BREAK_AFTER:
            pieces.append(text[start:index + 1])
            start = index + 1
    return pieces + [text[start:]]


def _fitting_prefix(text: str, font: FontMetrics, scale: float, max_width: float) -> int:
    """How many leading characters fit in max_width (at least one: the line must move on)."""
    width = 0.0
    for index, char in enumerate(text):
        width += _advance(char, font) * scale
        if width > max_width:
            return max(1, index)
    return len(text)


def fit_hud(entries: list[HudLine], font: FontMetrics, scale: float, max_width: float, max_height: float,
            wrap_text=None) -> list[str]:
    """The HUD's lines within max_width: each entry wrapped where it is too wide; while the HUD
    is taller than max_height, the entry whose short form saves the most lines switches to it.
    `wrap_text`: what wraps one entry (`wrap`'s arguments), e.g. a cached one."""
    wrap_text = wrap_text or wrap
    full = [wrap_text(entry.text, font, scale, max_width) for entry in entries]
    short = [wrap_text(entry.short, font, scale, max_width) if entry.short else lines
             for entry, lines in zip(entries, full)]
    chosen = list(full)
    line_height = font.line_height * scale
    while sum(map(len, chosen)) * line_height > max_height:
        savings = [len(now) - len(abbreviated) if now is not abbreviated else -1
                   for now, abbreviated in zip(chosen, short)]
        best = max(range(len(entries)), key=lambda i: savings[i], default=None)
        if best is None or savings[best] <= 0:
            break
        chosen[best] = short[best]
    return [line for lines in chosen for line in lines]


def extent(vertices: np.ndarray) -> tuple[int, int, int, int] | None:
    """(x, y, width, height) in pixels from the top left that the glyphs and their shadow cover."""
    if len(vertices) == 0:
        return None
    x0, y0 = np.floor(vertices[:, :2].min(axis=0))
    x1, y1 = np.ceil(vertices[:, :2].max(axis=0) + np.array(SHADOW_OFFSET))
    return int(x0), int(y0), int(x1 - x0), int(y1 - y0)


class TextPass:
    def __init__(self, glcontext, programs, atlas_path: Path, metrics_path: Path | None = None):
        from tessera.assets.images import load_image

        self.ctx = glcontext.ctx
        self.programs = programs
        metrics_path = metrics_path or Path(atlas_path).with_suffix(".json")
        self.font = load_metrics(metrics_path)
        self.layouts = LayoutCache(self.font)
        coverage = load_image(atlas_path, mipmaps=False).levels[0][..., 0]  # the red channel holds coverage
        height, width = coverage.shape
        self.atlas = self.ctx.texture((width, height), 1, np.ascontiguousarray(coverage).tobytes())
        self.atlas.filter = (moderngl.LINEAR, moderngl.LINEAR)  # text is scaled with the frame
        label(self.atlas, f"font atlas {Path(atlas_path).name}")
        self.buffer = self.ctx.buffer(reserve=6 * 16 * 256, dynamic=True)
        self.vao = None
        self.shader = programs.technique("text")

    def render(self, fbo, frame, hud: dict, renderer_name: str) -> tuple[int, int, int, int] | None:
        """Draw the HUD; return the rectangle it covers (see `extent`). `hud["max_width"]`: the
        width the caller leaves it (the viewer's panel takes the rest), else the frame less margins."""
        from tessera.gl.targets import samples_of

        width, height = frame.size
        scale = text_scale(height)
        max_width = min(hud.get("max_width", width), width - 2 * MARGIN) - SHADOW_OFFSET[0]
        # Where the HUD draws into another target than the 3D passes (the viewer's window, after
        # the resolve), the caller says what their MSAA was; asking GL costs a query and two binds.
        samples = hud["samples_used"] if "samples_used" in hud else samples_of(self.ctx, fbo)
        entries = hud_lines(frame, hud, renderer_name, samples)
        lines = fit_hud(entries, self.font, scale, max_width, height * MAX_HEIGHT_SHARE, self.layouts.wrap)
        vertices = layout(lines, self.font, scale=scale, line_quads=self.layouts.line_layout)
        if len(vertices) == 0:
            return None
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
        return extent(vertices)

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

    def overlay(self, fbo, frame, hud: dict):
        return self.text.render(fbo, frame, hud, self.gpu.glcontext.caps.renderer)

    def release(self) -> None:
        if self.text is not None:
            self.text.release()


TECHNIQUE = Text
