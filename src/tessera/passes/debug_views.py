"""The core debug views (shaders/debug/ and variants of the lit pass); techniques declare their
own (tesslevel: displacement, shadowmap: shadows, ao: ao) in their `views`.

- lit: the image itself
- wireframe: the lit image with the (tessellated) triangle edges drawn over it
- wireframe-only: the edges alone on black
- normals: the shading normal in the seed's encoding n * 0.5 + 0.5 (a lit-pass variant)
- tbn: the lit image with the tangent/bitangent/normal of the surface shown, on a screen lattice
"""

from __future__ import annotations

import moderngl
from pyglm import glm

from tessera.gl.debug import pass_group
from tessera.gl.uniforms import set_uniforms
from tessera.gl.targets import unbind_framebuffers
from tessera.gpu_scene import draw_scene
from tessera.passes import lighting
from tessera.passes.technique import View

WIRE_COLOR = glm.vec3(0.1, 1.0, 0.3)
# The tbn view's lattice: this many frames across the frame's shorter side (and as densely the
# other way), each line TBN_LINE_SHARE of a cell long: readable at every size.
TBN_CELLS_ACROSS = 15
TBN_LINE_SHARE = 0.45
FRAME_TARGETS = ("position", "tangent", "bitangent", "normal")  # lit.frag's VIEW_FRAME outputs, in order


def tbn_lattice(size: tuple[int, int]) -> tuple[int, int]:
    """Cells of the tbn view's lattice across and down a frame of `size` pixels."""
    cell = min(size) / TBN_CELLS_ACROSS
    return max(1, round(size[0] / cell)), max(1, round(size[1] / cell))

CORE_VIEWS = (
    View("lit", "lit view (no debug view)", key="0"),
    View("wireframe", "the lit image with the triangle edges over it", key="F3", overlay=True, offset_lit=True),
    View("wireframe-only", "the triangle edges alone, on black", key="F4", main="overlay-only", background=(0.0, 0.0, 0.0)),
    View("normals", "the shading normal as n * 0.5 + 0.5", key="N", lit_hook="debug_normals_view", lit_file="debug/lit_views.glsl"),
    View("tbn", "the shown surface's tangent, bitangent and normal as short lines, on a screen lattice", key="B", overlay=True),
)


class DebugViews:
    """Draws the core views that are more than a lit-pass variant (the renderer's view owner
    when a view belongs to no technique)."""

    def __init__(self, ctx, programs, scene, gpu_scene):
        self.ctx = ctx
        self.programs = programs
        self.scene = scene
        self.gpu_scene = gpu_scene
        self.frame_fbo = self.frame_depth = self.frame_size = self.lines_vao = None
        self.frame_textures: dict = {}

    def draw_view(self, fbo, frame, view: View) -> None:
        if view.name in ("wireframe", "wireframe-only"):
            self.wireframe(frame)
        elif view.name == "tbn":
            self.tbn(fbo, frame)

    def wireframe(self, frame) -> None:
        """Edges of what the lit pass drew: the same programs in line mode, flat colour (so an
        undisplaced part shows its coarse triangles, gpu_scene.coarse_index_buffer)."""
        ctx = self.ctx
        with pass_group(ctx, "wireframe"):
            ctx.wireframe = True
            ctx.depth_func = "<="
            draw_scene(self.gpu_scene, lighting.draw_pass(self.programs, frame, lighting.FLAT, {"u_flat_color": WIRE_COLOR}))
            ctx.wireframe = False
            ctx.depth_func = "<"

    def tbn(self, fbo, frame) -> None:
        """Frames on a screen lattice (TBN_CELLS_ACROSS cells across the frame's shorter side):
        the lit pass' VIEW_FRAME variant captures, at one pixel per cell, the frame of the point
        each cell shows (after the surface stage: a parallax hit's, a tessellated surface's),
        then one draw turns every covered cell into three lines. One frame per triangle was a
        solid carpet under fine tessellation and nothing under parallax, whose triangles are
        few and whose surface lies below them."""
        ctx = self.ctx
        with pass_group(ctx, "tbn"):
            cells = tbn_lattice(frame.size)
            self._capture_frames(frame, cells)
            fbo.use()
            ctx.viewport = (0, 0, *frame.size)
            shader = self.programs.get("debug/tbn", self.programs.stage_files("debug", "tbn", stages=("vert",))
                                       | self.programs.stage_files("debug", "lines", stages=("frag",)))
            for unit, name in enumerate(FRAME_TARGETS):
                self.frame_textures[name].use(unit)
            camera = frame.camera
            set_uniforms(shader.program, {"u_view_proj": camera.view_proj, "u_eye": camera.eye,
                                          "u_tbn_pixels": TBN_LINE_SHARE * min(frame.size) / TBN_CELLS_ACROSS,
                                          "u_pixels_per_unit": frame.lod_view.pixels_per_unit,
                                          **{f"u_frame_{name}": unit for unit, name in enumerate(FRAME_TARGETS)}})
            if self.lines_vao is None or self.lines_vao.program is not shader.program:
                if self.lines_vao is not None:
                    self.lines_vao.release()
                self.lines_vao = ctx.vertex_array(shader.program, [])
            # No depth test: each frame's origin is the visible point of its cell by construction,
            # and a parallax hit lies below the shell whose depth the image holds.
            ctx.disable(moderngl.DEPTH_TEST)
            self.lines_vao.render(moderngl.LINES, vertices=6 * cells[0] * cells[1])
            ctx.enable(moderngl.DEPTH_TEST)

    def _capture_frames(self, frame, cells: tuple[int, int]) -> None:
        """The VIEW_FRAME variant of the lit pass into four float targets, one pixel per cell;
        the same camera, so cell (i, j) samples the frame's pixel at the cell's centre."""
        ctx = self.ctx
        if self.frame_size != cells:
            self._release_targets()
            self.frame_textures = {name: ctx.texture(cells, 4, dtype="f4") for name in FRAME_TARGETS}
            self.frame_depth = ctx.depth_renderbuffer(cells)
            self.frame_fbo = ctx.framebuffer(color_attachments=[self.frame_textures[n] for n in FRAME_TARGETS],
                                             depth_attachment=self.frame_depth)
            self.frame_size = cells
        self.frame_fbo.use()
        ctx.viewport = (0, 0, *cells)
        self.frame_fbo.clear(0.0, 0.0, 0.0, 0.0, depth=1.0)
        uniforms = {}
        for technique in frame.parts:
            uniforms.update(technique.bind(frame))
        draw_scene(self.gpu_scene, lighting.draw_pass(self.programs, frame, lighting.FRAME, uniforms))

    def _release_targets(self) -> None:
        if self.frame_fbo is not None:
            unbind_framebuffers(self.ctx)
            self.frame_fbo.release()
            self.frame_depth.release()
            for texture in self.frame_textures.values():
                texture.release()
        self.frame_fbo, self.frame_depth, self.frame_textures, self.frame_size = None, None, {}, None

    def release(self) -> None:
        self._release_targets()
        if self.lines_vao is not None:
            self.lines_vao.release()
            self.lines_vao = None
