// Point lights ("like a bulb"): position, colour x intensity, a range where they reach zero.
// Up to MAX_POINT_LIGHTS (tessera.passes.pointlights); the first MAX_SHADOWED_POINTS that cast
// shadows do so with an omnidirectional cube shadow map: six 90-degree perspective depth
// renders, looked up with the light-to-fragment vector (samplerCubeShadow, hardware 2x2 PCF
// from linear filtering, plus a 3x3 grid of lookups across the face with PCF on).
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

#ifdef SHADOWS
#include "shadow/local.glsl"
// One sampler per slot (MAX_SHADOWED_POINTS = 2), each bound to its unit in the shader:
// moderngl 5.13 sets neither sampler arrays nor samplerCubeShadow uniforms (it reads back garbage).
layout(binding = POINT_SHADOW_UNIT0) uniform samplerCubeShadow u_point_shadow_map0;
layout(binding = POINT_SHADOW_UNIT1) uniform samplerCubeShadow u_point_shadow_map1;

float point_shadow_lookup(int slot, vec4 coord) {
    return slot == 0 ? texture(u_point_shadow_map0, coord) : texture(u_point_shadow_map1, coord);
}

float point_visibility(int i, int slot, vec3 world_position, vec3 normal, vec3 to_light) {
    world_position += shadow_receiver_lift;  // shadow/params.glsl
    vec4 shadow = u_points[i].shadow;
    vec3 d = world_position - u_points[i].position_range.xyz;
    vec3 a = abs(d);
    float major = max(a.x, max(a.y, a.z));  // the cube face's view depth
    float depth = perspective_depth01(biased_distance(major, normal, to_light), shadow.y, shadow.z);
    int r = u_pcf_taps / 2;
    if (r == 0) {
        return point_shadow_lookup(slot, vec4(d, depth));
    }
    // Two axes across the face the vector hits; one step = one texel at that face.
    vec3 axis_u = a.x >= a.y && a.x >= a.z ? vec3(0, 1, 0) : vec3(1, 0, 0);
    vec3 axis_v = a.z >= a.x && a.z >= a.y ? vec3(0, 1, 0) : vec3(0, 0, 1);
    float step_size = 2.0 * major / shadow.w;
    float sum = 0.0;
    for (int y = -r; y <= r; ++y) {
        for (int x = -r; x <= r; ++x) {
            vec3 v = d + (axis_u * float(x) + axis_v * float(y)) * step_size;
            sum += point_shadow_lookup(slot, vec4(v, depth));
        }
    }
    return sum / float((2 * r + 1) * (2 * r + 1));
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
#ifdef SHADOWS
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
