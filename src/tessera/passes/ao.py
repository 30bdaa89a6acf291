"""Screen-space ambient occlusion (the `ao` technique, shaders/ao/): the thesis' "the inside of
a cave gets less ambient light".

Before the lit pass (`before_lit`), at a third of the frame's resolution in each direction (a
ninth of its pixels) and without MSAA, three small passes:

1. pre-pass (ao/depth.frag): the lit pass' own geometry -- tessellated as the lit pass
   tessellates it at this size, or as parallax shells -- writing each pixel's linear view
   depth (one float channel) and view-space normal (8 bits);
2. obscurance (ao/ssao.frag): AO_TAPS taps of that depth per pixel on a screen-space disk of
   the world radius, each pixel of a 4x4 block turning the disk its own way; the result is
   packed into the depth's low mantissa bits (ao/packing.glsl), so one lookup reads both;
3. a 4x4 depth-aware blur (ao/blur.frag), which averages the 16 interleaved patterns out.

The lit pass then reads it (ao/lit.glsl, the `output` hook): each fragment gathers the 2x2 AO
texels around it, weights them bilinearly and by how close their depth is to its own, and
scales its ambient term by the result. The lit pass itself stays one colour target, whatever
the MSAA level.

Why this shape (benchmarks/README.md has the measurements, llvmpipe 1280x720): the first AO had
the lit pass write three float targets (direct, ambient, normal + depth) at 4x MSAA, resolved
them with a blit and composited the image in a full-screen pass, which alone cost as much as the
four thesis techniques together. Its resolve also blended depths across silhouettes, and
bilinear lookups of those blends made the `ao` view's regularly spaced dark dots along column
silhouettes and the wall's top edge; here every tap reads one pixel's own depth. The parallax
march is left out of the pre-pass (it cost as much as the other AO passes together, for mortar
grooves whose occlusion hardly shows under their dark albedo).
"""

from __future__ import annotations

from dataclasses import replace

import moderngl

from tessera.gl.debug import label, pass_group
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.uniforms import set_uniforms
from tessera.gpu_scene import draw_scene
from tessera.passes.technique import Setting, Technique, View

AO_TAPS = 8  # per pixel; x16 interleaved patterns per 4x4 block, averaged by the blur
# The AO targets are the frame's size / this in each direction: 3 (1/9 of the pixels) where 2
# cost 0.06 more of the four thesis techniques' frame on llvmpipe (benchmarks/README.md).
AO_DOWNSCALE = 3
AO_UNIT = 14  # the texture unit the lit pass reads the result from
DEFAULT_RADIUS = 0.5  # world units
DEFAULT_INTENSITY = 1.0
# The depth target's clear value: no surface, nothing to occlude. Far rather than 0, so a depth
# compared with it reads as far away.
SKY_DEPTH = 1.0e6
DEPTH_FRAGMENT = ("ao", "depth")  # shaders/ao/depth.frag


def ao_size(size: tuple[int, int], downscale: int = AO_DOWNSCALE) -> tuple[int, int]:
    """The AO resolution: the frame's divided by `downscale` in each direction, rounded up."""
    return tuple(max(1, (n + downscale - 1) // downscale) for n in size)


def wanted(frame) -> bool:
    """AO runs where the lit image is drawn with the technique on (the lit view and the views
    drawn over it), and always for the `ao` view."""
    view = frame.view
    if view.name == "ao":
        return True
    return frame.technique("ao") and view.main == "lit" and view.lit_variant == "lit"


class AoPass:
    """The pre-pass, obscurance and blur targets at the AO resolution, and their passes."""

    def __init__(self, ctx, programs, gpu_scene):
        self.ctx = ctx
        self.programs = programs
        self.gpu_scene = gpu_scene
        self.size = None
        self.textures: dict = {}
        self.fbos: dict = {}
        self.depth_buffer = None
        self.empty_vaos: dict = {}
        self.downscale = AO_DOWNSCALE  # benchmarks/breakdown.py measures other values
        self.taps = AO_TAPS

    def _fullscreen_programs(self):
        vert = self.programs.stage_files("debug", "fullscreen", stages=("vert",))
        return {name: self.programs.get(f"ao/{name}", vert | self.programs.stage_files("ao", name, stages=("frag",)),
                                        {"AO_TAPS": self.taps})
                for name in ("ssao", "blur")}

    def compile(self, frame) -> None:
        self._fullscreen_programs()
        self._depth_pass(frame)

    def _ensure_targets(self, size: tuple[int, int]) -> None:
        if size == self.size:
            return
        self._release_targets()
        self.size = size
        ctx = self.ctx
        # the pre-pass' linear view depth and normal; raw and ao: occlusion packed with the depth
        # (ao/packing.glsl)
        for name, components, dtype in (("view_depth", 1, "f4"), ("view_normal", 4, "f1"), ("raw", 1, "f4"), ("ao", 1, "f4")):
            texture = ctx.texture(size, components, dtype=dtype)
            texture.filter = (moderngl.NEAREST, moderngl.NEAREST)  # every read is a texel's own value
            texture.repeat_x = texture.repeat_y = False
            label(texture, f"ao {name}")
            self.textures[name] = texture
        self.depth_buffer = ctx.depth_renderbuffer(size)
        self.fbos = {
            "depth": ctx.framebuffer(color_attachments=[self.textures["view_depth"], self.textures["view_normal"]],
                                     depth_attachment=self.depth_buffer),
            "ssao": ctx.framebuffer(color_attachments=[self.textures["raw"]]),
            "blur": ctx.framebuffer(color_attachments=[self.textures["ao"]]),
        }
        for name, fbo in self.fbos.items():
            label(fbo, f"ao {name} pass")

    def _depth_pass(self, frame):
        """The lit pass' geometry as it would be drawn at the AO resolution (a tessellation
        policy's levels follow that size), with ao/depth.frag."""
        from tessera.passes import lighting

        small = replace(frame, size=ao_size(frame.size, self.downscale))
        draw = lighting.draw_pass(self.programs, small, "lit", fragment=DEPTH_FRAGMENT)
        return replace(draw, name="ao depth", object_binders=(), blended="skip")  # a blended surface occludes nothing

    def render(self, frame) -> None:
        """The three passes (the renderer binds the frame's target after them)."""
        ctx = self.ctx
        self._ensure_targets(ao_size(frame.size, self.downscale))
        settings, projection = frame.settings, frame.camera.projection
        with pass_group(ctx, "ao depth"):
            fbo = self.fbos["depth"]
            fbo.use()
            ctx.viewport = (0, 0, *self.size)
            fbo.clear(SKY_DEPTH, 0.0, 0.0, 0.0, depth=1.0)  # far (the normals of sky pixels are never read)
            ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
            ctx.depth_func = "<"
            ctx.cull_face = "back"
            ctx.patch_vertices = 3
            draw_scene(self.gpu_scene, self._depth_pass(frame))
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        programs = self._fullscreen_programs()
        frame.gpu_barrier()  # each pass reads the one before
        t = self.textures
        with pass_group(ctx, "ao obscurance"):
            self.fbos["ssao"].use()
            t["view_depth"].use(0)
            t["view_normal"].use(1)
            self._draw(programs["ssao"], {
                "u_view_depth": 0, "u_view_normal": 1, "u_sky_depth": SKY_DEPTH,
                "u_view_scale": (1.0 / projection[0][0], 1.0 / projection[1][1]),
                "u_texel_to_ndc": (2.0 / self.size[0], 2.0 / self.size[1]),
                "u_pixels_per_unit": projection[1][1] * self.size[1] * 0.5,
                "u_radius": settings.ao_radius, "u_intensity": settings.ao_intensity})
        frame.gpu_barrier()
        with pass_group(ctx, "ao blur"):
            self.fbos["blur"].use()
            t["raw"].use(0)
            self._draw(programs["blur"], {"u_raw": 0})
        # The lit pass reads the result. On llvmpipe (2 cores) waiting here also measured 4-5 %
        # (of the four thesis techniques' frame) faster than letting the lit pass' vertex work
        # and binning overlap these passes (benchmarks/README.md).
        frame.gpu_barrier()

    def bind(self, frame) -> dict:
        """The blurred AO (packed with its depth) on its unit; the lit pass' uniforms."""
        self.textures["ao"].use(AO_UNIT)
        return {"u_ao_map": AO_UNIT,
                "u_ao_scale": (self.size[0] / frame.size[0], self.size[1] / frame.size[1])}

    def _draw(self, shader, uniforms: dict) -> None:
        set_uniforms(shader.program, uniforms)
        key = (id(shader), shader.generation)
        vao = self.empty_vaos.get(key)
        if vao is None:
            vao = self.empty_vaos[key] = self.ctx.vertex_array(shader.program, [])
        vao.render(moderngl.TRIANGLES, vertices=3)

    def _release_targets(self) -> None:
        if self.fbos:
            unbind_framebuffers(self.ctx)
        for fbo in self.fbos.values():
            fbo.release()
        for texture in self.textures.values():
            texture.release()
        if self.depth_buffer is not None:
            self.depth_buffer.release()
        self.fbos, self.textures, self.depth_buffer, self.size = {}, {}, None, None

    def release(self) -> None:
        self._release_targets()
        for vao in self.empty_vaos.values():
            vao.release()
        self.empty_vaos.clear()


class AmbientOcclusion(Technique):
    """SSAO on the lit pass' ambient term, computed before the lit pass at a ninth of its
    pixels (the module docstring says how)."""

    name = "ao"
    title = "Ambient occlusion"
    summary = (f"screen-space ambient occlusion: a depth pre-pass, {AO_TAPS} interleaved taps and a 4x4 depth-aware blur at "
               f"1/{AO_DOWNSCALE} resolution, read by the lit pass; darkens only the ambient term")
    short = "AO"
    gl_limits = {"GL_MAX_TEXTURE_IMAGE_UNITS": AO_UNIT + 1}
    lit_files = ("ao/lit.glsl",)
    hooks = {"output": "ao_output"}
    settings = (
        Setting("ao_radius", DEFAULT_RADIUS, "ambient-occlusion sampling radius in world units", flag="--ao-radius",
                low=0.0, high=100.0, low_open=True, unit="world units", panel_low=0.05, panel_high=2.0,
                label="AO radius (m)", metavar="M"),
        Setting("ao_intensity", DEFAULT_INTENSITY, "ambient-occlusion strength, 0 (none) .. 10", flag="--ao-intensity",
                low=0.0, high=10.0, panel_high=3.0, label="AO intensity", metavar="K"),
    )
    views = (View("ao", "the ambient-occlusion factor alone (white: open, dark: occluded)", key="O",
                  lit_hook="ao_view", lit_file="ao/lit.glsl", background=(1.0, 1.0, 1.0)),)

    def __init__(self, gpu):
        super().__init__(gpu)
        self.ao = AoPass(gpu.ctx, gpu.programs, gpu.gpu_scene)

    def takes_part(self, frame) -> bool:
        return wanted(frame)

    def prepare(self, frame) -> None:
        self.ao.compile(frame)

    def before_lit(self, frame) -> None:
        self.ao.render(frame)

    def bind(self, frame) -> dict:
        return self.ao.bind(frame)

    def release(self) -> None:
        self.ao.release()


TECHNIQUE = AmbientOcclusion
