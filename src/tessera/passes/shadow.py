"""Shadow mapping (the `shadows` technique): the sun's pass, and the one depth-pass routine
every light's shadow shares.

The sun: a depth-only pass from the light with an orthographic projection fitted to the scene's
bounding sphere, then the lit pass compares each fragment's light-space depth with the map
(shadow/lookup.glsl). Over the thesis' design: 3x3 PCF (a 3-texel box over the compares, read
as four sampler2DShadow gathers, or on software renderers as two fetches of a packed copy of
the map: PackedSunMap, packed_pcf), slope-scaled bias through polygon offset, and a fit snapped
to whole shadow-map texels. The fit
is a sphere, so its size does not change with the light's rotation, and snapping keeps texels
from crawling when the light (or, with a camera-fitted variant, the camera) moves.

Spot lights (passes/spotlights.py, perspective maps) and point lights (passes/pointlights.py,
six cube faces) render their maps with `render_depth` below, so every shadow map is drawn by the
same `draw_scene` with the same programs, polygon-offset bias and displacement LOD setting.

Displaced objects are tessellated in these passes too. By default they get the camera's LOD (so
a surface shadows itself with the same geometry it is drawn with); `shadow_lod` gives the passes
a policy of their own, measured against shadow-map texels, to study how much detail shadows need.
"""

from __future__ import annotations

from dataclasses import dataclass

from pyglm import glm

from tessera.gl.debug import label, pass_group
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.textures import read_red
from tessera.gpu_scene import DrawPass, GpuScene, draw_scene
from tessera.passes import displacement
from tessera.passes.displacement import LodView
from tessera.passes.parallax import relief_climbs
from tessera.passes.technique import THESIS, Setting, Technique, View

SHADOW_UNIT = 3
PACKED_UNIT = 15  # the sun's packed copy (software renderers; see packed_pcf)
# The packed copy is 16 bytes a texel (64 MiB at 2048^2): larger maps keep the four gathers.
PACKED_MAX_SIZE = 2048
PCF_TAPS = 3  # the PCF grid with PCF on: 3x3 texel steps (the sun's read as four gathers, shadow/lookup.glsl)


@dataclass(frozen=True)
class LightView:
    """One depth render from a light: where it looks from, and the LOD view its own
    `shadow_lod` policy measures against (texels of this map, not the camera's pixels)."""

    name: str
    view_proj: glm.mat4
    eye: glm.vec3
    lod_view: LodView


def depth_draw_pass(programs, frame, light: LightView) -> DrawPass:
    """The DrawPass of a depth-only render from `light`: position-only programs, casters only."""
    settings = frame.settings
    tessellated = None
    path = frame.displaced_path("depth")
    if path is not None:
        files = programs.stage_files("shadow", "depth") if path.stages is None else \
            path.stages | programs.stage_files("shadow", "depth", stages=("frag",))
        tessellated = programs.get(f"shadow/{path.label}", files, path.defines)
    plain = programs.technique("shadow", "depth")
    if displacement.displaced_casters(frame):
        policy, lod_view = displacement.caster_lod(frame), light.lod_view
    elif frame.shadow_lod is None or frame.lod.marches:
        policy, lod_view = frame.lod, frame.lod_view
    else:
        policy, lod_view = frame.shadow_lod, light.lod_view
    uniforms = {"u_view_proj": light.view_proj, "u_eye": light.eye}
    uniforms.update(displacement.lod_uniforms(policy, lod_view, frame.gl_max_level))
    # Casters outside the camera's view still cast: cull against the light's frustum only.
    uniforms.update(displacement.cull_uniforms(light.view_proj, light.eye, False, 0.0))
    patches = path.patches if path is not None else policy.tessellates  # contour casts from its shells
    return DrawPass(light.name, plain, tessellated, uniforms, patches=patches,
                    patches_per_draw=displacement.patches_per_draw(policy, frame.gl_max_level, frame.software) if patches else None,
                    shadow_casters_only=True, bind_materials=False, cull_displaced=policy.kind != "seed",
                    displacement_scale=settings.displacement_scale,
                    programs_for=lambda material: depth_programs(programs, material, plain, tessellated))


def depth_programs(programs, material, plain, tessellated) -> tuple:
    """A depth pass' programs for a part's material variant: masked and blended materials cast
    where they are drawn (cut out at their alpha cutoff: a blended surface casts where it is
    at least that opaque); displaced ones through the displaced path as they are."""
    if material.alpha == "opaque":
        return plain, tessellated
    defines = {"ALPHA_MASK": True, **({"VERTEX_EXTRAS": True} if material.extras else {})}
    return programs.technique("shadow", "depth", defines), tessellated


def compile_depth(programs, frame, gpu_scene: GpuScene, light: LightView) -> None:
    """Build every program a depth render from `light` draws this scene with (the renderer's
    prepare step: the first timed frame compiles nothing)."""
    draw = depth_draw_pass(programs, frame, light)
    for material in gpu_scene.material_variants():
        draw.programs(material)


def render_depth(ctx, programs, frame, gpu_scene: GpuScene, fbo, map_size: int, light: LightView) -> None:
    """Clear `fbo`'s depth and draw the scene's casters into it from `light`, with the
    slope-scaled polygon-offset bias of the settings. Sets (and resets) all the state it uses.

    With the shadow cache on, a map that already holds this very render is left as it is: the
    framebuffer remembers (in `extra`) the key of what it holds."""
    draw = depth_draw_pass(programs, frame, light)
    key = depth_content_key(frame, gpu_scene, draw, light, map_size, fbo)
    if frame.settings.shadow_cache and key is not None and fbo.extra == key:
        return
    with pass_group(ctx, light.name):
        fbo.use()
        ctx.viewport = (0, 0, map_size, map_size)
        fbo.clear(depth=1.0)
        ctx.enable_only(ctx.DEPTH_TEST)
        ctx.depth_func = "<"
        ctx.polygon_offset = (frame.settings.shadow_slope_bias, 1.0)  # slope-scaled bias
        ctx.patch_vertices = 3
        draw_scene(gpu_scene, draw)
        ctx.polygon_offset = (0.0, 0.0)
    fbo.extra = key


def depth_content_key(frame, gpu_scene: GpuScene, draw: DrawPass, light: LightView, map_size: int, fbo) -> tuple | None:
    """Everything a depth render depends on, or None where it depends on the camera (displaced
    casters tessellated as the camera sees them): equal keys draw equal maps."""
    settings = frame.settings
    displaced = draw.tessellated is not None
    if displaced and not coarse_casters(frame):
        return None
    programs = tuple((id(shader), shader.generation) for shader in (draw.plain, draw.tessellated) if shader is not None)
    lod = (str(frame.lod), str(frame.shadow_lod), settings.shadow_casters, settings.displacement_scale) if displaced else None
    view_proj = tuple(value for column in light.view_proj.to_list() for value in column)
    return (fbo.glo, map_size, gpu_scene.revision, view_proj, tuple(light.eye), light.lod_view.pixels_per_unit,
            lod, settings.shadow_slope_bias, programs)


def shadow_map_size_argument(text: str) -> int:
    """--shadow-map-size by the scene format's rule for `map_size`, so a flag and a file agree."""
    import argparse

    from tessera.scene.loader import SHADOW_MAP_SIZES

    value = int(text) if text.isdigit() else -1
    if value not in SHADOW_MAP_SIZES:
        raise argparse.ArgumentTypeError(f"must be a power of two from {SHADOW_MAP_SIZES[0]} to "
                                         f"{SHADOW_MAP_SIZES[-1]}, not {text!r}")
    return value


def set_depth_filter(texture, pcf: bool) -> None:
    import moderngl

    # Linear filtering on a depth-compare texture is the hardware's 2x2 PCF.
    texture.filter = (moderngl.LINEAR, moderngl.LINEAR) if pcf else (moderngl.NEAREST, moderngl.NEAREST)


def shadow_slots(lights, limit: int) -> list[int]:
    """Per light, its shadow-map slot or -1: the first `limit` lights that cast get one."""
    slots, used = [], 0
    for light in lights:
        if light.casts_shadows and used < limit:
            slots.append(used)
            used += 1
        else:
            slots.append(-1)
    return slots


def coarse_casters(frame) -> bool:
    """Whether shadow passes draw displaced surfaces coarser than the camera pass does: with a
    shadow LOD of their own, or as parallax shells (lookups then lift the receiver onto them)."""
    return frame.shadow_lod is not None or frame.lod.marches


def lifted_receivers(frame) -> bool:
    """Whether lookups lift the receiver onto a coarser caster. Not for displaced casters under
    a marching LOD: the lift would be the shell's, and the caster lies near the drawn surface."""
    return coarse_casters(frame) and not displacement.displaced_casters(frame)


RELIEF_SHADOWS = ("auto", "on", "off")  # RenderSettings.relief_shadows
# Under "auto" the relief ray takes no sample where every shadow its point could lie in is
# shorter than this on screen (parallax.glsl relief_shadow_pixels): such a shadow covers less
# than half of any pixel it crosses. 0.25, 0.5 and 1 px gave the same images on the default
# orbit and at a low sun as "on" (benchmarks/README.md, "Relief shadows").
RELIEF_MIN_SHADOW_PIXELS = 0.5


def relief_defines(frame) -> dict:
    """Relief shadows (RenderSettings.relief_shadows): under the marching LODs the shells cast
    into the sun's map and every lookup is lifted onto them, so the relief never shadows itself
    there; a short ray from the march's hit towards the sun through the height map does
    (displacement/parallax.glsl parallax_sun_visibility). Only where the lit pass marches (the
    tessellated LODs' casters are the displaced surface itself); compiled into displaced
    materials only (shadow/lit.glsl tests PARALLAX too)."""
    mode = frame.settings.relief_shadows
    if mode == "off" or not frame.lod.marches:
        return {}
    return {"RELIEF_SHADOWS": True, "RELIEF_AUTO": True} if mode == "auto" else {"RELIEF_SHADOWS": True}


def relief_uniforms(frame) -> dict:
    """"auto" looks for the relief's shadows only where they can show (RELIEF_MIN_SHADOW_PIXELS;
    its rule compiled in: RELIEF_AUTO); "on" marches every lit pixel's ray in full, without the
    rule's own cost (the reference the rule is checked against)."""
    return {"u_relief_min_pixels": RELIEF_MIN_SHADOW_PIXELS} if frame.settings.relief_shadows == "auto" else {}


RELIEF_HUD = {"auto": "relief shadows auto (where they can show)", "on": "relief shadows on (every lit pixel)",
              "off": "relief shadows off"}


def relief_hud_line(settings, lod) -> str | None:
    """The viewer's HUD line saying which relief shadows are drawn, where they can be drawn at
    all: with shadows and displacement on, under a marching LOD (`lod`, resolved)."""
    if not {"shadows", "displacement"} <= set(settings.techniques) or not lod.marches:
        return None
    return RELIEF_HUD[settings.relief_shadows]


def lookup_defines(frame) -> dict:
    """What the lit pass' lookups compile in (shadow/params.glsl, shadow/lookup.glsl).
    SHADOW_RECEIVER_LIFT: the receiver lift, only where displaced surfaces are drawn and their
    casters are coarser (elsewhere it is zero). SUN_PCF: the sun's 3x3 PCF (else one nearest
    compare). SUN_LIGHT_VARYING: the sun's map coordinates from
    the vertex stage, where every lit program of the frame starts at lighting/mesh.vert (plain
    meshes and parallax shells; the tessellation stages do not write them). Under `--dispatch
    subroutines` toggling displacement must compile nothing, so there both are decided as if
    displaced surfaces were drawn."""
    from tessera.passes.lighting import by_subroutines

    if by_subroutines(frame, "lit"):
        displaced, vertex_stage_writes = True, not frame.lod.tessellates
    else:
        path = frame.displaced_path("lit")
        displaced, vertex_stage_writes = path is not None, path is None or path.stages is None
    defines = {}
    if displaced and lifted_receivers(frame):
        defines["SHADOW_RECEIVER_LIFT"] = True
    if vertex_stage_writes:
        defines["SUN_LIGHT_VARYING"] = True
    if frame.settings.pcf:
        defines["SUN_PCF"] = True
    if packed_pcf(frame):
        defines["SUN_PACKED_PCF"] = True
    return defines


def packed_pcf(frame) -> bool:
    """Whether the sun's 3x3 PCF reads a packed copy of its map (shadow/pack.frag: two fetches a
    pixel instead of four gathers; llvmpipe pays per texture operation, lighting+shadows+normalmap
    ~0.88x at 1280x720, benchmarks/README.md). On software renderers only -- a GPU's gather is
    one instruction -- and only where the map is drawn once and kept (the shadow cache, casters
    that do not follow the camera): the copy is made each time the map is drawn, a full pass
    over it. Under `--dispatch subroutines` never, as toggling displacement must compile nothing."""
    from tessera.passes.lighting import by_subroutines

    if by_subroutines(frame, "lit"):
        return False
    settings = frame.settings
    if not (frame.software and settings.pcf and settings.shadow_cache):
        return False
    if settings.shadow_map_size > PACKED_MAX_SIZE:
        return False
    return frame.displaced_path("depth") is None or coarse_casters(frame)  # else depth_content_key is None


def common_lookup_uniforms(frame) -> dict:
    """The controls shadow/params.glsl shares between the sun, spot and point lookups."""
    settings = frame.settings
    return {
        "u_shadow_bias": settings.shadow_bias,
        "u_shadow_darkening": settings.shadow_darkening,
        "u_pcf_taps": PCF_TAPS if settings.pcf else 1,
    }


def release_target(ctx, fbo, texture) -> None:
    """A framebuffer and its texture released (either may be None), framebuffer 0 bound first."""
    if fbo is not None:
        unbind_framebuffers(ctx)
    for obj in (fbo, texture):
        if obj is not None:
            obj.release()


class ShadowPass:
    def __init__(self, ctx, programs, map_size: int):
        self.ctx = ctx
        self.programs = programs
        self.map_size = 0
        self.depth = None
        self.fbo = None
        self.light_view_proj = glm.mat4(1.0)
        self.light_projection = glm.mat4(1.0)
        self.light_eye = glm.vec3(0.0)
        self.empty_vao = None  # the shadow-map view's full-screen triangle
        self.packed = None  # PackedSunMap, made the first time a frame asks for it
        self.resize(map_size)

    def resize(self, map_size: int) -> None:
        map_size = int(min(map_size, self.ctx.info["GL_MAX_TEXTURE_SIZE"]))
        if map_size == self.map_size:
            return
        self.release()
        self.map_size = map_size
        self.depth = self.ctx.depth_texture((map_size, map_size))
        self.depth.repeat_x = self.depth.repeat_y = False
        self.depth.compare_func = "<="  # sampler2DShadow: lookups return the lit fraction
        self.fbo = self.ctx.framebuffer(depth_attachment=self.depth)
        label(self.depth, f"sun shadow map {map_size}^2")
        label(self.fbo, "sun shadow pass")

    def set_pcf(self, pcf: bool) -> None:
        set_depth_filter(self.depth, pcf)

    def fit(self, gpu_scene: GpuScene, direction: glm.vec3) -> glm.mat4:
        """The map covers the casters' bounding sphere across the light (a receiver outside
        it has no caster between it and the sun), and in depth reaches past every receiver
        (a ground plane beyond the casters still reads their shadow)."""
        low, high = gpu_scene.bounds(casters_only=True)
        center = (low + high) * 0.5
        radius = max(glm.length(high - low) * 0.5, 1e-3)
        light_dir = glm.normalize(direction)
        up = glm.vec3(0, 1, 0) if abs(light_dir.y) < 0.99 else glm.vec3(1, 0, 0)
        eye = center - light_dir * (2.0 * radius)
        view = glm.lookAt(eye, center, up)
        every_low, every_high = gpu_scene.bounds()
        corners = [glm.vec3(x, y, z) for x in (every_low.x, every_high.x) for y in (every_low.y, every_high.y)
                   for z in (every_low.z, every_high.z)]
        far = max([radius * 3.5] + [glm.dot(corner - eye, light_dir) * 1.001 for corner in corners])
        projection = glm.ortho(-radius, radius, -radius, radius, radius * 0.5, far)
        view_proj = projection * view
        # Snap: move the projection so the world origin falls on a texel corner.
        origin = view_proj * glm.vec4(0, 0, 0, 1)
        texels = glm.vec2(origin.x, origin.y) * (self.map_size * 0.5)
        offset = (glm.round(texels) - texels) / (self.map_size * 0.5)
        snap = glm.translate(glm.mat4(1.0), glm.vec3(offset.x, offset.y, 0.0))
        self.light_view_proj = snap * view_proj
        self.light_projection = projection
        self.light_eye = center - light_dir * (2.0 * radius)
        return self.light_view_proj

    def light_view(self) -> LightView:
        return LightView("shadow", self.light_view_proj, self.light_eye,
                         LodView.orthographic_view(self.light_eye, self.light_projection, self.map_size))

    def compile(self, frame, gpu_scene: GpuScene) -> None:
        compile_depth(self.programs, frame, gpu_scene, self.light_view())

    def render(self, frame, gpu_scene: GpuScene, sun_direction: glm.vec3) -> None:
        self.resize(frame.settings.shadow_map_size)
        self.fit(gpu_scene, sun_direction)
        render_depth(self.ctx, self.programs, frame, gpu_scene, self.fbo, self.map_size, self.light_view())
        if packed_pcf(frame):
            if self.packed is None:
                self.packed = PackedSunMap(self.ctx, self.programs)
            self.packed.update(self.depth, self.map_size, self.fbo.extra)

    def lookup_uniforms(self, frame, sun_direction: glm.vec3) -> dict:
        uniforms = common_lookup_uniforms(frame)
        uniforms.update({
            "u_shadow_map": SHADOW_UNIT,
            "u_shadow_packed": PACKED_UNIT,
            "u_light_matrix": self.light_view_proj,
            "u_shadow_light_dir": glm.normalize(sun_direction),
        })
        return uniforms

    def bind(self, pcf: bool) -> None:
        self.set_pcf(pcf)
        self.depth.use(SHADOW_UNIT)
        if self.packed is not None:
            self.packed.texture.use(PACKED_UNIT)

    def show(self) -> None:
        """The shadow-map view: the depth map, contrast-stretched, over the whole target. Compare
        mode is switched off while it is sampled as plain depth."""
        import moderngl

        from tessera.gl.uniforms import set_uniforms

        ctx, programs = self.ctx, self.programs
        shader = programs.get("debug/shadowmap", programs.stage_files("debug", "fullscreen", stages=("vert",))
                              | programs.stage_files("debug", "shadowmap", stages=("frag",)))
        with pass_group(ctx, "shadowmap view"):
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            self.depth.compare_func = ""
            self.depth.use(0)
            set_uniforms(shader.program, {"u_depth": 0, "u_depth_range": glm.vec2(0.2, 1.0)})
            if self.empty_vao is None or self.empty_vao.program is not shader.program:
                if self.empty_vao is not None:
                    self.empty_vao.release()
                self.empty_vao = ctx.vertex_array(shader.program, [])
            self.empty_vao.render(moderngl.TRIANGLES, vertices=3)
            self.depth.compare_func = "<="

    def release(self) -> None:
        release_target(self.ctx, self.fbo, self.depth)
        self.fbo = self.depth = None
        if self.packed is not None:
            self.packed.release()
            self.packed = None


class PackedSunMap:
    """The sun's map repacked for pcf_3x3_packed (shadow/pack.frag): per texel the 16-bit depths
    of the 4x2 texels around it, an RGBA32UI texture of the map's size. Remade when the map was
    redrawn (its framebuffer's content key, render_depth) or resized."""

    def __init__(self, ctx, programs):
        self.ctx, self.programs = ctx, programs
        self.texture = self.fbo = self.vao = None
        self.size = 0
        self.packed_key = None  # the content key of the map it was made from

    def update(self, depth, map_size: int, content_key) -> None:
        import moderngl

        from tessera.gl.uniforms import set_uniforms

        if map_size != self.size:
            self._release_targets()
            self.texture = self.ctx.texture((map_size, map_size), 4, dtype="u4")
            self.texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
            self.fbo = self.ctx.framebuffer(color_attachments=[self.texture])
            self.size, self.packed_key = map_size, None
            label(self.texture, f"sun shadow map packed {map_size}^2")
        if content_key is not None and content_key == self.packed_key:
            return
        shader = self.programs.get("shadow/pack", self.programs.stage_files("debug", "fullscreen", stages=("vert",))
                                   | self.programs.stage_files("shadow", "pack", stages=("frag",)))
        if self.vao is None or self.vao.program is not shader.program:
            if self.vao is not None:
                self.vao.release()
            self.vao = self.ctx.vertex_array(shader.program, [])
        with pass_group(self.ctx, "shadow packed"):
            self.fbo.use()
            self.ctx.viewport = (0, 0, map_size, map_size)
            self.ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
            depth.compare_func = ""  # read as plain depth
            depth.use(SHADOW_UNIT)
            set_uniforms(shader.program, {"u_depth": SHADOW_UNIT})
            self.vao.render(moderngl.TRIANGLES, vertices=3)
            depth.compare_func = "<="
        self.packed_key = content_key

    def _release_targets(self) -> None:
        release_target(self.ctx, self.fbo, self.texture)
        self.fbo = self.texture = None

    def release(self) -> None:
        self._release_targets()
        if self.vao is not None:
            self.vao.release()
            self.vao = None


class Shadows(Technique):
    """Shadow maps: the sun's here; spot and point lights draw theirs with `render_depth` when
    this technique is on (passes/spotlights.py, passes/pointlights.py)."""

    name = "shadows"
    summary = "depth maps from the sun (and spot/point lights that cast): hardware PCF, slope-scaled bias"
    title = "Shadows"
    short = "S"
    bench = THESIS
    lit_files = ("shadow/lit.glsl",)
    hooks = {"surface": "shadows_surface", "material": "shadows_sun"}
    settings = (
        Setting("shadow_map_size", None, "the sun's shadow map size", kind="size", label="map size"),
        Setting("shadow_bias", None, "constant depth bias of every lookup", panel_low=0.0, panel_high=0.01, label="depth bias", fmt="%.4f"),
        Setting("shadow_slope_bias", None, "slope-scaled bias (polygon offset factor) of every depth pass",
                panel_low=0.0, panel_high=8.0,
                label="slope bias"),
        Setting("shadow_darkening", None, "the share of diffuse light kept in shadow (the seed's 0.25)",
                panel_low=0.0, panel_high=1.0,
                label="in shadow"),
        Setting("pcf", None, "3x3 PCF (a 3-texel box over the compares) instead of one nearest compare", kind="bool", label="PCF (sampler2DShadow)"),
        Setting("shadow_cache", None, "draw a static light's map once", kind="bool", label="shadow cache (static maps drawn once)"),
        Setting("relief_shadows", None, "under --lod parallax/contour: the sun's shadows of the height-mapped relief on itself "
                "(brick edges and mortar at a low sun), from a short ray through the height map beside the shells' cached map; "
                "auto: only where such a shadow can be half a pixel long or more, on: every lit pixel's ray",
                flag="--relief-shadows", kind="choice", choices=RELIEF_SHADOWS, label="relief shadows (height-map ray)",
                metavar="auto|on|off"),
    )
    views = (View("shadowmap", "the sun's depth map, contrast-stretched", key="M", main="own", background=(0.0, 0.0, 0.0)),)

    def __init__(self, gpu):
        super().__init__(gpu)
        self.sun = ShadowPass(gpu.ctx, gpu.programs, gpu.settings.shadow_map_size)
        self.relief_rule = False  # whether this frame's lit pass has auto's rule, which reads the climbs (bind)
        self.climbs: dict[int, object] = {}  # per height texture: its relief_climbs

    def takes_part(self, frame) -> bool:
        return frame.technique(self.name) or self._view_shown(frame)

    @classmethod
    def add_arguments(cls, parser, defaults) -> None:
        parser.add_argument("--shadow-map-size", type=shadow_map_size_argument, default=None, metavar="N",
                            help="shadow map resolution, a power of two in 64..16384 "
                                 "(default: the scene file's, 2048 if it says none)")
        parser.add_argument("--no-pcf", action="store_true", help="single shadow-map lookup instead of PCF")
        parser.add_argument("--no-shadow-cache", action="store_true",
                            help="redraw every shadow map every frame (default: only when light, casters or settings change)")
        super().add_arguments(parser, defaults)  # the declared settings with a flag: --relief-shadows

    @classmethod
    def settings_from_args(cls, args, scene) -> dict:
        """The flags, and what they leave open from the scene file's [shadows] table."""
        from tessera.scene.scene import ShadowSettings

        shadows = scene.shadows if scene is not None else ShadowSettings()
        map_size = args.shadow_map_size or shadows.map_size  # both checked by one rule: SHADOW_MAP_SIZES
        return {"shadow_map_size": map_size, "shadow_bias": shadows.depth_bias, "shadow_slope_bias": shadows.slope_bias,
                "shadow_darkening": shadows.darkening, "pcf": shadows.pcf and not args.no_pcf,
                "shadow_cache": not getattr(args, "no_shadow_cache", False), **super().settings_from_args(args, scene)}

    def _view_shown(self, frame) -> bool:
        return frame.view is not None and frame.view.name == "shadowmap"

    def _sun_direction(self) -> glm.vec3:
        sun = self.gpu.scene.sun
        return glm.normalize(glm.vec3(*(sun.direction if sun else (0, -1, 0))))

    def lit_defines(self, frame, variant: str) -> dict:
        if not frame.technique(self.name):
            return {}
        return {"SHADOWS": True, **lookup_defines(frame), **relief_defines(frame)}

    def prepare(self, frame) -> None:
        self.sun.fit(self.gpu.gpu_scene, self._sun_direction())
        self.sun.compile(frame, self.gpu.gpu_scene)

    def render_maps(self, frame) -> None:
        if (frame.technique(self.name) and self.gpu.scene.sun is not None) or self._view_shown(frame):
            self.sun.render(frame, self.gpu.gpu_scene, self._sun_direction())

    def bind(self, frame) -> dict:
        if self.gpu.scene.sun is not None:
            self.sun.bind(frame.settings.pcf)
        self.relief_rule = frame.technique(self.name) and "RELIEF_AUTO" in relief_defines(frame)
        return self.sun.lookup_uniforms(frame, self._sun_direction()) | relief_uniforms(frame)

    def bind_object(self, obj, part) -> dict:
        """Relief shadows' climb table of a displaced part's height map (auto's rule's data; `on`
        marches without it, so it is not worked out there)."""
        if not self.relief_rule or not part.material.displaced:
            return {}
        height = part.material.height
        if height.glo not in self.climbs:
            self.climbs[height.glo] = relief_climbs(read_red(height))
        return {"u_relief_climbs": self.climbs[height.glo]}

    def draw_view(self, fbo, frame, view) -> None:
        self.sun.show()

    def release(self) -> None:
        self.sun.release()
        self.climbs.clear()
        if self.sun.empty_vao is not None:
            self.sun.empty_vao.release()


TECHNIQUE = Shadows
