// Spot lights: a point light that shines one way. Radiance falls off with distance like a
// point light's (attenuation.glsl) and across the cone with a smoothstep from the outer angle
// (dark) to the inner angle (full). Up to MAX_SPOT_LIGHTS (tessera.passes.spotlights), the
// first MAX_SHADOWED_SPOTS that cast shadows with a perspective shadow map each.
// SPOT_SHADOW_MAPS (passes/local_lights.py): how many maps are in use, a constant so that one
// map is read without choosing between two, and none is not read at all.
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

float spot_visibility(int i, int slot, vec3 world_position, vec3 normal, vec3 to_light) {
    world_position += shadow_receiver_lift;  // shadow/params.glsl
    vec4 clip = u_spots[i].shadow_matrix * vec4(world_position, 1.0);
    if (clip.w <= 0.0) {
        return 1.0;
    }
    vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
    if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) {
        return 1.0;  // outside the cone's map: the cone is dark there anyway
    }
    vec4 shadow = u_spots[i].shadow;
    float z = dot(world_position - u_spots[i].position_range.xyz, u_spots[i].direction_cos_outer.xyz);
    float depth = perspective_depth01(biased_distance(z, normal, to_light), shadow.y, shadow.z);
    // A 3x3 grid of hardware 2x2 compares one texel apart (PCF on; one lookup off), in a loop
    // bounded at run time: llvmpipe keeps it a loop, which measured cheaper than the sun's four
    // gathers inlined here (+ spotlights 1.435x against 1.542x the four, benchmarks/README.md).
    vec2 texel = vec2(1.0 / shadow.w);
    int r = u_pcf_taps / 2;
    float sum = 0.0;
    for (int y = -r; y <= r; ++y) {
        for (int x = -r; x <= r; ++x) {
            sum += spot_shadow_lookup(slot, vec3(uv + vec2(x, y) * texel, depth));
        }
    }
    return sum / float((2 * r + 1) * (2 * r + 1));
}
#endif

// The light hook (tessera/passes/spotlights.py): every spot light through add_light. Fields are read from
// the block one by one: copying the whole struct (mat4 included) per light and fragment made
// llvmpipe load 128 bytes it mostly does not need.
vec3 spotlights_light(Surface s) {
    vec3 normal = s.normal;
    vec3 world_position = s.position;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < min(u_spot_count.x, MAX_SPOT_LIGHTS); ++i) {
        vec4 position_range = u_spots[i].position_range;
        vec3 offset = position_range.xyz - world_position;
        float dist = length(offset);
        if (dist >= position_range.w) {
            continue;
        }
        vec3 to_light = offset / max(dist, 1e-6);
        vec4 direction_cos_outer = u_spots[i].direction_cos_outer;
        float cos_angle = dot(-to_light, direction_cos_outer.xyz);
        if (cos_angle <= direction_cos_outer.w || dot(normal, to_light) <= 0.0) {
            continue;  // outside the cone (where the smoothstep is 0) or facing away
        }
        vec4 radiance_cos_inner = u_spots[i].radiance_cos_inner;
        // inner = outer is a hard edge (smoothstep is undefined for equal edges)
        float cone = radiance_cos_inner.w > direction_cos_outer.w
                   ? smoothstep(direction_cos_outer.w, radiance_cos_inner.w, cos_angle) : 1.0;
        vec3 radiance = radiance_cos_inner.rgb * (cone * distance_attenuation(dist, position_range.w));
        float visibility = 1.0;  // share of the light that arrives
        float shadow = 1.0;      // the factor on its diffuse light
#if defined(SHADOWS) && SPOT_SHADOW_MAPS > 0
        int slot = int(u_spots[i].shadow.x);
        if (slot >= 0) {
            visibility = spot_visibility(i, slot, world_position, normal, to_light);
        }
        shadow = mix(u_shadow_darkening, 1.0, visibility);
#endif
        add_light(sum, s, to_light, radiance, shadow, visibility);
    }
    return sum;
}
