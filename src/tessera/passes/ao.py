"""Screen-space ambient occlusion (the `ao` technique, shaders/ao/): the thesis' "the inside of
a cave gets less ambient light".

The geometry is drawn once. With AO on, the lit pass renders into this pass' three targets
(direct light, the ambient term, view-space normal + linear depth: lit.frag's SPLIT_OUTPUTS), then
three full-screen passes follow: SSAO (normal-oriented hemisphere samples, ssao.frag), a
depth-aware 2x2 blur, and the composite `direct + ambient x AO` into the caller's framebuffer.
Tessellated geometry is the expensive part on llvmpipe, so a second geometry pass for normals
was not an option. SSAO and the blur run at half resolution in each direction (a quarter of the
fragments: on llvmpipe the full-resolution passes cost about as much as the lit pass itself);
the composite reads the result with bilinear filtering.

With MSAA the three targets are multisampled renderbuffers, resolved (one blit resolves every
attachment) into the textures the full-screen passes read, so AO costs no antialiasing. At a
silhouette the resolved depth is a blend of the two sides; the SSAO range check and the blur's
depth test keep such pixels from darkening their neighbours.
"""

from __future__ import annotations

import moderngl

from tessera.gl.debug import label, pass_group
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.uniforms import set_uniforms
from tessera.passes.technique import Setting, Technique, View

AO_SAMPLES = 16
DEFAULT_RADIUS = 0.5  # world units
DEFAULT_INTENSITY = 1.0
# The normal/depth target's clear value: no surface, no occlusion. Far rather than 0, so a depth
# interpolated across a silhouette against the sky reads as far away and occludes nothing.
SKY_DEPTH = 1.0e6


def defines() -> dict:
    return {"SPLIT_OUTPUTS": True}


def half_size(size: tuple[int, int]) -> tuple[int, int]:
    """The SSAO resolution: half of the frame's in each direction, rounded up."""
    return (max(1, (size[0] + 1) // 2), max(1, (size[1] + 1) // 2))


def wanted(frame) -> bool:
    """AO runs in the lit view with the technique on, and always for the `ao` view."""
    view = frame.settings.view
    return view == "ao" or (view == "lit" and frame.technique("ao"))


class AoPass:
    def __init__(self, ctx, programs):
        self.ctx = ctx
        self.programs = programs
        self.size = None
        self.samples = None
        self.renderbuffers: list = []
        self.textures: dict = {}
        self.fbos: dict = {}
        self.empty_vaos: dict = {}

    def _programs(self):
        vert = self.programs.stage_files("debug", "fullscreen", stages=("vert",))
        return {name: self.programs.get(f"ao/{name}", vert | self.programs.stage_files("ao", name, stages=("frag",)),
                                        {"AO_SAMPLES": AO_SAMPLES})
                for name in ("ssao", "blur", "composite")}

    def compile(self) -> None:
        self._programs()

    def _ensure_targets(self, size: tuple[int, int], msaa: int) -> None:
        ctx = self.ctx
        samples = min(int(msaa), ctx.max_samples) if msaa > 1 else 0
        if (size, samples) == (self.size, self.samples):
            return
        self._release_targets()
        self.size, self.samples = size, samples
        formats = {"direct": "f2", "ambient": "f2", "normal_depth": "f4", "ao_raw": "f2", "ao": "f2"}
        for name, dtype in formats.items():
            texture = ctx.texture(half_size(size) if name.startswith("ao") else size, 4, dtype=dtype)
            # SSAO reads depths between pixel centres: interpolated, a plane stays a plane there,
            # where nearest texels would make a floor seen at a grazing angle occlude itself. The
            # composite upsamples the blurred AO bilinearly.
            filtered = name in ("normal_depth", "ao")
            texture.filter = (moderngl.LINEAR, moderngl.LINEAR) if filtered else (moderngl.NEAREST, moderngl.NEAREST)
            texture.repeat_x = texture.repeat_y = False
            label(texture, f"ao {name}")
            self.textures[name] = texture
        resolved = [self.textures["direct"], self.textures["ambient"], self.textures["normal_depth"]]
        self.depth = ctx.depth_renderbuffer(size, samples=samples)
        self.renderbuffers = []
        if samples:
            self.renderbuffers = [ctx.renderbuffer(size, 4, samples=samples, dtype=t.dtype) for t in resolved]
            self.fbos["geometry"] = ctx.framebuffer(color_attachments=self.renderbuffers, depth_attachment=self.depth)
            self.fbos["resolve"] = ctx.framebuffer(color_attachments=resolved)
        else:
            self.fbos["geometry"] = ctx.framebuffer(color_attachments=resolved, depth_attachment=self.depth)
        self.fbos["ssao"] = ctx.framebuffer(color_attachments=[self.textures["ao_raw"]])
        self.fbos["blur"] = ctx.framebuffer(color_attachments=[self.textures["ao"]])
        for name, fbo in self.fbos.items():
            label(fbo, f"ao {name} pass")

    def begin(self, frame, background) -> None:
        """Bind and clear the lit pass' three targets (it then draws as usual)."""
        self._ensure_targets(tuple(frame.size), frame.settings.msaa)
        fbo = self.fbos["geometry"]
        fbo.use()
        self.ctx.viewport = (0, 0, *frame.size)
        fbo.clear(depth=1.0)
        # One clear colour per attachment: the sky in direct light, no ambient, no surface depth.
        # moderngl clears every attachment with one colour, so the clears are masked in turn.
        on, off = (True,) * 4, (False,) * 4
        fbo.color_mask = [on, off, off]
        fbo.clear(*background, 1.0)
        fbo.color_mask = [off, on, on]
        fbo.clear(0.0, 0.0, 0.0, SKY_DEPTH)
        fbo.color_mask = [on, on, on]

    def finish(self, target_fbo, frame) -> None:
        """SSAO, blur, and the composite (or the AO view) into `target_fbo`."""
        ctx = self.ctx
        settings = frame.settings
        programs = self._programs()
        if "resolve" in self.fbos:
            ctx.copy_framebuffer(self.fbos["resolve"], self.fbos["geometry"])  # every attachment
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        t = self.textures
        with pass_group(ctx, "ssao"):
            self.fbos["ssao"].use()
            ctx.viewport = (0, 0, *half_size(self.size))
            t["normal_depth"].use(0)
            self._draw(programs["ssao"], {"u_normal_depth": 0, "u_projection": frame.camera.projection, "u_sky_depth": SKY_DEPTH,
                                          "u_radius": settings.ao_radius, "u_intensity": settings.ao_intensity})
        with pass_group(ctx, "ao blur"):
            self.fbos["blur"].use()
            ctx.viewport = (0, 0, *half_size(self.size))
            t["ao_raw"].use(0)
            t["normal_depth"].use(1)
            self._draw(programs["blur"], {"u_ao": 0, "u_normal_depth": 1})
        with pass_group(ctx, "ao composite"):
            target_fbo.use()
            ctx.viewport = (0, 0, *frame.size)
            t["direct"].use(0)
            t["ambient"].use(1)
            t["ao"].use(2)
            self._draw(programs["composite"], {"u_direct": 0, "u_ambient": 1, "u_ao": 2,
                                               "u_show_ao": settings.view == "ao"})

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
        for texture in [*self.textures.values(), *self.renderbuffers]:
            texture.release()
        if self.size is not None:
            self.depth.release()
        self.fbos, self.textures, self.renderbuffers, self.size, self.samples = {}, {}, [], None, None

    def release(self) -> None:
        self._release_targets()
        for vao in self.empty_vaos.values():
            vao.release()
        self.empty_vaos.clear()


class AmbientOcclusion(Technique):
    """SSAO on the lit pass' ambient term: the lit pass writes three targets, then SSAO, blur
    and the composite `direct + ambient x AO` (the module docstring says how)."""

    name = "ao"
    title = "Ambient occlusion"
    summary = f"screen-space ambient occlusion: {AO_SAMPLES} hemisphere samples at half resolution, depth-aware blur, darkens only the ambient term"
    short = "AO"
    gl_limits = {"GL_MAX_DRAW_BUFFERS": 3, "GL_MAX_COLOR_ATTACHMENTS": 3}
    settings = (
        Setting("ao_radius", DEFAULT_RADIUS, "ambient-occlusion sampling radius in world units", flag="--ao-radius",
                low=0.0, high=100.0, low_open=True, unit="world units", panel_low=0.05, panel_high=2.0,
                label="AO radius (m)", metavar="M"),
        Setting("ao_intensity", DEFAULT_INTENSITY, "ambient-occlusion strength, 0 (none) .. 10", flag="--ao-intensity",
                low=0.0, high=10.0, panel_high=3.0, label="AO intensity", metavar="K"),
    )
    views = (View("ao", "the ambient-occlusion factor alone (white: open, dark: occluded)", key="O"),)

    def __init__(self, gpu):
        super().__init__(gpu)
        self.ao = AoPass(gpu.ctx, gpu.programs)

    def takes_part(self, frame) -> bool:
        return wanted(frame)

    def lit_defines(self, frame, variant: str) -> dict:
        return defines() if variant == "lit" else {}

    def prepare(self, frame) -> None:
        self.ao.compile()

    def begin_lit(self, frame, background) -> bool:
        self.ao.begin(frame, background)
        return True

    def finish_lit(self, fbo, frame) -> None:
        self.ao.finish(fbo, frame)

    def release(self) -> None:
        self.ao.release()


TECHNIQUE = AmbientOcclusion
