// Shadow test for the sun: the fragment's light-space depth against the shadow map.
// Hardware PCF: a sampler2DShadow with linear filtering compares 4 texels and blends; with
// u_pcf_taps > 1 a small grid of such lookups softens the edge further. A constant bias,
// scaled up at grazing angles, fights acne; polygon offset in the depth pass does the rest.
uniform sampler2DShadow u_shadow_map;
uniform mat4 u_light_matrix;
#include "shadow/params.glsl"
uniform vec3 u_shadow_light_dir;   // the way the light travels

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
    vec2 texel = 1.0 / vec2(textureSize(u_shadow_map, 0));
    if (u_pcf_taps == 3) {
        // The 3x3 grid's four corner lookups (2x2 compares each) read all 16 texels the grid
        // reads. Where they agree -- everywhere but the penumbra -- the grid's answer is theirs,
        // and its other five lookups are skipped.
        float corners = texture(u_shadow_map, vec3(p.xy + vec2(-1.0, -1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(1.0, -1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(-1.0, 1.0) * texel, depth))
                      + texture(u_shadow_map, vec3(p.xy + vec2(1.0, 1.0) * texel, depth));
        if (corners == 0.0 || corners == 4.0) {
            return 0.25 * corners;
        }
    }
    float sum = 0.0;
    int r = u_pcf_taps / 2;
    for (int y = -r; y <= r; ++y) {
        for (int x = -r; x <= r; ++x) {
            sum += texture(u_shadow_map, vec3(p.xy + vec2(x, y) * texel, depth));
        }
    }
    return sum / float(u_pcf_taps * u_pcf_taps);
}

// The factor on diffuse light: 1 where lit, u_shadow_darkening in full shadow.
float shadow_factor(vec3 world_position, vec3 normal) {
    return mix(u_shadow_darkening, 1.0, shadow_visibility(world_position, normal));
}
