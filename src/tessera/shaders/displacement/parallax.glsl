// Displacement per pixel (parallax occlusion mapping): the mesh is drawn as a shell raised into
// its height slab, to the height map's mean (mesh.vert under PARALLAX), and each fragment walks
// its view ray down through the slab, from the slab's top, until it meets the height field.
// The hit gives the uv and world position the rest of the pass shades with, so what the
// surface looks like -- mortar grooves, their occlusion, their normals -- comes from the height
// map without a single extra triangle. Silhouettes stay those of the shell.
#include "image_uv.glsl"
#include "displacement/height_normals.glsl"

// The height map again, through a sampler that picks the nearest mip instead of blending two:
// a search needs no blend, and llvmpipe filters one level faster (benchmarks/README.md).
uniform sampler2D u_parallax_height;
uniform sampler2D u_parallax_slope;  // (dh/du, dh/dv), mipmapped: tessera.passes.parallax
uniform float u_parallax_shell;  // the shell's height above the slab's bottom, 0..1 (gpu_scene.parallax_shell_uniforms)
uniform float u_parallax_top;    // the field's highest point in the slab, 0..1 (the same)
uniform float u_parallax_texels_per_step;  // ray-march step, in height texels at the pixel's mip
uniform int u_parallax_max_steps;
uniform float u_parallax_pixels_per_unit;  // the camera's pixels per world unit at distance 1
uniform float u_height_texels_per_unit;    // the object's height-map texel density

// World-space derivatives of the surface by its (tiled) UVs, from the pixel quad's
// differences: exact on planar triangles, and no vertex data needed.
void screen_uv_frame(vec3 position, vec2 uv, out vec3 dpdu, out vec3 dpdv) {
    vec3 dpx = dFdx(position), dpy = dFdy(position);
    vec2 dux = dFdx(uv), duy = dFdy(uv);
    float det = dux.x * duy.y - duy.x * dux.y;
    if (abs(det) < 1e-20) {
        dpdu = vec3(0.0);
        dpdv = vec3(0.0);
        return;
    }
    dpdu = (dpx * duy.y - dpy * dux.y) / det;
    dpdv = (dpy * dux.x - dpx * duy.x) / det;
}

// World space to the surface's own (du, dv, dh) coordinates, dh in slab heights: the inverse of
// the frame (dpdu, dpdv, normal x |displacement|), or 0 where that frame is degenerate. Worked
// out once per pixel (displacement/lit.glsl) for the march and the relief shadows' ray.
mat3 slab_from_world(vec3 dpdu, vec3 dpdv, vec3 normal) {
    mat3 frame = mat3(dpdu, dpdv, normal * abs(u_displacement));
    return abs(determinant(frame)) < 1e-20 ? mat3(0.0) : inverse(frame);
}

// The height map's mip for this point: the texels one pixel spans at its distance, as the
// tessellated path picks them (tess_lod.glsl), so both methods read the same detail.
float parallax_mip(vec3 position, vec3 eye) {
    return log2(max(u_height_texels_per_unit * distance(position, eye) / max(u_parallax_pixels_per_unit, 1e-6), 1.0));
}

// The surface's height above the slab's bottom, 0..1: the map's value, or with a negative
// displacement (the surface pushed in) one minus it, height 1 being the lowest point then.
float parallax_height(vec2 uv, float mip) {
    float h = textureLod(u_parallax_height, image_uv(uv), mip).r;
    return u_displacement < 0.0 ? 1.0 - h : h;
}

// March the view ray from `eye` through `position` (the rasterized point, at `height` in the
// slab: the shell's, or under CONTOUR wherever its patch displaced it) from where it is at
// height 1 down to height 0: the march begins before the rasterized point when the surface can
// rise above it. `to_slab`: slab_from_world of the base surface's UV frame. On return `position`
// and `uv` are the hit, `height` its height (0..1), `mip` the height map's level the march read,
// `lookups` how many height samples it took (what the tesslevel view shows).
void parallax_march(vec3 eye, mat3 to_slab, inout vec3 position, inout vec2 uv, inout float height,
                    out float mip, out float lookups) {
    mip = parallax_mip(position, eye);
    lookups = 1.0;
    vec3 ray = normalize(position - eye);
    vec3 local = to_slab * ray;  // the view ray in the surface's own coordinates (0: degenerate)
    if (local.z > -1e-4) {
        height = parallax_height(uv, mip);  // grazing, or seen from behind: the shell's own point
        return;
    }
    float to_floor = 1.0 / -local.z;       // ray length from height 1 to height 0
    vec2 uv_span = local.xy * to_floor;    // UV travelled meanwhile
    float shell = 1.0 - height;  // the march's parameter (0 at height 1) at the rasterized point
    vec2 uv_top = uv - uv_span * shell;
    vec3 position_top = position - ray * (to_floor * shell);
    float texels = length(uv_span * vec2(textureSize(u_parallax_height, 0))) * exp2(-mip);
    int steps = clamp(int(ceil(texels / u_parallax_texels_per_step)), 1, u_parallax_max_steps);
    float dt = 1.0 / float(steps);
    // gap = ray height - surface height: positive above the surface.
    float previous_gap = 1.0 - parallax_height(uv_top, mip);
    float t = 0.0;
    if (previous_gap > 0.0) {
        t = 1.0;
        for (int i = 1; i <= steps; ++i) {
            float ti = float(i) * dt;
            float gap = (1.0 - ti) - parallax_height(uv_top + uv_span * ti, mip);
            lookups += 1.0;
            if (gap <= 0.0) {
                // the surface lies between the last two samples: intersect the two segments
                t = ti - dt * gap / (gap - previous_gap);
                break;
            }
            previous_gap = gap;
        }
    }
    uv = uv_top + uv_span * t;
    position = position_top + ray * (to_floor * t);
    height = 1.0 - t;
}

#if defined(SILHOUETTE) || defined(CONTOUR)
uniform mat4 u_view_proj;
uniform vec4 u_uv_domain;  // the part's open UV borders (umin, vmin, umax, vmax; +-1e30 where the surface goes on)
uniform float u_uv_domain_tolerance;  // how near a point lies to a border to be on it

// The depth buffer's value at a world position, as the rasterizer would have written it.
float window_depth(vec3 world) {
    vec4 clip = u_view_proj * vec4(world, 1.0);
    return 0.5 * ((gl_DepthRange.far - gl_DepthRange.near) * (clip.z / clip.w) + gl_DepthRange.near + gl_DepthRange.far);
}

// The march of `silhouette` (and of contour's hull patches, `clip`): the rasterized point lies on
// the hull (the slab's top, displacement.tese), where the view ray from `eye` enters the slab,
// or -- seen from inside the slab, the hull's back -- leaves it, or on a wall at an open border.
// The part of the ray inside the slab (up to `slab_top`) and the part's UV domain is found in
// the surface's (u, v, h) coordinates, wherever the ray crosses in or out (the hull, a border's
// side, the eye itself), and marched from its near end at the pixel's mip like parallax_march.
// False where it meets no field: the ray passes over the surface (a silhouette) or out through
// an open border; true with `position`, `uv`, `height` at the hit, `mip` and `lookups` as
// parallax_march sets them. Without `clip` (contour's other patches) it is parallax_march: the
// slab from height 1 down, no domain, and a ray seen from behind keeps the rasterized point.
bool slab_march(vec3 eye, mat3 to_slab, bool clip, inout vec3 position, inout vec2 uv,
                inout float height, out float mip, out float lookups) {
    // A wall inside the part (a walled patch's edge that is no border: a box face's diagonal)
    // adds nothing the hull's top does not cover, and across its thin triangles the pixel
    // quad's UV derivatives are meaningless: only the walls at open borders are kept.
    vec2 to_border = min(abs(uv - u_uv_domain.xy), abs(uv - u_uv_domain.zw));
#ifdef SILHOUETTE
    bool inner_wall = height < u_parallax_top - 1e-3 && min(to_border.x, to_border.y) > u_uv_domain_tolerance;
#else
    bool inner_wall = false;  // contour's hulls: each wall may face a lower neighbour (displacement.tesc)
#endif
    vec3 ray = position - eye;  // the eye at s = -1, the rasterized point at s = 0
    mip = parallax_mip(position, eye);
    lookups = 1.0;
    vec3 local = to_slab == mat3(0.0) ? vec3(0.0, 0.0, 1.0) : to_slab * ray;  // a degenerate frame: straight down
    local = mix(vec3(1e-12), local, greaterThan(abs(local), vec3(1e-12)));  // no axis exactly parallel
    if (!clip && local.z > -1e-4) {
        height = parallax_height(uv, mip);  // grazing, or seen from behind: the shell's own point
        return true;
    }
    vec3 start = vec3(uv, height);
    vec4 domain = clip ? u_uv_domain : vec4(-1e30, -1e30, 1e30, 1e30);
    vec3 low = vec3(domain.xy, 0.0), high = vec3(domain.zw, clip ? max(u_parallax_top, height) : 1.0);
    vec3 to_low = (low - start) / local, to_high = (high - start) / local;
    vec3 enter = min(to_low, to_high), leave = max(to_low, to_high);
    float s_in = max(max(enter.x, enter.y), max(enter.z, -1.0));
    float s_out = min(min(leave.x, leave.y), leave.z);
    vec3 a = start + local * s_in, span = local * (s_out - s_in);
    float texels = length(span.xy * vec2(textureSize(u_parallax_height, 0))) * exp2(-mip);
    int steps = clamp(int(ceil(texels / u_parallax_texels_per_step)), 1, u_parallax_max_steps);
    float dt = 1.0 / float(steps);
    // gap = ray height - surface height: positive above the surface.
    float previous_gap = a.z - parallax_height(a.xy, mip);
    float t = previous_gap <= 0.0 ? 0.0 : 2.0;  // 2: no hit (yet)
    // A do-while that each lane leaves at its hit (break) or after its last step: on llvmpipe a
    // `for` tests its count at the top, so a group whose lanes all hit (the loop's condition
    // false for all) or all ran out made one more pass, a masked height lookup, before it saw
    // that (benchmarks/README.md, "loops on llvmpipe"); this loop stops where the last lane does.
    if (t > 1.0) {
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
    if (t > 1.0 && local.z < 0.0 && leave.z <= min(leave.x, leave.y)) {
        t = 1.0;  // the ray reached the slab's bottom, where the field is (rounding put it a hair above)
    }
    if (inner_wall || s_out <= s_in || t > 1.0) {
        return false;
    }
    vec3 hit = a + span * t;
    uv = hit.xy;
    height = hit.z;
    position = position + ray * (s_in + (s_out - s_in) * t);
    return true;
}
#endif

// The displaced surface's frame at the hit, from the slope map (tessera.passes.parallax): the
// height map's derivatives filtered at the march's mip, in one lookup.
void parallax_normal_frame(vec2 uv, float mip, vec3 dpdu, vec3 dpdv, inout vec3 normal, out vec3 tangent, out vec3 bitangent) {
    vec2 slope = textureLod(u_parallax_slope, image_uv(uv), mip).rg;
    height_slope_frame(slope.x, slope.y, dpdu, dpdv, normal, tangent, bitangent);
}

const float RELIEF_TOLERANCE = 0.02;  // of the slab's height: see parallax_sun_visibility

// Relief shadows' rule (tessera.passes.parallax relief_climbs; the constants are its): per
// mip level RELIEF_SLOPES values, one per slope of the sun's ray (2^(j/2 - 5) slab heights per
// texel), the most the field rises above such a ray in any direction (a per-direction texture,
// two texelFetch a pixel, measured no cheaper on llvmpipe: benchmarks/README.md).
const int RELIEF_LEVELS = 16;
const int RELIEF_SLOPES = 10;
uniform float u_relief_climbs[RELIEF_LEVELS * RELIEF_SLOPES];
uniform float u_relief_min_pixels;  // shorter shadows are not looked for (passes/shadow.py)

// The most the field rises above a sun ray leaving it anywhere at `slope` slab heights per
// texel of `level`: the table's value at or below `slope` (flatter rays climb over more); below
// the table's flattest, no bound (the slab).
float relief_climb(float slope, int level) {
    float column = floor(2.0 * (log2(slope) + 5.0));
    return column < 0.0 ? 1.0 : u_relief_climbs[level * RELIEF_SLOPES + min(int(column), RELIEF_SLOPES - 1)];
}

// The longest shadow on screen, in pixels, that the point the sun's ray leaves could lie in:
// the ray runs `uv_span` (UV) up to the field's top, `rise` (slab heights) above the point. A
// shadow is where the field stands above the ray by more than RELIEF_TOLERANCE; wherever the
// field climbs at most `climb` above any ray of this slope (relief_climb), a
// level receiver's shadow is at most (climb - tolerance) / slope texels long: nothing where the
// sun rises faster than the field anywhere (waves under a high sun), a step's full
// height / tan(elevation). Into pixels through the rasterized surface's UV per screen pixel
// (`uv_dx`, `uv_dy`), which foreshortens it as the camera sees it.
float relief_shadow_pixels(vec2 uv_span, float rise, float mip, vec2 uv_dx, vec2 uv_dy) {
    int level = clamp(int(mip), 0, RELIEF_LEVELS - 1);
    vec2 texels = uv_span * vec2(textureSize(u_parallax_height, 0)) * vec2(exp2(-float(level)), -exp2(-float(level)));
    float run = length(texels);  // texels of that level up to the field's top (rows run down: image_uv.glsl)
    float slope = rise / max(run, 1e-6);
    float over = relief_climb(slope, level) - RELIEF_TOLERANCE;
    float det = uv_dx.x * uv_dy.y - uv_dy.x * uv_dx.y;
    if (over <= 0.0) {
        return 0.0;
    }
    if (abs(det) < 1e-20) {
        return 1e9;  // no footprint to measure by (edge-on): look
    }
    vec2 along = uv_span * (over / slope / max(run, 1e-6));  // UV
    vec2 pixels = vec2(along.x * uv_dy.y - uv_dy.x * along.y, uv_dx.x * along.y - along.x * uv_dx.y) / det;
    return length(pixels);
}

// Relief shadows (the shadows technique's, shadow/lit.glsl; passes/shadow.py relief_defines):
// whether the height field itself lets the sun through to the march's hit (1) or not (0). The
// parallax shells cast the large-scale shadows into the sun's map, and every lookup is lifted
// onto them (shadow/params.glsl), so the map never sees the relief: a brick's lip never shadows
// the mortar beside it. Here a second, short ray leaves the hit towards the sun (`to_sun`: unit,
// world space) through the same height map at the same mip and step as the march, in the
// surface's (u, v, h) coordinates, up to the field's highest point (nothing of this surface lies
// above it: u_parallax_top), and is blocked where a sample lies under the field by more than
// RELIEF_TOLERANCE of the slab. Hard: the sun is a point here; its real half-degree penumbra is
// well under a pixel over a relief's few centimetres (a soft variant measured 0.3-1.0 dB worse:
// benchmarks/README.md). `lookups` counts its height samples (the tesslevel view).
//
// The ray takes no sample where it cannot find a shadow the image would show: `needed` false (the map already blocks the sun, a back face), the
// sun below the surface's plane, the hit at the field's top, and where every shadow this point
// could lie in is shorter than u_relief_min_pixels on screen (relief_shadow_pixels; with
// RELIEF_AUTO, --relief-shadows auto). A block of pixels none of which takes a sample leaves
// the loop after one pass; llvmpipe still makes that pass, masked, and never skips an `if`'s
// body, so there the rule costs more than the samples it saves (benchmarks/README.md).
float parallax_sun_visibility(bool needed, vec2 uv, float height, float mip, mat3 to_slab,
                              vec3 to_sun, vec2 uv_dx, vec2 uv_dy, inout float lookups) {
    vec3 local = to_slab * to_sun;  // the march's frame (displacement/lit.glsl), not inverted again
    int steps = 0;
    float rise = u_parallax_top - height;  // in the slab's units
    vec2 uv_span = vec2(0.0);  // UV travelled from the hit up to the field's top
    if (needed && local.z > 1e-4 && rise > 0.0) {
        uv_span = local.xy * (rise / local.z);
        float texels = length(uv_span * vec2(textureSize(u_parallax_height, 0))) * exp2(-mip);
        steps = clamp(int(ceil(texels / u_parallax_texels_per_step)), 1, u_parallax_max_steps);
#ifdef RELIEF_AUTO
        if (relief_shadow_pixels(uv_span, rise, mip, uv_dx, uv_dy) < u_relief_min_pixels) {
            steps = 0;
        }
#endif
    }
    float dt = 1.0 / float(max(steps, 1));
    float visible = 1.0;
    // Samples 1 .. steps - 1 (the last is at the field's top: never under it), as a do-while:
    // a lit point's ray runs to its count, and a `for` would make one more pass there, masked
    // (benchmarks/README.md, "loops on llvmpipe"). A group no lane of which samples still makes
    // one pass.
    if (steps > 1) {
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
    return visible;
}
