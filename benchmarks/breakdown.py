"""Where a frame's time goes: variants of one configuration, measured interleaved in one process.

    .venv/bin/python benchmarks/breakdown.py --set lit [--size 1280x720] [--views 4] [--rounds 5]

A variant is render settings plus optional edits to shader files (written to a temporary
folder searched before the packaged shaders, TESSERA_SHADER_DIR), e.g. the sun's lookup
replaced by `return 1.0;` to see what the lookup costs. Every variant renders the same views
(orbit times 0, 24/views, ...), round after round, the variants' order rotated each round, so
a busy machine's drift is spread over all of them. Reported per variant: the median over
rounds of the frame time (CPU clock around renderer.render + glFinish: `cpu-finish`), its
min..max over rounds, and the ratio to the set's first variant, each round's ratio taken in
that round (paired). Each variant's first frame (llvmpipe's shader JIT) is not measured.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

FOUR = ("displacement", "lighting", "shadows", "normalmap")
EVERYTHING = FOUR + ("specular", "pointlights", "spotlights", "ao", "pbr")
LSN = ("lighting", "shadows", "normalmap")


@dataclass
class Variant:
    label: str
    techniques: tuple = FOUR
    settings: dict = field(default_factory=dict)
    # shader file (relative to shaders/) -> list of (old text, new text) replacements
    edits: dict = field(default_factory=dict)
    tweak: object = None  # called with the renderer after it is made (a knob not in the settings)
    ref: int = 0  # the variant its ratio is taken against (the set's first by default)


SUN_LOOKUP_OFF = {"shadow/lit.glsl": [("s.sun_visibility = sun_matters ? shadow_visibility(s.position, s.normal) : 0.0;",
                                       "s.sun_visibility = sun_matters ? 1.0 : 0.0;")]}
NORMAL_MAP_OFF = {"normalmap/normalmap.glsl": [(
    "s.normal = apply_normal_map(map_uv(s, u_normal_uv, u_normal_uv_other), s.normal, s.tangent, s.bitangent);", "")]}
# The sun's 3x3 PCF before 2026-12-22 (issue 16): nine hardware 2x2 compares one texel apart,
# the four corner ones first, the other five skipped (under a branch) where those agree. The
# same kernel as shadow/lookup.glsl's pcf_3x3 (four gathers), which replaced it.
NINE_LOOKUPS = """    vec2 texel = 1.0 / vec2(textureSize(u_shadow_map, 0));
    if (EARLY_OUT) {
        float corners = texture(u_shadow_map, vec3(p.xy + vec2(-1.0, -1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(1.0, -1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(-1.0, 1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(1.0, 1.0) * texel, depth));
        if (corners == 0.0 || corners == 4.0) {
            return 0.25 * corners;
        }
    }
    float sum = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            sum += texture(u_shadow_map, vec3(p.xy + vec2(x, y) * texel, depth));
        }
    }
    return sum / 9.0;
"""
# The same kernel from four filtered lookups: on each axis the texel pair (i-1, i) weighted
# (1-f, 1) is one linear lookup between them with weight 2-f, the pair (i+1, i+2) weighted (1, f)
# one with weight 1+f.
FOUR_LINEAR_LOOKUPS = """    vec2 size = vec2(textureSize(u_shadow_map, 0));
    vec2 t = p.xy * size - 0.5;
    vec2 i = floor(t);
    vec2 f = t - i;
    vec2 low = (i - 0.5 + 1.0 / (2.0 - f)) / size, high = (i + 1.5 + f / (1.0 + f)) / size;
    vec2 w_low = 2.0 - f, w_high = 1.0 + f;
    float sum = texture(u_shadow_map, vec3(low.x, low.y, depth)) * w_low.x * w_low.y
              + texture(u_shadow_map, vec3(high.x, low.y, depth)) * w_high.x * w_low.y
              + texture(u_shadow_map, vec3(low.x, high.y, depth)) * w_low.x * w_high.y
              + texture(u_shadow_map, vec3(high.x, high.y, depth)) * w_high.x * w_high.y;
    return sum / 9.0;
"""
RELIEF_STEPS = ("        steps = clamp(int(ceil(texels / u_parallax_texels_per_step)), 1, u_parallax_max_steps);",
                "        steps = clamp(int(ceil(texels / (STEP))), 1, u_parallax_max_steps);")  # the relief ray's, not the march's
RELIEF_RULE = "        if (relief_shadow_pixels(uv_span, rise, mip, uv_dx, uv_dy) < u_relief_min_pixels) {"
SUN_PCF_CALL = "    return pcf_3x3(u_shadow_map, p.xy, depth);\n"
PCF_NINE_EARLY_OUT = {"shadow/lookup.glsl": [(SUN_PCF_CALL, NINE_LOOKUPS.replace("EARLY_OUT", "true"))]}
PCF_NO_EARLY_OUT = {"shadow/lookup.glsl": [(SUN_PCF_CALL, NINE_LOOKUPS.replace("EARLY_OUT", "false"))]}
PCF_FOUR_LINEAR = {"shadow/lookup.glsl": [(SUN_PCF_CALL, FOUR_LINEAR_LOOKUPS)]}
# The sun's lookup piece by piece (shadow/lookup.glsl, issue 16): its map point computed per pixel
# (as before SUN_LIGHT_VARYING), its bounds test and slope bias dropped, its four gathers replaced
# by arithmetic on the same coordinates; sample_map with explicit gradients (as under PARALLAX).
SUN_POINT_PER_PIXEL = {"shadow/lookup.glsl": [("#if defined(SUN_LIGHT_VARYING) && !defined(PARALLAX)", "#if 0")]}
SUN_NO_BOUNDS = {"shadow/lookup.glsl": [(
    "    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) {\n        return 1.0;  // outside the map: nothing there casts\n    }\n", "")]}
SUN_CONSTANT_BIAS = {"shadow/lookup.glsl": [(
    "    float bias = u_shadow_bias * clamp(sqrt(1.0 - cos_theta * cos_theta) / cos_theta, 1.0, 4.0);",
    "    float bias = u_shadow_bias * (1.0 + 0.0 * cos_theta);")]}
SUN_NO_GATHERS = {"shadow/pcf.glsl": [(
    "    vec4 low_low = textureGather(map, (i + vec2(0.0, 0.0)) / size, depth);\n"
    "    vec4 high_low = textureGather(map, (i + vec2(2.0, 0.0)) / size, depth);\n"
    "    vec4 low_high = textureGather(map, (i + vec2(0.0, 2.0)) / size, depth);\n"
    "    vec4 high_high = textureGather(map, (i + vec2(2.0, 2.0)) / size, depth);\n"
    "    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);",
    "    return f.x * f.y + depth;")]}
SAMPLE_MAP_GRADIENTS = {"common/surface.glsl": [("#ifdef PARALLAX\n    return textureGrad", "#if 1\n    return textureGrad")]}
ALBEDO_OFF = {"lighting/lit.frag": [("vec4 base = sample_map(u_albedo_map, s);", "vec4 base = vec4(1.0);")]}


# The march piece by piece (issue 17, fifth session): contour:32 (auto on llvmpipe) and parallax.
MARCH_STEPS = "    int steps = clamp(int(ceil(texels / u_parallax_texels_per_step)), 1, u_parallax_max_steps);"
MARCH_ONE_STEP = {"displacement/parallax.glsl": [(MARCH_STEPS, MARCH_STEPS.replace("u_parallax_max_steps)", "min(u_parallax_max_steps, 1))"))]}
SLAB_LOOP_DO_WHILE = """    if (t > 1.0) {
        int i = 1;
        do {
            float ti = float(i) * dt;
            vec3 x = a + span * ti;
            float gap = x.z - parallax_height(x.xy, mip);
            lookups += 1.0;
            if (gap <= 0.0) {
                t = ti - dt * gap / (gap - previous_gap);
                break;
            }
            previous_gap = gap;
        } while (++i <= steps);
    }
"""
# slab_march's loop as it was before the fifth session: a `for` whose condition ends it (one
# more masked pass on llvmpipe after every lane's hit)
SLAB_LOOP_FOR = {"displacement/parallax.glsl": [(SLAB_LOOP_DO_WHILE, """    for (int i = 1; i <= steps && t > 1.0; ++i) {
        float ti = float(i) * dt;
        vec3 x = a + span * ti;
        float gap = x.z - parallax_height(x.xy, mip);
        lookups += 1.0;
        if (gap <= 0.0) {
            t = ti - dt * gap / (gap - previous_gap);
        }
        previous_gap = gap;
    }
""")]}
RELIEF_LOOP_DO_WHILE = """    if (steps > 1) {
        int i = 1;
        do {
            float ti = float(i) * dt;
            lookups += 1.0;
            if (height + rise * ti - parallax_height(uv + uv_span * ti, mip) < -RELIEF_TOLERANCE) {
                visible = 0.0;
                break;
            }
        } while (++i < steps);
    }
"""
# the relief-shadow ray as it was before: a `for` that runs to its count where nothing blocks it
RELIEF_LOOP_FOR = {"displacement/parallax.glsl": [(RELIEF_LOOP_DO_WHILE, """    for (int i = 1; i < steps; ++i) {
        float ti = float(i) * dt;
        lookups += 1.0;
        if (height + rise * ti - parallax_height(uv + uv_span * ti, mip) < -RELIEF_TOLERANCE) {
            return 0.0;
        }
    }
""")]}
CONTOUR_CALL = "    if (!slab_march(u_eye, s.to_slab, hull, s.position, s.uv, s.height, mip, s.march_steps)\n        || !(hull || gl_FrontFacing)) {"
CONTOUR_NO_MARCH = {"displacement/lit.glsl": [(CONTOUR_CALL, "    mip = parallax_mip(s.position, u_eye);\n    if (!(hull || gl_FrontFacing)) {")]}
PARALLAX_NO_MARCH = {"displacement/lit.glsl": [(
    "    parallax_march(u_eye, s.to_slab, s.position, s.uv, s.height, mip, s.march_steps);",
    "    mip = parallax_mip(s.position, u_eye);")]}
SLOPE_OFF = {"displacement/parallax.glsl": [("    vec2 slope = textureLod(u_parallax_slope, image_uv(uv), mip).rg;",
                                              "    vec2 slope = vec2(0.0 * mip);")]}
# the march's height lookups replaced by arithmetic on the same uv (no texture unit touched;
# the loop keeps its run-time count): what the lookups themselves cost
MARCH_LOOKUPS_ARITHMETIC = {"displacement/parallax.glsl": [(
    "    float h = textureLod(u_parallax_height, image_uv(uv), mip).r;",
    "    float h = 0.5 + 0.4 * fract(uv.x * 7.0 + uv.y * 3.0 + 0.01 * mip);")]}
# sample_map's footprint as one LOD per fragment (textureLod) instead of per-pixel gradients
MAP_LOD_ONCE = {"common/surface.glsl": [(
    "    return textureGrad(map, image_uv(s.uv), vec2(s.uv_dx.x, -s.uv_dx.y), vec2(s.uv_dy.x, -s.uv_dy.y));",
    "    vec2 size = vec2(textureSize(map, 0));\n"
    "    float rho = max(dot(s.uv_dx * size, s.uv_dx * size), dot(s.uv_dy * size, s.uv_dy * size));\n"
    "    return textureLod(map, image_uv(s.uv), 0.5 * log2(max(rho, 1e-12)));")]}


SPECULAR_MAP_OFF = {"specular/specular.glsl": [("vec4 map = sample_map(u_specular_map, s);", "vec4 map = vec4(1.0);")]}
SPECULAR_RESPONSE_OFF = {"specular/specular.glsl": [("    return blinn_phong(s.normal, to_light, s.to_eye, radiance);",
                                                     "    return vec3(0.0 * g_shininess) * g_specular_color;")]}

# Both spot maps looked up and one chosen per tap (before SPOT_SHADOW_MAPS).
SPOT_EITHER_MAP = {"spotlights/spotlights.glsl": [("#if SPOT_SHADOW_MAPS < 2", "#if 0")]}

PREPASS_PLAIN = {"ao/depth.frag": [("    techniques_surface(s);\n", "")]}
# The local lights' shadow lookups dropped (what the lights' own arithmetic costs), and their
# light counts read at run time (as under --dispatch subroutines) instead of compiled in.
SPOT_NO_LOOKUPS = {"spotlights/spotlights.glsl": [("            sum += spot_shadow_lookup(slot, vec3(uv + vec2(x, y) * texel, depth));",
                                                   "            sum += 1.0;")]}
POINT_NO_LOOKUPS = {"pointlights/pointlights.glsl": [("                visibility = point_visibility(light, slot, world_position, normal, to_light);", "")]}
POINT_COUNT_AT_RUN_TIME = {"pointlights/pointlights.glsl": [("#ifdef POINT_LIGHTS\n", "#ifdef POINT_LIGHTS_NOT_USED\n")]}
SPOT_COUNT_AT_RUN_TIME = {"spotlights/spotlights.glsl": [("#ifdef SPOT_LIGHTS\n", "#ifdef SPOT_LIGHTS_NOT_USED\n")]}


def ao_downscale(factor: int):
    def tweak(renderer):
        renderer.techniques["ao"].ao.downscale = factor
    return tweak


def ao_coarse(factor: int):
    def tweak(renderer):
        renderer.techniques["ao"].ao.coarse = factor
    return tweak


TANGENT_SIGN_PLAIN = {"common/vertex_inputs.glsl": [
    ("(in_tangent.w < 0.0 ? -1.0 : 1.0) * (determinant(mat3(in_model)) < 0.0 ? -1.0 : 1.0)",
     "(in_tangent.w < 0.0 ? -1.0 : 1.0)")]}
# The normal map's parts (issue 16, fifth session): its fetch replaced by a constant (the TBN
# arithmetic kept), and the tangent frame used as interpolated (the final normalize kept).
NORMAL_FETCH_CONSTANT = {"normalmap/normalmap.glsl": [("vec2 xy = texture(u_normal_map, image_uv(uv)).rg * 2.0 - 1.0;",
                                                       "vec2 xy = uv * 1e-6;")]}
TBN_NOT_NORMALIZED = {"normalmap/normalmap.glsl": [("mat3 tbn = mat3(normalize(tangent), normalize(bitangent), normal);",
                                                    "mat3 tbn = mat3(tangent, bitangent, normal);")]}
BITANGENT_BY_CROSS = {"normalmap/normalmap.glsl": [("mat3 tbn = mat3(normalize(tangent), normalize(bitangent), normal);",
                                                    "mat3 tbn = mat3(normalize(tangent), cross(normal, normalize(tangent)), normal);")]}
NORMAL_MAP_OFF_FRAME_KEPT = {"normalmap/normalmap.glsl": [(
    "s.normal = apply_normal_map(map_uv(s, u_normal_uv, u_normal_uv_other), s.normal, s.tangent, s.bitangent);",
    "s.normal = normalize(s.normal + 1e-6 * (s.tangent + s.bitangent));")]}
# The sun's PCF from its four gathers where the packed copy would be read (passes/shadow.py
# packed_pcf; the copy is still made, once, as the map is cached).
SUN_GATHERS_NOT_PACKED = {"shadow/lookup.glsl": [("#if defined(SUN_PCF) && defined(SUN_PACKED_PCF)", "#if 0")]}
NORMAL_MAP_AT_UV = {"normalmap/normalmap.glsl": [("apply_normal_map(map_uv(s, u_normal_uv, u_normal_uv_other), ",
                                                  "apply_normal_map(s.uv, ")]}

BACK_FACE_FRAME_KEPT = {"lighting/lit.frag": [("        s.tangent = -s.tangent;\n        s.bitangent = -s.bitangent;\n", "")]}


def own_map_uvs_on(renderer):
    """map_uv's per-map transform and UV set compiled in for every material (as 1ab42d7 drew the
    thesis materials; MaterialVariant.own_map_uvs)."""
    scene = renderer.gpu_scene
    for batch in scene.batches:
        batch.material.__dict__["own_map_uvs"] = True  # the cached property's value
    scene.own_map_uvs = True


def culling_off(renderer):
    """Every instance drawn in every pass (1ab42d7's per-instance frustum culling skipped)."""
    import numpy as np

    scene = renderer.gpu_scene
    scene.visible = lambda view_proj, casters_only: (np.ones(len(scene.instance_rows), bool) & scene.instance_casts
                                                     if casters_only else np.ones(len(scene.instance_rows), bool))


TRILINEAR = {"texture_filter": "trilinear"}  # the material maps' filter before 2026-12-22 (issue 16)


def one_level(key: str):
    """Material map `key` minified from one mip level (LINEAR_MIPMAP_NEAREST), the others as set."""
    def tweak(renderer):
        import moderngl

        for batch in renderer.gpu_scene.batches:
            if batch.material.has_map[key]:
                batch.material.textures[key].filter = (moderngl.LINEAR_MIPMAP_NEAREST, moderngl.LINEAR)
    return tweak


def normal_maps_as_rgba8(renderer):
    """The normal maps (RG8 once decoded from BC5 on a software renderer) copied to RGBA8, every
    level (B 0, A 255): whether llvmpipe samples four 8-bit channels faster than two."""
    from tessera.gl.textures import bound_on_scratch_unit, define_levels

    ctx, GL = renderer.ctx, renderer.glcontext.GL
    copies = {}
    for batch in renderer.gpu_scene.batches:
        material = batch.material
        texture = material.textures["normal"]
        if not material.has_map["normal"] or texture.components != 2:
            continue
        if id(texture) not in copies:
            levels, sizes = [], []
            with bound_on_scratch_unit(GL, ctx, texture.glo):
                for level in range(32):
                    width = int(GL.glGetTexLevelParameteriv(GL.GL_TEXTURE_2D, level, GL.GL_TEXTURE_WIDTH))
                    height = int(GL.glGetTexLevelParameteriv(GL.GL_TEXTURE_2D, level, GL.GL_TEXTURE_HEIGHT))
                    if width == 0 or height == 0:
                        break
                    pixels = bytearray(width * height * 4)
                    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
                    GL.glGetTexImage(GL.GL_TEXTURE_2D, level, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE, pixels)
                    levels.append(bytes(pixels))
                    sizes.append((width, height))
            copy = ctx.texture(sizes[0], 4, levels[0], alignment=1)
            define_levels(copy, sizes, levels, None, 4, "f1")
            copy.filter, copy.anisotropy = texture.filter, 1.0
            copy.repeat_x, copy.repeat_y = texture.repeat_x, texture.repeat_y
            copies[id(texture)] = copy
        material.textures["normal"] = copies[id(texture)]


class _DepthOnlyClear:
    """A framebuffer whose clear leaves the colour as it is (what skipping the colour clear saves)."""

    def __init__(self, fbo):
        self._fbo = fbo

    def __getattr__(self, name):
        return getattr(self._fbo, name)

    def clear(self, *colour, depth=1.0, **_):
        from OpenGL import GL

        GL.glClearDepth(depth)
        GL.glClear(GL.GL_DEPTH_BUFFER_BIT)


def colour_clear_skipped(renderer):
    main_pass = renderer._main_pass
    renderer._main_pass = lambda fbo, frame: main_pass(_DepthOnlyClear(fbo), frame)


# The albedo and normal maps' mip level: llvmpipe's texture() picks it per 2x2 quad; asked once
# (textureQueryLod on the normal map, the same size as the albedo in the default scene) and
# handed to both as textureLod, or per map by textureLod(textureQueryLod).
SHARED_LOD = {
    "common/surface.glsl": [("vec4 sample_map(sampler2D map, Surface s) {\n#ifdef PARALLAX",
                             "float g_map_lod = 0.0;\nvec4 sample_map(sampler2D map, Surface s) {\n"
                             "    return textureLod(map, image_uv(s.uv), g_map_lod);\n#ifdef PARALLAX")],
    "normalmap/normalmap.glsl": [("vec2 xy = texture(u_normal_map, image_uv(uv)).rg * 2.0 - 1.0;",
                                  "g_map_lod = textureQueryLod(u_normal_map, image_uv(uv)).y;\n"
                                  "    vec2 xy = textureLod(u_normal_map, image_uv(uv), g_map_lod).rg * 2.0 - 1.0;")]}
QUERIED_LOD = {
    "common/surface.glsl": [("vec4 sample_map(sampler2D map, Surface s) {\n#ifdef PARALLAX",
                             "vec4 sample_map(sampler2D map, Surface s) {\n"
                             "    return textureLod(map, image_uv(s.uv), textureQueryLod(map, image_uv(s.uv)).y);\n#ifdef PARALLAX")],
    "normalmap/normalmap.glsl": [("vec2 xy = texture(u_normal_map, image_uv(uv)).rg * 2.0 - 1.0;",
                                  "vec2 xy = textureLod(u_normal_map, image_uv(uv), textureQueryLod(u_normal_map, image_uv(uv)).y).rg * 2.0 - 1.0;")]}


def heights_r8(renderer):
    """Every height map replaced by an 8-bit copy of its levels (the files' are 16-bit): what
    llvmpipe's 8-bit sampling path is worth to the march."""
    import numpy as np

    from tessera.gl.textures import define_levels, read_red

    done = {}
    for material in renderer.gpu_scene._materials_by_content.values():
        if not material.has_map["height"]:
            continue
        old = material.height
        if old.glo not in done:
            count = 1 + int(np.log2(max(old.size)))
            levels = [np.clip(np.rint(read_red(old, k) * 255.0), 0, 255).astype(np.uint8).tobytes() for k in range(count)]
            sizes = [(max(1, old.size[0] >> k), max(1, old.size[1] >> k)) for k in range(count)]
            new = old.ctx.texture(sizes[0], 1, levels[0], dtype="f1")
            define_levels(new, sizes, levels, None, 1, "f1")
            new.filter, new.repeat_x, new.repeat_y = old.filter, old.repeat_x, old.repeat_y
            done[old.glo] = new
        material.textures["height"] = done[old.glo]


def march_nearest(renderer):
    """The march's height lookups unfiltered (nearest texel, nearest mip): what bilinear costs."""
    import moderngl

    renderer.gpu_scene.parallax_sampler.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)


def plain_first(renderer):
    """The opaque draws reordered for this renderer's frames: undisplaced parts first (the
    columns, cheap to shade, then hide the displaced walls and floor behind them from the
    march: llvmpipe tests depth before the fragment shader), the displaced parts nearest first."""
    import tessera.gpu_scene as gpu_scene

    original_order, original_render = gpu_scene._first_seen_order, renderer.render

    def order(draws):
        key = original_order(draws)
        return lambda item: (item.member is not None, item.distance if item.member is not None else 0.0, key(item))

    def render(*args, **kwargs):
        gpu_scene._first_seen_order = order
        try:
            return original_render(*args, **kwargs)
        finally:
            gpu_scene._first_seen_order = original_order
    renderer.render = render


def lights_unculled(renderer):
    """Every lit draw with every local light, as before the lights' reach culled the draws
    (passes/light_reach.py): the lit pass asks for no reach while this renderer draws."""
    from tessera.passes import lighting

    render = renderer.render

    def unculled(*args, **kwargs):
        reach = lighting.draw_reach
        lighting.draw_reach = lambda *a, **k: None
        try:
            return render(*args, **kwargs)
        finally:
            lighting.draw_reach = reach

    renderer.render = unculled


def grid_drawn(renderer):
    """Every undisplaced part drawn from its mesh's own triangles, as before the coarse index
    lists (scene/coplanar.py): the renderer's geometries answer no coarse range while it draws."""
    import tessera.gpu_scene as gpu_scene

    render, coarse_range = renderer.render, gpu_scene.GpuGeometry.coarse_range

    def fine(*args, **kwargs):
        gpu_scene.GpuGeometry.coarse_range = lambda self, first, count: (first, count)
        try:
            return render(*args, **kwargs)
        finally:
            gpu_scene.GpuGeometry.coarse_range = coarse_range

    renderer.render = fine


def dispatch_pairs() -> list[Variant]:
    """`--dispatch variants` then `subroutines`, per technique set and view; each subroutine
    variant's ratio is to its own variants twin."""
    cases = [("base (no technique)", (), {}), ("lighting", ("lighting",), {}), ("lighting+shadows+normalmap", LSN, {}),
             ("the four", FOUR, {}), ("everything", FOUR + ("specular", "pointlights", "spotlights", "ao"), {}),
             ("the four, view normals", FOUR, {"view": "normals"})]
    pairs = []
    for label, techniques, settings in cases:
        pairs.append(Variant(f"{label}, variants", techniques, settings, ref=len(pairs)))
        pairs.append(Variant(f"  subroutines", techniques, settings | {"dispatch": "subroutines"}, ref=len(pairs) - 1))
    return pairs


def variant_sets() -> dict[str, list[Variant]]:
    return {
        "dispatch": dispatch_pairs(),
        # what 1ab42d7 (pbr, instancing) added to the default scene's frame, piece by piece
        "regress": [
            Variant("base", ()),
            Variant("  base, tangent sign without determinant", (), edits=TANGENT_SIGN_PLAIN),
            Variant("  base, culling off", (), tweak=culling_off),
            Variant("lighting+shadows+normalmap", LSN, ref=3),
            Variant("  tangent sign without determinant", LSN, edits=TANGENT_SIGN_PLAIN, ref=3),
            Variant("  normal map at s.uv (no map_uv at all)", LSN, edits=NORMAL_MAP_AT_UV, ref=3),
            Variant("  culling off", LSN, tweak=culling_off, ref=3),
            Variant("  map_uv compiled in (1ab42d7..a29979b)", LSN, tweak=own_map_uvs_on, ref=3),
            Variant("the four", FOUR, ref=8),
            Variant("  the four, normal map at s.uv (no map_uv)", FOUR, edits=NORMAL_MAP_AT_UV, ref=8),
            Variant("  the four, back faces keep their tangent frame", FOUR, edits=BACK_FACE_FRAME_KEPT, ref=8),
            Variant("  the four, culling off", FOUR, tweak=culling_off, ref=8),
        ],
        # the thesis' lit pass without displacement: lighting + shadows + normal maps, feature by feature
        "lit": [
            Variant("lighting+shadows+normalmap", LSN),
            Variant("  sun lookup -> 1.0", LSN, edits=SUN_LOOKUP_OFF),
            Variant("  no PCF (one nearest compare)", LSN, settings={"pcf": False}),
            Variant("  3x3 PCF, all nine lookups (no corner early-out, before 2026-12-22)", LSN, edits=PCF_NO_EARLY_OUT),
            Variant("  3x3 PCF, nine lookups, corner early-out (before 2026-12-22)", LSN, edits=PCF_NINE_EARLY_OUT),
            Variant("  normal map lookup off", LSN, edits=NORMAL_MAP_OFF),
            Variant("  albedo lookup off", LSN, edits=ALBEDO_OFF),
            Variant("lighting+normalmap (no shadows)", ("lighting", "normalmap")),
            Variant("lighting", ("lighting",)),
            Variant("base (no technique)", ()),
            Variant("base, MSAA off", (), settings={"msaa": 0}),
            Variant("lighting+shadows+normalmap, MSAA off", LSN, settings={"msaa": 0}),
        ],
        # the sun's lookup piece by piece, and sample_map's explicit gradients (issue 16)
        "sun": [
            Variant("lighting+shadows+normalmap", LSN),
            Variant("  sun lookup -> 1.0", LSN, edits=SUN_LOOKUP_OFF),
            Variant("  sun map point per pixel (no SUN_LIGHT_VARYING)", LSN, edits=SUN_POINT_PER_PIXEL),
            Variant("  no bounds test", LSN, edits=SUN_NO_BOUNDS),
            Variant("  constant bias (no sqrt, divide)", LSN, edits=SUN_CONSTANT_BIAS),
            Variant("  four gathers -> arithmetic", LSN, edits=SUN_NO_GATHERS),
            Variant("  sample_map by textureGrad", LSN, edits=SAMPLE_MAP_GRADIENTS),
            Variant("  normal map lookup off", LSN, edits=NORMAL_MAP_OFF),
            Variant("  albedo lookup off", LSN, edits=ALBEDO_OFF),
            Variant("  MSAA off", LSN, settings={"msaa": 0}),
            Variant("base (no technique)", ()),
        ],
        # issue 16, fifth session: the material maps' filtering, shared LOD work, the frame's clears
        "maps": [
            Variant("lighting+shadows+normalmap, trilinear maps (old)", LSN, settings=TRILINEAR),
            Variant("  bilinear maps (--texture-filter auto on llvmpipe)", LSN),
            Variant("  trilinear, albedo from one level", LSN, settings=TRILINEAR, tweak=one_level("albedo")),
            Variant("  trilinear, normal map from one level", LSN, settings=TRILINEAR, tweak=one_level("normal")),
            Variant("  trilinear, one textureQueryLod, textureLod for both", LSN, settings=TRILINEAR, edits=SHARED_LOD),
            Variant("  trilinear, textureLod(textureQueryLod) per map", LSN, settings=TRILINEAR, edits=QUERIED_LOD),
            Variant("  bilinear, colour clear skipped", LSN, tweak=colour_clear_skipped),
            Variant("  bilinear, normal map lookup off", LSN, edits=NORMAL_MAP_OFF),
            Variant("  bilinear, albedo lookup off", LSN, edits=ALBEDO_OFF),
            Variant("base, trilinear (old)", (), settings=TRILINEAR),
            Variant("  base, bilinear", (), ref=9),
            Variant("  base, bilinear, colour clear skipped", (), tweak=colour_clear_skipped, ref=9),
            Variant("the four, trilinear (old)", FOUR, settings=TRILINEAR),
            Variant("  the four, bilinear", FOUR, ref=12),
            Variant("  bilinear, normal maps as RGBA8 (not RG8)", LSN, tweak=normal_maps_as_rgba8, ref=1),
        ],
        # what the normal map's lookup is made of, and what is left without shadows (bilinear maps)
        "normal": [
            Variant("lighting+shadows+normalmap", LSN),
            Variant("  normal fetch -> constant (TBN arithmetic kept)", LSN, edits=NORMAL_FETCH_CONSTANT),
            Variant("  tangent frame not normalized", LSN, edits=TBN_NOT_NORMALIZED),
            Variant("  normal map lookup off", LSN, edits=NORMAL_MAP_OFF),
            Variant("  sun lookup -> 1.0", LSN, edits=SUN_LOOKUP_OFF),
            Variant("  albedo lookup off", LSN, edits=ALBEDO_OFF),
            Variant("  MSAA off", LSN, settings={"msaa": 0}),
            Variant("base (no technique)", ()),
            Variant("  bitangent as cross(normal, tangent) (its varying unread; sign ignored)", LSN, edits=BITANGENT_BY_CROSS),
            Variant("  normal map off, tangent frame still read (varyings kept)", LSN, edits=NORMAL_MAP_OFF_FRAME_KEPT),
        ],
        # the sun's 3x3 PCF from the packed copy (two fetches) against the four gathers (issue 16)
        "packed": [
            Variant("lighting+shadows+normalmap, four gathers (old)", LSN, edits=SUN_GATHERS_NOT_PACKED),
            Variant("  packed copy, two fetches (new)", LSN),
            Variant("  sun lookup -> 1.0", LSN, edits=SUN_LOOKUP_OFF),
            Variant("the four, four gathers (old)", FOUR, edits=SUN_GATHERS_NOT_PACKED),
            Variant("  the four, packed copy (new)", FOUR, ref=3),
        ],
        # the fifth session's two changes together (issue 16): trilinear maps and four gathers before
        "fifth": [
            Variant("lighting+shadows+normalmap, before (trilinear, four gathers)", LSN, settings=TRILINEAR,
                    edits=SUN_GATHERS_NOT_PACKED),
            Variant("  after (bilinear, packed PCF)", LSN),
            Variant("base, before (trilinear)", (), settings=TRILINEAR),
            Variant("  after (bilinear)", (), ref=2),
            Variant("the four, before", FOUR, settings=TRILINEAR, edits=SUN_GATHERS_NOT_PACKED),
            Variant("  after", FOUR, ref=4),
        ],
        # the sun's 3x3 PCF, one kernel three ways (the first is shadow/lookup.glsl's: four gathers)
        "pcf": [
            Variant("lighting+shadows+normalmap, 9 lookups + corner early-out (old)", LSN, edits=PCF_NINE_EARLY_OUT),
            Variant("  4 gathers, weighted (new)", LSN),
            Variant("  4 linear lookups, weighted", LSN, edits=PCF_FOUR_LINEAR),
            Variant("  9 lookups, no early-out", LSN, edits=PCF_NO_EARLY_OUT),
            Variant("  no PCF (one nearest compare)", LSN, settings={"pcf": False}),
            Variant("the four, 9 lookups + corner early-out (old)", FOUR, edits=PCF_NINE_EARLY_OUT),
            Variant("  the four, 4 gathers (new)", FOUR, ref=5),
            Variant("  the four, 4 linear lookups", FOUR, edits=PCF_FOUR_LINEAR, ref=5),
        ],
        # relief shadows, each against the line without them above it
        "relief": [
            Variant("the four", FOUR),
            Variant("  the four + relief shadows", FOUR, settings={"relief_shadows": "on"}, ref=0),
            Variant("  the four + relief shadows auto (rays only where a shadow can show)", FOUR,
                    settings={"relief_shadows": "auto"}, ref=0),
            Variant("lighting+shadows+normalmap", LSN),
            Variant("  lighting+shadows+normalmap + relief shadows", LSN, settings={"relief_shadows": "on"}, ref=3),
            Variant("the four, no shadow cache", FOUR, settings={"shadow_cache": False}),
            Variant("  the four, no shadow cache + relief shadows", FOUR, settings={"shadow_cache": False, "relief_shadows": "on"}, ref=5),
            Variant("  the four + relief shadows, rays to the slab's top (not the field's)", FOUR, settings={"relief_shadows": "on"},
                    edits={"displacement/parallax.glsl": [("float rise = u_parallax_top - height;", "float rise = 1.0 - height;")]}),
            # a constant count: Mesa folds the loop away and with it every instruction only the
            # loop used (the set-up too); the count 0 at run time keeps them and one masked pass
            Variant("  the four + relief shadows, loop folded away (no ray code left)", FOUR, settings={"relief_shadows": "on"},
                    edits={"displacement/parallax.glsl": [("    if (steps > 1) {\n        int i = 1;", "    if (false) {\n        int i = 1;")]}),
            Variant("  the four + relief shadows, no sample: count 0 at run time, no rule", FOUR, settings={"relief_shadows": "on"},
                    edits={"displacement/parallax.glsl": [(RELIEF_RULE, "        if (u_relief_min_pixels < 1e5) {")]}),
            Variant("  the four + relief shadows, the ray a for (before)", FOUR, settings={"relief_shadows": "on"}, edits=RELIEF_LOOP_FOR),
            Variant("  the four + relief shadows, 2 texels per step", FOUR, settings={"relief_shadows": "on"},
                    edits={"displacement/parallax.glsl": [(RELIEF_STEPS[0], RELIEF_STEPS[1].replace("STEP", "2.0 * u_parallax_texels_per_step"))]}),
        ],
        # the march's share of the default (contour:32 on llvmpipe) and parallax's frame, piece by piece
        "march": [
            Variant("the four (contour:32)", FOUR, settings={"lod": "contour:32"}),
            Variant("  contour:32, no march (the rasterized point)", FOUR, settings={"lod": "contour:32"}, edits=CONTOUR_NO_MARCH),
            Variant("  contour:1000 (no subdivision)", FOUR, settings={"lod": "contour:1000"}),
            Variant("  contour:1000, no march", FOUR, settings={"lod": "contour:1000"}, edits=CONTOUR_NO_MARCH),
            Variant("  contour:32, march 1 step (run time)", FOUR, settings={"lod": "contour:32"}, edits=MARCH_ONE_STEP),
            Variant("  contour:32, slab loop a for (before)", FOUR, settings={"lod": "contour:32"}, edits=SLAB_LOOP_FOR),
            Variant("  contour:32, no slope lookup", FOUR, settings={"lod": "contour:32"}, edits=SLOPE_OFF),
            Variant("  contour:32, map LOD once (textureLod)", FOUR, settings={"lod": "contour:32"}, edits=MAP_LOD_ONCE),
            Variant("  contour:32, 8-bit heights", FOUR, settings={"lod": "contour:32"}, tweak=heights_r8),
            Variant("  contour:32, march lookups nearest", FOUR, settings={"lod": "contour:32"}, tweak=march_nearest),
            Variant("  contour:32, march lookups -> arithmetic", FOUR, settings={"lod": "contour:32"}, edits=MARCH_LOOKUPS_ARITHMETIC),
            Variant("  contour:32, plain parts first, displaced nearest first", FOUR, settings={"lod": "contour:32"}, tweak=plain_first),
            Variant("the four, parallax", FOUR, settings={"lod": "parallax"}, ref=0),
            Variant("  parallax, no march", FOUR, settings={"lod": "parallax"}, edits=PARALLAX_NO_MARCH, ref=12),
            Variant("  parallax, march 1 step (run time)", FOUR, settings={"lod": "parallax"}, edits=MARCH_ONE_STEP, ref=12),
            Variant("  parallax, 8-bit heights", FOUR, settings={"lod": "parallax"}, tweak=heights_r8, ref=12),
            Variant("lighting+shadows+normalmap", LSN, ref=0),
        ],
        "future": [
            Variant("the four", FOUR),
            Variant("+ specular", FOUR + ("specular",)),
            Variant("+ pointlights", FOUR + ("pointlights",)),
            Variant("+ spotlights", FOUR + ("spotlights",)),
            Variant("+ ao", FOUR + ("ao",)),
            Variant("everything", FOUR + ("specular", "pointlights", "spotlights", "ao")),
        ],
        # what specular adds to the four: its map lookup, its per-light lobe
        "specular": [
            Variant("the four", FOUR),
            Variant("+ specular", FOUR + ("specular",)),
            Variant("+ specular, map lookup -> white", FOUR + ("specular",), edits=SPECULAR_MAP_OFF),
            Variant("+ specular, no response (map still read)", FOUR + ("specular",), edits=SPECULAR_RESPONSE_OFF),
        ],
        # the point lights' shadows: the 3x3 kernel gathered on the face's layer (pointlights.glsl),
        # against none (what the lights' own arithmetic costs)
        "points": [
            Variant("the four", FOUR),
            Variant("+ pointlights", FOUR + ("pointlights",)),
            Variant("+ pointlights, no shadow lookups", FOUR + ("pointlights",),
                    edits=POINT_NO_LOOKUPS),
        ],
        # the spot light's PCF: the nine lookups from the one map in use, against both maps
        # looked up and one chosen per tap (the code before SPOT_SHADOW_MAPS) and no lookups
        "spots": [
            Variant("the four", FOUR),
            Variant("+ spotlights, either map (old)", FOUR + ("spotlights",), edits=SPOT_EITHER_MAP),
            Variant("+ spotlights, the one map in use (new)", FOUR + ("spotlights",)),
            Variant("+ spotlights, no shadow lookups", FOUR + ("spotlights",),
                    edits=SPOT_NO_LOOKUPS),
        ],
        "ao": [
            Variant("the four", FOUR),
            Variant("+ ao", FOUR + ("ao",)),
            Variant("+ ao, MSAA off", FOUR + ("ao",), settings={"msaa": 0}),
            Variant("the four, MSAA off", FOUR, settings={"msaa": 0}),
        ],
        "ao-parts": [
            Variant("the four", FOUR),
            Variant("+ ao", FOUR + ("ao",)),
            Variant("+ ao, lit-pass lookup -> 1", FOUR + ("ao",),
                    edits={"ao/lit.glsl": [("float ambient_occlusion(Surface s) {", "float ambient_occlusion(Surface s) { return 1.0;")]}),
            Variant("+ ao, lit-pass lookup: nearest texel", FOUR + ("ao",),
                    edits={"ao/lit.glsl": [("float ambient_occlusion(Surface s) {",
                                            "float ambient_occlusion(Surface s) { return unpacked_ao(texelFetch(u_ao_map, ivec2(gl_FragCoord.xy * u_ao_scale), 0).r);")]}),
            Variant("+ ao, pre-pass without surface hooks", FOUR + ("ao",), edits=PREPASS_PLAIN),
            Variant("+ ao, obscurance and blur -> 1", FOUR + ("ao",),
                    edits={"ao/ssao.frag": [("void main() {", "void main() { out_packed = 1.0; return;")],
                           "ao/blur.frag": [("void main() {", "void main() { out_packed = 1.0; return;")]}),
            Variant("+ ao, pre-pass march 2x coarser", FOUR + ("ao",), tweak=ao_coarse(2)),
            Variant("+ ao, pre-pass march 4x coarser", FOUR + ("ao",), tweak=ao_coarse(4)),
            Variant("+ ao at 1/4 x 1/4", FOUR + ("ao",), tweak=ao_downscale(4)),
            Variant("+ ao at 1/4 x 1/4, pre-pass without surface hooks", FOUR + ("ao",), edits=PREPASS_PLAIN, tweak=ao_downscale(4)),
        ],
        # the local lights culled by where they reach (each piece's program without the others)
        "reach": [
            Variant("the four", FOUR),
            Variant("+ pointlights, every draw every light", FOUR + ("pointlights",), tweak=lights_unculled),
            Variant("+ pointlights, culled by reach", FOUR + ("pointlights",)),
            Variant("+ spotlights, every draw every light", FOUR + ("spotlights",), tweak=lights_unculled),
            Variant("+ spotlights, culled by reach", FOUR + ("spotlights",)),
            Variant("everything, every draw every light", EVERYTHING, tweak=lights_unculled),
            Variant("everything, culled by reach", EVERYTHING),
        ],
        # undisplaced parts' flat regions as fans (scene/coplanar.py), against the mesh's grid
        "coarse": [
            Variant("lighting+shadows+normalmap, grid", LSN, tweak=grid_drawn),
            Variant("lighting+shadows+normalmap, coarse", LSN, ref=0),
            Variant("base, grid", (), tweak=grid_drawn),
            Variant("base, coarse", (), ref=2),
            Variant("+ pointlights+spotlights, grid", LSN + ("pointlights", "spotlights"), tweak=grid_drawn),
            Variant("+ pointlights+spotlights, coarse", LSN + ("pointlights", "spotlights"), ref=4),
        ],
        "lights": [
            Variant("the four", FOUR),
            Variant("+ pointlights", FOUR + ("pointlights",)),
            Variant("+ pointlights, no shadow lookups", FOUR + ("pointlights",),
                    edits=POINT_NO_LOOKUPS),
            Variant("+ spotlights", FOUR + ("spotlights",)),
            Variant("+ spotlights, no shadow lookups", FOUR + ("spotlights",),
                    edits=SPOT_NO_LOOKUPS),
            Variant("+ pointlights, light count at run time", FOUR + ("pointlights",), edits=POINT_COUNT_AT_RUN_TIME),
            Variant("+ spotlights, light count at run time", FOUR + ("spotlights",), edits=SPOT_COUNT_AT_RUN_TIME),
        ],
    }


def write_edits(root: Path, shaders: Path, edits: dict) -> None:
    import shutil

    for relative in edits:  # a technique folder in the override is searched whole: copy it whole
        folder = Path(relative).parent
        if not (root / folder).exists():
            shutil.copytree(shaders / folder, root / folder)
    for relative, replacements in edits.items():
        text = (root / relative).read_text()
        for old, new in replacements:
            assert old in text, f"{relative}: {old!r} not found"
            text = text.replace(old, new)
        target = root / relative
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text)


def make_renderer(glcontext, scene, variant: Variant, size, tmp: Path):
    import tessera
    from tessera.gl.targets import OffscreenTarget
    from tessera.renderer import Renderer, RenderSettings

    shaders = Path(tessera.__file__).parent / "shaders"
    saved = os.environ.get("TESSERA_SHADER_DIR")
    if variant.edits:
        folder = Path(tempfile.mkdtemp(dir=tmp))
        write_edits(folder, shaders, variant.edits)
        os.environ["TESSERA_SHADER_DIR"] = str(folder)
    try:
        settings = RenderSettings.from_values(techniques=frozenset(variant.techniques), **variant.settings)
        renderer = Renderer(glcontext, scene, settings)
    finally:
        if saved is None:
            os.environ.pop("TESSERA_SHADER_DIR", None)
        else:
            os.environ["TESSERA_SHADER_DIR"] = saved
    if variant.tweak is not None:
        variant.tweak(renderer)
    target = OffscreenTarget(glcontext.ctx, size, settings.msaa)
    return renderer, target


CLOCKS = {"wall": time.perf_counter, "cpu": time.process_time}


def frame_ms(glcontext, renderer, target, t: float, clock=time.perf_counter) -> float:
    ctx = glcontext.ctx
    ctx.finish()
    start = clock()
    renderer.render(target.fbo, target.size, t)
    ctx.finish()
    return (clock() - start) * 1000.0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--set", default="lit", choices=sorted(variant_sets()))
    parser.add_argument("--size", default="1280x720")
    parser.add_argument("--views", type=int, default=4, help="orbit positions per round")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="wall",
                        help="wall: the CPU clock around render + glFinish (cpu-finish); cpu: the process' CPU time "
                             "(every llvmpipe thread), which a busy machine disturbs far less")
    parser.add_argument("--only", default=None, help="comma-separated variant indices to run (0 is the reference)")
    parser.add_argument("--scene", default=None, help="scene file (default: the baked default scene)")
    args = parser.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))

    from tessera.assets.bake import default_scene_path
    from tessera.gl.context import create_headless
    from tessera.scene.loader import load_scene

    variants = variant_sets()[args.set]
    if args.only:
        chosen = [int(i) for i in args.only.split(",")]
        variants = [replace(variants[i], ref=chosen.index(variants[i].ref) if variants[i].ref in chosen else 0)
                    for i in chosen]
    glcontext = create_headless()
    scene = load_scene(args.scene or default_scene_path())
    period = scene.camera.period_s
    times = [period * i / args.views for i in range(args.views)]
    print(f"breakdown '{args.set}' on {glcontext.caps.renderer}, {size[0]}x{size[1]}, {args.views} views x "
          f"{args.rounds} rounds, timing " + ("cpu-finish (CPU clock around render + glFinish)" if args.clock == "wall"
                                             else "process CPU time of render + glFinish (all threads)") + ", "
          f"load average {os.getloadavg()[0]:.1f}", flush=True)
    with tempfile.TemporaryDirectory() as tmp:
        made = [make_renderer(glcontext, scene, v, size, Path(tmp)) for v in variants]
        for renderer, target in made:  # JIT and shadow maps before anything is measured
            frame_ms(glcontext, renderer, target, times[0])
        rounds: list[list[float]] = []  # per round, per variant: mean frame ms over the views
        for r in range(args.rounds):
            order = list(range(len(made)))
            order = order[r % len(order):] + order[:r % len(order)]
            this = [0.0] * len(made)
            for i in order:
                renderer, target = made[i]
                this[i] = statistics.mean(frame_ms(glcontext, renderer, target, t, CLOCKS[args.clock]) for t in times)
            rounds.append(this)
            print(f"  round {r + 1}: " + " ".join(f"{v:.1f}" for v in this), flush=True)
        for renderer, target in made:
            target.release()
            renderer.release()
    glcontext.release()
    print(f"{'variant':48s} {'median ms':>10s} {'min..max':>16s} {'x ref (paired median)':>22s}  (ref: the set's first, "
          "or the line above for --set dispatch)")
    for i, variant in enumerate(variants):
        values = [row[i] for row in rounds]
        ratios = [row[i] / row[variant.ref] for row in rounds]
        print(f"{variant.label:48s} {statistics.median(values):10.1f} {min(values):7.1f}..{max(values):<7.1f} "
              f"{statistics.median(ratios):10.3f} ({min(ratios):.3f}..{max(ratios):.3f})")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
