#version 430 core
// Screen-space ambient occlusion from the lit pass' normal/depth target: AO_SAMPLES points in
// the hemisphere around each pixel's view-space normal, within u_radius; a point counts as
// occluded when the surface the camera sees there is nearer than the point itself. A per-pixel
// rotation of the kernel, repeating every 2x2 pixels, trades banding for noise that the blur
// pass (blur.frag, 2x2) removes. It runs at half resolution (tessera.passes.ao). A range check fades occluders far outside the radius, so
// a foreground edge does not darken the background behind it.
in vec2 screen_uv;
uniform sampler2D u_normal_depth;  // xyz view-space normal, w linear view depth (u_sky_depth = sky)
uniform float u_sky_depth;         // tessera.passes.ao.SKY_DEPTH
uniform mat4 u_projection;         // the camera's
uniform float u_radius;            // world units
uniform float u_intensity;         // occlusion multiplier: 0 none, 1 as sampled
out vec4 out_ao;

const float GOLDEN_ANGLE = 2.39996323;

vec3 view_position(vec2 uv, float depth) {
    vec2 ndc = uv * 2.0 - 1.0;
    return vec3(ndc.x * depth / u_projection[0][0], ndc.y * depth / u_projection[1][1], -depth);
}

// Sample i of AO_SAMPLES in a unit hemisphere around +z: a spiral over the hemisphere, never
// flatter than ~10 degrees above the surface, and denser near the centre (scale^2 ramp).
vec3 kernel(int i) {
    float t = (float(i) + 0.5) / float(AO_SAMPLES);
    float z = mix(0.18, 1.0, fract(t * 7.0 + 0.13));
    float r = sqrt(max(1.0 - z * z, 0.0));
    float a = float(i) * GOLDEN_ANGLE;
    float scale = mix(0.1, 1.0, t * t);
    return vec3(cos(a) * r, sin(a) * r, z) * scale;
}

void main() {
    // The pixel's own normal and depth exactly (texelFetch): a filtered lookup a hair off the
    // texel centre would blend in a neighbour, and next to the sky's far depth that is metres.
    // This pass runs at half resolution: a pixel stands for the 2x2 block it starts.
    vec4 nd = texelFetch(u_normal_depth, ivec2(gl_FragCoord.xy) * 2, 0);
    // Sky, or a multisampled silhouette pixel whose resolved depth blends in the sky's (at least
    // 1/32 of u_sky_depth with up to 32 samples): nothing to occlude, and no surface to place.
    if (nd.w >= u_sky_depth / 64.0) {
        out_ao = vec4(1.0);
        return;
    }
    vec2 uv_full = (vec2(ivec2(gl_FragCoord.xy) * 2) + 0.5) / vec2(textureSize(u_normal_depth, 0));
    vec3 p = view_position(uv_full, nd.w);
    vec3 n = normalize(nd.xyz);
    ivec2 cell = ivec2(gl_FragCoord.xy) & 1;  // 2x2 rotations: the blur's footprint
    float angle = float(cell.x * 2 + cell.y) * (6.28318530718 / 4.0);
    vec3 spin = vec3(cos(angle), sin(angle), 0.0);
    vec3 t = spin - n * dot(spin, n);
    t = length(t) < 1e-3 ? normalize(cross(n, vec3(0.0, 1.0, 0.0)) + vec3(1e-4, 0.0, 0.0)) : normalize(t);
    vec3 b = cross(n, t);
    float bias = 0.02 * u_radius;
    float occlusion = 0.0;
    for (int i = 0; i < AO_SAMPLES; ++i) {
        vec3 k = kernel(i);
        vec3 s = p + (t * k.x + b * k.y + n * k.z) * u_radius;
        vec4 clip = u_projection * vec4(s, 1.0);
        vec2 uv = clip.xy / clip.w * 0.5 + 0.5;
        if (any(lessThan(uv, vec2(0.0))) || any(greaterThan(uv, vec2(1.0)))) {
            continue;
        }
        float scene_depth = texture(u_normal_depth, uv).w;  // the sky's is far: never occludes
        float in_range = smoothstep(0.0, 1.0, u_radius / max(abs(nd.w - scene_depth), 1e-4));
        occlusion += (scene_depth < -s.z - bias ? 1.0 : 0.0) * in_range;
    }
    float ao = clamp(1.0 - u_intensity * occlusion / float(AO_SAMPLES), 0.0, 1.0);
    out_ao = vec4(ao, ao, ao, 1.0);
}
