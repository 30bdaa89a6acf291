// Point lights ("like a bulb"): position, colour x intensity, a range where they reach zero.
// Up to MAX_POINT_LIGHTS (tessera.passes.pointlights); the first MAX_SHADOWED_POINTS that cast
// shadows do so with an omnidirectional cube shadow map: six 90-degree perspective depth
// renders, looked up with the light-to-fragment vector (samplerCubeShadow: with PCF on, the
// sun's 3x3 kernel on the face from four compare gathers; off, one nearest compare).
// POINT_SHADOW_MAPS (passes/local_lights.py): how many maps are in use, a constant so that one
// map is read without choosing between two, and none is not read at all.
#include "pointlights/attenuation.glsl"

struct PointLightData {
    vec4 position_range;  // xyz position, w range
    vec4 radiance;        // rgb colour x intensity
    vec4 shadow;          // x shadow slot (-1: none), y near plane, z far plane, w map size
};

layout(std140, binding = POINT_LIGHT_BINDING) uniform PointLightBlock {
    ivec4 u_point_count;  // x: lights in use
    PointLightData u_points[MAX_POINT_LIGHTS];
};

#ifndef POINT_SHADOW_MAPS
#define POINT_SHADOW_MAPS MAX_SHADOWED_POINTS  // not told (a subroutine program's candidate): any
#endif

#ifdef SHADOWS
#include "shadow/local.glsl"
#include "shadow/pcf.glsl"
// One sampler per slot (MAX_SHADOWED_POINTS = 2), each bound to its unit in the shader:
// moderngl 5.13 sets neither sampler arrays nor samplerCubeShadow uniforms (it reads back garbage).
layout(binding = POINT_SHADOW_UNIT0) uniform samplerCubeShadow u_point_shadow_map0;
layout(binding = POINT_SHADOW_UNIT1) uniform samplerCubeShadow u_point_shadow_map1;

// The slot's map. llvmpipe runs both sides of a choice, so with one map in use only it is read
// (the frame of + pointlights 0.79x at 640x360: benchmarks/README.md).
float point_shadow_lookup(int slot, vec4 coord) {
#if POINT_SHADOW_MAPS < 2
    return texture(u_point_shadow_map0, coord);
#else
    return slot == 0 ? texture(u_point_shadow_map0, coord) : texture(u_point_shadow_map1, coord);
#endif
}

vec4 point_shadow_gather(int slot, vec3 direction, float depth) {
#if POINT_SHADOW_MAPS < 2
    return textureGather(u_point_shadow_map0, direction, depth);
#else
    return slot == 0 ? textureGather(u_point_shadow_map0, direction, depth)
                     : textureGather(u_point_shadow_map1, direction, depth);
#endif
}

// The cube face a direction hits, as GL picks it (the major axis), and that face's texture
// axes: a direction major + s_axis * sc + t_axis * tc (sc, tc in [-1, 1]) reads the face at
// ((sc + 1) / 2, (tc + 1) / 2) -- the OpenGL specification's cube-map table, inverted.
void cube_face(vec3 d, out vec3 major, out vec3 s_axis, out vec3 t_axis) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        major = vec3(sign(d.x), 0.0, 0.0);
        s_axis = vec3(0.0, 0.0, -sign(d.x));
        t_axis = vec3(0.0, -1.0, 0.0);
    } else if (a.y >= a.z) {
        major = vec3(0.0, sign(d.y), 0.0);
        s_axis = vec3(1.0, 0.0, 0.0);
        t_axis = vec3(0.0, 0.0, sign(d.y));
    } else {
        major = vec3(0.0, 0.0, sign(d.z));
        s_axis = vec3(sign(d.z), 0.0, 0.0);
        t_axis = vec3(0.0, -1.0, 0.0);
    }
}

// The sun's 3x3 PCF kernel (shadow/pcf.glsl pcf_3x3: a 3-texel box over the compares) on
// the face the direction hits, from four compare gathers at texel corners instead of nine
// filtered cube lookups one texel apart (llvmpipe pays per lookup: benchmarks/README.md). The
// corners stay a quarter texel inside the face so each gather reads that face: at a face's
// edge the block is clamped to it where the nine lookups stepped onto the next face.
float point_pcf_3x3(int slot, vec3 d, float size, float depth) {
    vec3 major, s_axis, t_axis;
    cube_face(d, major, s_axis, t_axis);
    float m = dot(d, major);
    vec2 face = vec2(dot(d, s_axis), dot(d, t_axis)) / m;   // in [-1, 1]
    vec2 t = (face * 0.5 + 0.5) * size - 0.5;               // texel-centre coordinates
    vec2 i = floor(t);
    vec2 f = t - i;
    vec2 low = clamp(i, 0.25, size - 0.25) * (2.0 / size) - 1.0;         // corner between texels i-1, i
    vec2 high = clamp(i + 2.0, 0.25, size - 0.25) * (2.0 / size) - 1.0;  // between i+1, i+2
    vec4 low_low = point_shadow_gather(slot, major + s_axis * low.x + t_axis * low.y, depth);
    vec4 high_low = point_shadow_gather(slot, major + s_axis * high.x + t_axis * low.y, depth);
    vec4 low_high = point_shadow_gather(slot, major + s_axis * low.x + t_axis * high.y, depth);
    vec4 high_high = point_shadow_gather(slot, major + s_axis * high.x + t_axis * high.y, depth);
    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);
}

float point_visibility(int i, int slot, vec3 world_position, vec3 normal, vec3 to_light) {
    world_position += shadow_receiver_lift;  // shadow/params.glsl
    vec4 shadow = u_points[i].shadow;
    vec3 d = world_position - u_points[i].position_range.xyz;
    vec3 a = abs(d);
    float major = max(a.x, max(a.y, a.z));  // the cube face's view depth
    float depth = perspective_depth01(biased_distance(major, normal, to_light), shadow.y, shadow.z);
    if (u_pcf_taps <= 1) {
        return point_shadow_lookup(slot, vec4(d, depth));
    }
    return point_pcf_3x3(slot, d, shadow.w, depth);
}
#endif

// The light hook (tessera/passes/pointlights.py): every point light through add_light.
vec3 pointlights_light(Surface s) {
    vec3 normal = s.normal;
    vec3 world_position = s.position;
    vec3 sum = vec3(0.0);
    for (int i = 0; i < min(u_point_count.x, MAX_POINT_LIGHTS); ++i) {
        vec4 position_range = u_points[i].position_range;
        vec3 offset = position_range.xyz - world_position;
        float dist = length(offset);
        vec3 to_light = offset / max(dist, 1e-6);
        if (dot(normal, to_light) <= 0.0 || dist >= position_range.w) {
            continue;
        }
        vec3 radiance = u_points[i].radiance.rgb * distance_attenuation(dist, position_range.w);
        float visibility = 1.0;  // share of the light that arrives
        float shadow = 1.0;      // the factor on its diffuse light
#if defined(SHADOWS) && POINT_SHADOW_MAPS > 0
        int slot = int(u_points[i].shadow.x);
        if (slot >= 0) {
            visibility = point_visibility(i, slot, world_position, normal, to_light);
        }
        shadow = mix(u_shadow_darkening, 1.0, visibility);
#endif
        add_light(sum, s, to_light, radiance, shadow, visibility);
    }
    return sum;
}
