"""Debug views (shaders/debug/ and variants of the lit pass).

- wireframe: the lit image with the (tessellated) triangle edges drawn over it
- wireframe-only: the edges alone on black
- normals: the shading normal in the seed's encoding n * 0.5 + 0.5 (a lit-pass variant)
- tesslevel: each patch's inner tessellation level as a heat map (a lit-pass variant)
- shadowmap: the sun's depth map, contrast-stretched
- tbn: the lit image with each triangle's tangent/bitangent/normal drawn as short lines
"""

from __future__ import annotations

from pyglm import glm
import moderngl

from tessera.gl.debug import pass_group
from tessera.gl.uniforms import set_uniforms
from tessera.gpu_scene import DrawPass, draw_scene
from tessera.passes import displacement, lighting

WIRE_COLOR = glm.vec3(0.1, 1.0, 0.3)
LIT_VIEW_VARIANT = {"normals": "normals", "tesslevel": "tesslevel"}


class DebugViews:
    def __init__(self, ctx, programs):
        self.ctx = ctx
        self.programs = programs
        self.empty_vao = None

    def wireframe(self, scene, gpu_scene, frame) -> None:
        """Edges of what the lit pass drew: the same programs in line mode, flat colour."""
        ctx = self.ctx
        with pass_group(ctx, "wireframe"):
            ctx.wireframe = True
            ctx.depth_func = "<="
            draw_scene(gpu_scene, lighting.draw_pass(self.programs, scene, frame, "flat", {"u_flat_color": WIRE_COLOR}))
            ctx.wireframe = False
            ctx.depth_func = "<"

    def tbn(self, gpu_scene, frame) -> None:
        ctx = self.ctx
        with pass_group(ctx, "tbn"):
            lines = self.programs.get("debug/tbn", self.programs.stage_files("debug", "tbn_mesh", stages=("vert",))
                                      | self.programs.stage_files("debug", "tbn", stages=("geom",))
                                      | self.programs.stage_files("debug", "lines", stages=("frag",)))
            tessellated = None
            if frame.technique("displacement"):
                files, defines = displacement.geometry_stage_files(self.programs, frame.settings.normals, tbn=True)
                files |= self.programs.stage_files("debug", "tbn", stages=("geom",))
                files |= self.programs.stage_files("debug", "lines", stages=("frag",))
                tessellated = self.programs.get("debug/tbn-displaced", files, defines)
            camera = frame.camera
            low, high = gpu_scene.bounds()
            uniforms = {"u_view_proj": camera.view_proj, "u_eye": camera.eye,
                        "u_tbn_length": 0.03 * glm.length(high - low)}
            uniforms.update(displacement.lod_uniforms(frame.lod, frame.lod_view, frame.gl_max_level))
            uniforms.update(displacement.cull_uniforms(camera.view_proj, camera.eye, True, 0.0))
            ctx.depth_func = "<="
            draw_scene(gpu_scene, DrawPass("tbn", lines, tessellated, uniforms,
                                           patches_per_draw=displacement.patches_per_draw(frame.lod, frame.gl_max_level, frame.software),
                                           displacement_scale=frame.settings.displacement_scale))
            ctx.depth_func = "<"

    def shadow_map(self, shadow_pass) -> None:
        """Show the depth map; compare mode is switched off while it is sampled as plain depth."""
        ctx = self.ctx
        shader = self.programs.get("debug/shadowmap", self.programs.stage_files("debug", "fullscreen", stages=("vert",))
                                   | self.programs.stage_files("debug", "shadowmap", stages=("frag",)))
        with pass_group(ctx, "shadowmap view"):
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            shadow_pass.depth.compare_func = ""
            shadow_pass.depth.use(0)
            set_uniforms(shader.program, {"u_depth": 0, "u_depth_range": glm.vec2(0.2, 1.0)})
            if self.empty_vao is None or self.empty_vao.program is not shader.program:
                self.empty_vao = ctx.vertex_array(shader.program, [])
            self.empty_vao.render(moderngl.TRIANGLES, vertices=3)
            shadow_pass.depth.compare_func = "<="

    def release(self) -> None:
        if self.empty_vao is not None:
            self.empty_vao.release()
