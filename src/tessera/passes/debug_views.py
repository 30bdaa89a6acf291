"""The core debug views (shaders/debug/ and variants of the lit pass); techniques declare their
own (tesslevel: displacement, shadowmap: shadows, ao: ao) in their `views`.

- lit: the image itself
- wireframe: the lit image with the (tessellated) triangle edges drawn over it
- wireframe-only: the edges alone on black
- normals: the shading normal in the seed's encoding n * 0.5 + 0.5 (a lit-pass variant)
- tbn: the lit image with each triangle's tangent/bitangent/normal drawn as short lines
"""

from __future__ import annotations

from pyglm import glm

from tessera.gl.debug import pass_group
from tessera.gpu_scene import DrawPass, draw_scene
from tessera.passes import displacement, lighting
from tessera.passes.technique import View

WIRE_COLOR = glm.vec3(0.1, 1.0, 0.3)

CORE_VIEWS = (
    View("lit", "lit view (no debug view)", key="0"),
    View("wireframe", "the lit image with the triangle edges over it", key="F3", overlay=True, offset_lit=True),
    View("wireframe-only", "the triangle edges alone, on black", key="F4", main="overlay-only", background=(0.0, 0.0, 0.0)),
    View("normals", "the shading normal as n * 0.5 + 0.5", key="N", lit_hook="debug_normals_view", lit_file="debug/lit_views.glsl"),
    View("tbn", "each triangle's tangent, bitangent and normal as short lines", key="B", overlay=True),
)


class DebugViews:
    """Draws the core views that are more than a lit-pass variant (the renderer's view owner
    when a view belongs to no technique)."""

    def __init__(self, ctx, programs, scene, gpu_scene):
        self.ctx = ctx
        self.programs = programs
        self.scene = scene
        self.gpu_scene = gpu_scene

    def draw_view(self, fbo, frame, view: View) -> None:
        if view.name in ("wireframe", "wireframe-only"):
            self.wireframe(frame)
        elif view.name == "tbn":
            self.tbn(frame)

    def wireframe(self, frame) -> None:
        """Edges of what the lit pass drew: the same programs in line mode, flat colour."""
        ctx = self.ctx
        with pass_group(ctx, "wireframe"):
            ctx.wireframe = True
            ctx.depth_func = "<="
            draw_scene(self.gpu_scene, lighting.draw_pass(self.programs, frame, lighting.FLAT, {"u_flat_color": WIRE_COLOR}))
            ctx.wireframe = False
            ctx.depth_func = "<"

    def tbn(self, frame) -> None:
        ctx = self.ctx
        gpu_scene = self.gpu_scene
        with pass_group(ctx, "tbn"):
            lines = self.programs.get("debug/tbn", self.programs.stage_files("debug", "tbn_mesh", stages=("vert",))
                                      | self.programs.stage_files("debug", "tbn", stages=("geom",))
                                      | self.programs.stage_files("debug", "lines", stages=("frag",)))
            tessellated = None
            path = frame.displaced_path("tbn")
            if path is not None:
                files = path.stages | self.programs.stage_files("debug", "tbn", stages=("geom",))
                files |= self.programs.stage_files("debug", "lines", stages=("frag",))
                tessellated = self.programs.get("debug/tbn-displaced", files, path.defines)
            camera = frame.camera
            low, high = gpu_scene.bounds()
            uniforms = {"u_view_proj": camera.view_proj, "u_eye": camera.eye,
                        "u_tbn_length": 0.03 * glm.length(high - low)}
            uniforms.update(displacement.lod_uniforms(frame.lod, frame.lod_view, frame.gl_max_level))
            uniforms.update(displacement.cull_uniforms(camera.view_proj, camera.eye, True, 0.0))
            ctx.depth_func = "<="
            draw_scene(gpu_scene, DrawPass("tbn", lines, tessellated, uniforms,
                                           patches_per_draw=displacement.patches_per_draw(frame.lod, frame.gl_max_level, frame.software),
                                           displacement_scale=frame.settings.displacement_scale,
                                           cull_displaced=frame.lod.kind != "seed"))
            ctx.depth_func = "<"

    def release(self) -> None:
        pass
