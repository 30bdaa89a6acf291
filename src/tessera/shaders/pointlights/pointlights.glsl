// Point lights ("like a bulb"): position, colour x intensity, a range where they reach zero.
// Up to MAX_POINT_LIGHTS (tessera.passes.pointlights); the first MAX_SHADOWED_POINTS that cast
// shadows do so with an omnidirectional shadow map: six 90-degree perspective depth renders,
// the faces of a cube stored as layers of one 2D-array texture and looked up on the face the
// light-to-fragment vector hits (with PCF on, the sun's 3x3 kernel from four compare gathers;
// off, one nearest compare). Compiled in where known (passes/local_lights.py): POINT_LIGHTS,
// the lights in use; POINT_SHADOW_MAPS, how many maps are in use (none is not read at all);
// POINT_SHADOW_PCF, whether PCF is on (else both lookups run, llvmpipe taking both sides).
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
#ifdef POINT_LIGHTS
#define POINT_LIGHT_COUNT POINT_LIGHTS
#else
#define POINT_LIGHT_COUNT min(u_point_count.x, MAX_POINT_LIGHTS)
#endif
// Per draw, where the count is compiled in (passes/light_reach.py): bit i of POINT_LIGHT_REACH
// says light i may reach the draw's geometry, of POINT_SHADOW_REACH that it also has a shadow
// map. The others' code is not in the program (llvmpipe runs whatever is, masked or not), and
// without the bits every light is (the loops below unroll on the constant count, so the test
// of a constant i folds away).
#ifndef POINT_LIGHT_REACH
#define POINT_LIGHT_REACH ((1 << MAX_POINT_LIGHTS) - 1)
#endif
#ifndef POINT_SHADOW_REACH
#define POINT_SHADOW_REACH ((1 << MAX_POINT_LIGHTS) - 1)
#endif
#ifdef POINT_LIGHTS
#define POINT_IN_REACH(i) (((POINT_LIGHT_REACH >> (i)) & 1) != 0)
#else
#define POINT_IN_REACH(i) true
#endif

// Light i's fields. llvmpipe reads a uniform block at a run-time index lane by lane, a gather
// per component (+ pointlights 1.19x the four against 1.08x at constant indices, lookups off,
// benchmarks/README.md); with the count compiled in, each light is read at its constant index
// and i picks one by selects.
PointLightData point_light(int i) {
#ifdef POINT_LIGHTS
    PointLightData light = u_points[0];
    for (int k = 1; k < POINT_LIGHTS; ++k) {  // a constant count: unrolled, k constant
        if (POINT_IN_REACH(k) && i == k) {
            light = u_points[k];
        }
    }
    return light;
#else
    return u_points[i];
#endif
}

#ifdef SHADOWS
#include "shadow/local.glsl"
#include "shadow/pcf.glsl"
// Every shadowed light's six faces, layer slot * 6 + face (passes/pointlights.py PointShadowMaps):
// one sampler, so no lookup chooses between maps (llvmpipe runs both sides of a choice).
layout(binding = POINT_SHADOW_UNIT) uniform sampler2DArrayShadow u_point_shadow_maps;

// The cube face a direction hits, as GL picks it (the major axis; its index in GL's face order
// +X, -X, +Y, -Y, +Z, -Z), and that face's texture axes: the direction reads the face at
// s = (dot(d, s_axis) / m + 1) / 2, t likewise, m = dot(d, major) -- the OpenGL specification's
// cube-map table, so the faces rendered for a cube (face_views) read as a cube map would.
int cube_face(vec3 d, out vec3 major, out vec3 s_axis, out vec3 t_axis) {
    vec3 a = abs(d);
    if (a.x >= a.y && a.x >= a.z) {
        major = vec3(sign(d.x), 0.0, 0.0);
        s_axis = vec3(0.0, 0.0, -sign(d.x));
        t_axis = vec3(0.0, -1.0, 0.0);
        return d.x > 0.0 ? 0 : 1;
    }
    if (a.y >= a.z) {
        major = vec3(0.0, sign(d.y), 0.0);
        s_axis = vec3(1.0, 0.0, 0.0);
        t_axis = vec3(0.0, 0.0, sign(d.y));
        return d.y > 0.0 ? 2 : 3;
    }
    major = vec3(0.0, 0.0, sign(d.z));
    s_axis = vec3(sign(d.z), 0.0, 0.0);
    t_axis = vec3(0.0, -1.0, 0.0);
    return d.z > 0.0 ? 4 : 5;
}

float point_visibility(PointLightData light, int slot, vec3 world_position, vec3 normal, vec3 to_light) {
    world_position += shadow_receiver_lift;  // shadow/params.glsl
    vec4 shadow = light.shadow;
    vec3 d = world_position - light.position_range.xyz;
    vec3 major, s_axis, t_axis;
    float layer = float(slot * 6 + cube_face(d, major, s_axis, t_axis));
    float m = dot(d, major);  // the cube face's view depth
    vec2 st = vec2(dot(d, s_axis), dot(d, t_axis)) / m * 0.5 + 0.5;
    float depth = perspective_depth01(biased_distance(m, normal, to_light), shadow.y, shadow.z);
#if !defined(POINT_SHADOW_PCF) || POINT_SHADOW_PCF == 0
    if (u_pcf_taps <= 1) {
        return texture(u_point_shadow_maps, vec4(st, layer, depth));
    }
#endif
#if !defined(POINT_SHADOW_PCF) || POINT_SHADOW_PCF == 1
    // The sun's 3x3 kernel on the face; at its edges the block is clamped to the face.
    return pcf_3x3_layer(u_point_shadow_maps, st, layer, depth);
#endif
}
#endif

// The light hook (tessera/passes/pointlights.py): every point light that reaches the point through
// add_light. llvmpipe runs a loop until no lane of a SIMD group is left in it but skips no code
// under an `if` or after a `continue`, so the lights are looped over twice: first a cheap pass
// marks the ones in range and facing the point (a bit each), then the whole light -- falloff,
// shadow lookup, add_light -- runs once per marked light, lowest first (the order the sum had):
// where one light reaches, one pass; where none does in a whole SIMD group, one masked pass.
// Both are do-while loops: a for loop pays one more masked pass through its body after the
// last iteration (benchmarks/README.md, "loops on llvmpipe").
vec3 pointlights_light(Surface s) {
#if POINT_LIGHT_REACH == 0
    return vec3(0.0);  // no light reaches this draw's geometry
#else
    vec3 normal = s.normal;
    vec3 world_position = s.position;
    int count = POINT_LIGHT_COUNT;
    uint reaching = 0u;  // bit i: light i is in range and the point faces it
    int i = 0;
    if (count > 0) {
        do {  // with the count compiled in: unrolled
            vec4 position_range = point_light(i).position_range;
            vec3 offset = position_range.xyz - world_position;
            float dist = length(offset);
            vec3 to_light = offset / max(dist, 1e-6);
            if (POINT_IN_REACH(i) && dot(normal, to_light) > 0.0 && dist < position_range.w) {
                reaching |= 1u << uint(i);
            }
        } while (++i < count);
    }
    vec3 sum = vec3(0.0);
    if (reaching != 0u) {
        do {
            PointLightData light = point_light(max(findLSB(reaching), 0));  // 0: a lane only masked here
            reaching &= reaching - 1u;
            vec3 offset = light.position_range.xyz - world_position;
            float dist = length(offset);
            vec3 to_light = offset / max(dist, 1e-6);
            vec3 radiance = light.radiance.rgb * distance_attenuation(dist, light.position_range.w);
            float visibility = 1.0;  // share of the light that arrives
            float shadow = 1.0;      // the factor on its diffuse light
#if defined(SHADOWS) && POINT_SHADOW_MAPS > 0 && POINT_SHADOW_REACH != 0
            int slot = int(light.shadow.x);
            if (slot >= 0) {
                visibility = point_visibility(light, slot, world_position, normal, to_light);
            }
            shadow = mix(u_shadow_darkening, 1.0, visibility);
#endif
            add_light(sum, s, to_light, radiance, shadow, visibility);
        } while (reaching != 0u);
    }
    return sum;
#endif
}
