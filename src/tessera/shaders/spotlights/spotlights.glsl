// Spot lights: a point light that shines one way. Radiance falls off with distance like a
// point light's (attenuation.glsl) and across the cone with a smoothstep from the outer angle
// (dark) to the inner angle (full). Up to MAX_SPOT_LIGHTS (tessera.passes.spotlights), the
// first MAX_SHADOWED_SPOTS that cast shadows with a perspective shadow map each. Compiled in
// where known (passes/local_lights.py): SPOT_LIGHTS, the lights in use (their fields read at
// constant indices, see spot_light); SPOT_SHADOW_MAPS, how many maps are in use, so that one map
// is read without choosing between two, and none is not read at all.
#include "pointlights/attenuation.glsl"

struct SpotLightData {
    vec4 position_range;       // xyz position, w range (radiance reaches 0 there)
    vec4 direction_cos_outer;  // xyz unit direction the light shines, w cos(outer angle)
    vec4 radiance_cos_inner;   // rgb colour x intensity, w cos(inner angle)
    vec4 shadow;               // x shadow slot (-1: none), y near plane, z far plane, w map size
    mat4 shadow_matrix;        // world -> the slot's clip space
};

layout(std140, binding = SPOT_LIGHT_BINDING) uniform SpotLightBlock {
    ivec4 u_spot_count;  // x: lights in use
    SpotLightData u_spots[MAX_SPOT_LIGHTS];
};

#ifndef SPOT_SHADOW_MAPS
#define SPOT_SHADOW_MAPS MAX_SHADOWED_SPOTS  // not told (a subroutine program's candidate): any
#endif
#ifdef SPOT_LIGHTS
#define SPOT_LIGHT_COUNT SPOT_LIGHTS
#else
#define SPOT_LIGHT_COUNT min(u_spot_count.x, MAX_SPOT_LIGHTS)
#endif
// Per draw, where the count is compiled in: the lights that may reach its geometry and those of
// them with a shadow map, a bit each (as pointlights.glsl's POINT_LIGHT_REACH); without the bits
// every light is in.
#ifndef SPOT_LIGHT_REACH
#define SPOT_LIGHT_REACH ((1 << MAX_SPOT_LIGHTS) - 1)
#endif
#ifndef SPOT_SHADOW_REACH
#define SPOT_SHADOW_REACH ((1 << MAX_SPOT_LIGHTS) - 1)
#endif
#ifdef SPOT_LIGHTS
#define SPOT_IN_REACH(i) (((SPOT_LIGHT_REACH >> (i)) & 1) != 0)
#else
#define SPOT_IN_REACH(i) true
#endif

// Light i's fields, as pointlights.glsl's point_light reads them: at constant indices where the
// count is compiled in (llvmpipe reads a block at a run-time index lane by lane).
SpotLightData spot_light(int i) {
#ifdef SPOT_LIGHTS
    SpotLightData light = u_spots[0];
    for (int k = 1; k < SPOT_LIGHTS; ++k) {  // a constant count: unrolled, k constant
        if (SPOT_IN_REACH(k) && i == k) {
            light = u_spots[k];
        }
    }
    return light;
#else
    return u_spots[i];
#endif
}

#ifdef SHADOWS
#include "shadow/local.glsl"
// One sampler per slot (MAX_SHADOWED_SPOTS = 2), each bound to its unit in the shader, as the
// point lights' are (moderngl 5.13 sets sampler arrays wrongly).
layout(binding = SPOT_SHADOW_UNIT0) uniform sampler2DShadow u_spot_shadow_map0;
layout(binding = SPOT_SHADOW_UNIT1) uniform sampler2DShadow u_spot_shadow_map1;

float spot_shadow_lookup(int slot, vec3 coord) {
#if SPOT_SHADOW_MAPS < 2
    return texture(u_spot_shadow_map0, coord);
#else
    return slot == 0 ? texture(u_spot_shadow_map0, coord) : texture(u_spot_shadow_map1, coord);
#endif
}

// `looked_up`: the light reaches the point and has a map. Its 3x3 grid of hardware 2x2 compares
// one texel apart (PCF on; one lookup off) is one do-while loop of `taps` lookups, 0 where not
// looked up or the point is outside the map: llvmpipe runs a loop until no lane of a SIMD group
// is left in it, so a group the light misses pays one masked lookup instead of nine. A do-while,
// not a for: a for loop runs its body once more, masked, after the last iteration (the exit
// test is at its top), 16 lookups for 9 (benchmarks/README.md, "loops on llvmpipe"). The lookups
// and their order are the grid's (rows from -r, columns from -r): the sum is bit-identical to
// the nested loops it replaced.
float spot_visibility(SpotLightData light, int slot, vec3 world_position, vec3 normal, vec3 to_light, bool looked_up) {
    world_position += shadow_receiver_lift;  // shadow/params.glsl
    vec4 clip = light.shadow_matrix * vec4(world_position, 1.0);
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    // outside the cone's map the cone is dark anyway (visibility 1)
    bool in_map = clip.w > 0.0 && all(greaterThanEqual(uv, vec2(0.0))) && all(lessThanEqual(uv, vec2(1.0)));
    vec4 shadow = light.shadow;
    float z = dot(world_position - light.position_range.xyz, light.direction_cos_outer.xyz);
    float depth = perspective_depth01(biased_distance(z, normal, to_light), shadow.y, shadow.z);
    vec2 texel = vec2(1.0 / shadow.w);
    int r = u_pcf_taps / 2;
    int side = 2 * r + 1;
    int taps = looked_up && in_map ? side * side : 0;
    float sum = 0.0;
    int x = -r, y = -r, k = 0;
    if (taps > 0) {
        do {
            sum += spot_shadow_lookup(slot, vec3(uv + vec2(x, y) * texel, depth));
            if (++x > r) {
                x = -r;
                ++y;
            }
        } while (++k < taps);
    }
    return taps > 0 ? sum / float(side * side) : 1.0;  // no lookup: no shadow map, or nothing it covers
}
#endif

// The light hook (tessera/passes/spotlights.py): every spot light through add_light, in one
// do-while loop (a for loop pays one more masked pass through the whole body, shadow lookups
// included, after its last light). No `continue` where a light misses the point: llvmpipe runs
// the rest of the body masked anyway, and the shadow loop is told instead (`reaches`). A pass
// marking the reaching lights first, as pointlights_light has, measured no cheaper for the one
// light of the default scene, and dearer with the count read at run time (benchmarks/README.md).
vec3 spotlights_light(Surface s) {
#if SPOT_LIGHT_REACH == 0
    return vec3(0.0);  // no light reaches this draw's geometry
#else
    vec3 normal = s.normal;
    vec3 world_position = s.position;
    vec3 sum = vec3(0.0);
    int count = SPOT_LIGHT_COUNT;
    int i = 0;
    if (count > 0) {
        do {  // with the count compiled in: unrolled, every field read at a constant index
            if (SPOT_IN_REACH(i)) {  // a constant i: a light out of reach is not in the program
                SpotLightData light = spot_light(i);
                vec3 offset = light.position_range.xyz - world_position;
                float dist = length(offset);
                vec3 to_light = offset / max(dist, 1e-6);
                float cos_angle = dot(-to_light, light.direction_cos_outer.xyz);
                float cos_outer = light.direction_cos_outer.w, cos_inner = light.radiance_cos_inner.w;
                // in range, inside the outer cone (where the smoothstep is not 0), facing the light
                bool reaches = dist < light.position_range.w && cos_angle > cos_outer && dot(normal, to_light) > 0.0;
                // inner = outer is a hard edge (smoothstep is undefined for equal edges)
                float cone = cos_inner > cos_outer ? smoothstep(cos_outer, cos_inner, cos_angle) : 1.0;
                vec3 radiance = light.radiance_cos_inner.rgb * (cone * distance_attenuation(dist, light.position_range.w));
                float visibility = 1.0;  // share of the light that arrives
                float shadow = 1.0;      // the factor on its diffuse light
#if defined(SHADOWS) && SPOT_SHADOW_MAPS > 0 && SPOT_SHADOW_REACH != 0
                int slot = int(light.shadow.x);
                visibility = spot_visibility(light, slot, world_position, normal, to_light, reaches && slot >= 0);
                shadow = mix(u_shadow_darkening, 1.0, visibility);
#endif
                if (reaches) {
                    add_light(sum, s, to_light, radiance, shadow, visibility);
                }
            }
        } while (++i < count);
    }
    return sum;
#endif
}
