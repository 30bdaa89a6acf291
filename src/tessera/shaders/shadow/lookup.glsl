// Shadow test for the sun: the fragment's light-space depth against the shadow map.
// With PCF on, a 3x3-texel box over the compare results (pcf_3x3); off, one nearest compare
// (passes/shadow.py sets the filter). A constant bias, scaled up at grazing angles, fights
// acne; polygon offset in the depth pass does the rest.
uniform sampler2DShadow u_shadow_map;
uniform mat4 u_light_matrix;
#include "shadow/params.glsl"
uniform vec3 u_shadow_light_dir;   // the way the light travels

// The 3x3 PCF kernel: the mean of a 3x3 grid of hardware 2x2 compares one texel apart, i.e.
// each of the 4x4 texels around the point weighted (1-fx, 1, 1, fx) x (1-fy, 1, 1, fy) / 9,
// (fx, fy) the point's position between texel centres -- a 3-texel box over the compare
// results: a straight edge's penumbra is a linear ramp 3 texels wide. Computed exactly from
// four gathers (each compares a 2x2 block, no filtering) rather than nine filtered lookups:
// llvmpipe pays per lookup, and a branch that skips some still costs about half of them
// (benchmarks/README.md: the lit pass 0.84x at 1280x720, the image unchanged).
float pcf_3x3(vec2 uv, float depth) {
    vec2 size = vec2(textureSize(u_shadow_map, 0));
    vec2 t = uv * size - 0.5;   // texel-centre coordinates
    vec2 i = floor(t);
    vec2 f = t - i;              // the 4x4 block is texels i-1 .. i+2 on each axis
    // Gather at a texel corner reads the 2x2 block around it: at i the texels i-1, i; at i+2
    // the texels i+1, i+2. Component order: x (0,1), y (1,1), z (1,0), w (0,0).
    vec4 low_low = textureGather(u_shadow_map, (i + vec2(0.0, 0.0)) / size, depth);
    vec4 high_low = textureGather(u_shadow_map, (i + vec2(2.0, 0.0)) / size, depth);
    vec4 low_high = textureGather(u_shadow_map, (i + vec2(0.0, 2.0)) / size, depth);
    vec4 high_high = textureGather(u_shadow_map, (i + vec2(2.0, 2.0)) / size, depth);
    // Per-axis weights of each block's (first, second) texel.
    vec2 lx = vec2(1.0 - f.x, 1.0), hx = vec2(1.0, f.x);
    vec2 ly = vec2(1.0 - f.y, 1.0), hy = vec2(1.0, f.y);
    float sum = dot(low_low, vec4(lx.x * ly.y, lx.y * ly.y, lx.y * ly.x, lx.x * ly.x))
              + dot(high_low, vec4(hx.x * ly.y, hx.y * ly.y, hx.y * ly.x, hx.x * ly.x))
              + dot(low_high, vec4(lx.x * hy.y, lx.y * hy.y, lx.y * hy.x, lx.x * hy.x))
              + dot(high_high, vec4(hx.x * hy.y, hx.y * hy.y, hx.y * hy.x, hx.x * hy.x));
    return sum / 9.0;
}

float shadow_visibility(vec3 world_position, vec3 normal) {
    vec4 light = u_light_matrix * vec4(world_position + shadow_receiver_lift, 1.0);
    vec3 p = light.xyz / light.w * 0.5 + 0.5;
    if (any(lessThan(p, vec3(0.0))) || any(greaterThan(p, vec3(1.0)))) {
        return 1.0;  // outside the map: nothing there casts
    }
    float cos_theta = clamp(dot(normal, -u_shadow_light_dir), 0.05, 1.0);
    float bias = u_shadow_bias * clamp(sqrt(1.0 - cos_theta * cos_theta) / cos_theta, 1.0, 4.0);
    float depth = p.z - bias;
    if (u_pcf_taps <= 1) {
        return texture(u_shadow_map, vec3(p.xy, depth));
    }
    return pcf_3x3(p.xy, depth);
}

// The factor on diffuse light: 1 where lit, u_shadow_darkening in full shadow.
float shadow_factor(vec3 world_position, vec3 normal) {
    return mix(u_shadow_darkening, 1.0, shadow_visibility(world_position, normal));
}
