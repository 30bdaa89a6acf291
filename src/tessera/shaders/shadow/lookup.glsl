// Shadow test for the sun: the fragment's light-space depth against the shadow map.
// With PCF on (SUN_PCF, passes/shadow.py: a define, not u_pcf_taps -- llvmpipe runs both sides of
// an `if`, so the other choice's lookup cost every pixel ~8 % of lighting+shadows+normalmap), a
// 3x3-texel box over the compare results (pcf_3x3: four gathers; on software renderers with a
// cached map SUN_PACKED_PCF reads the same kernel from a packed copy, pcf_3x3_packed: two
// fetches); off, one nearest compare (passes/shadow.py sets the filter). A constant bias, scaled up at grazing angles, fights
// acne; polygon offset in the depth pass does the rest.
uniform sampler2DShadow u_shadow_map;
uniform mat4 u_light_matrix;
#include "shadow/params.glsl"
#include "shadow/pcf.glsl"
uniform vec3 u_shadow_light_dir;   // the way the light travels

// The point in the map's space (0..1 on each axis). With SUN_LIGHT_VARYING (passes/shadow.py:
// every lit program of the frame starts at lighting/mesh.vert) the vertex stage transformed it,
// unless a parallax march moved the point; the receiver lift is a direction, moved by the
// matrix' linear part alone (the projection is orthographic). Per pixel, the transform cost
// llvmpipe about 10 % of lighting+shadows+normalmap at 1280x720 (benchmarks/README.md).
vec3 sun_map_point(vec3 world_position) {
#if defined(SUN_LIGHT_VARYING) && !defined(PARALLAX)
    vec3 p = frag.sun_light;
#ifdef SHADOW_RECEIVER_LIFT
    p += mat3(u_light_matrix) * shadow_receiver_lift * 0.5;
#endif
    return p;
#else
    vec4 light = u_light_matrix * vec4(world_position + shadow_receiver_lift, 1.0);
    return light.xyz / light.w * 0.5 + 0.5;
#endif
}

float shadow_visibility(vec3 world_position, vec3 normal) {
    vec3 p = sun_map_point(world_position);
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) {
        return 1.0;  // outside the map: nothing there casts
    }
    float cos_theta = clamp(dot(normal, -u_shadow_light_dir), 0.05, 1.0);
    float bias = u_shadow_bias * clamp(sqrt(1.0 - cos_theta * cos_theta) / cos_theta, 1.0, 4.0);
    float depth = p.z - bias;
#if defined(SUN_PCF) && defined(SUN_PACKED_PCF)
    return pcf_3x3_packed(p.xy, depth);  // the same kernel, two fetches (software renderers)
#elif defined(SUN_PCF)
    return pcf_3x3(u_shadow_map, p.xy, depth);
#else
    return texture(u_shadow_map, vec3(p.xy, depth));  // one nearest compare (the filter is NEAREST)
#endif
}

// The factor on diffuse light: 1 where lit, u_shadow_darkening in full shadow.
float shadow_factor(vec3 world_position, vec3 normal) {
    return mix(u_shadow_darkening, 1.0, shadow_visibility(world_position, normal));
}
