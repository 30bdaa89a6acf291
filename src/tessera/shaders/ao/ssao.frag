#version 430 core
// Screen-space ambient obscurance from the pre-pass' linear view depth and normals
// (ao/depth.frag), at the AO resolution. Per pixel: its view-space point P and normal n, then
// AO_TAPS points Q of the depth image on a disk around the pixel whose radius is u_radius
// projected at P's depth. Each counts as much as it rises above P's tangent plane, as the sine
// of its elevation seen from P:
//     occlusion = (3 / taps) * sum max(dot(Q - P, n) / |Q - P| - bias, 0) * falloff,
// the falloff taking occluders smoothly to nothing at u_radius (3: about a third of a pixel's
// taps can lie on an occluder at all; it matches the first AO's darkness in the default scene's
// creases, benchmarks/README.md). A plane occludes itself exactly zero, however grazing (Q - P
// lies in it); a depth step far beyond the radius -- a column in front of a distant wall --
// adds nothing, and every tap reads one texel's own depth, never a blend across a silhouette.
// Each pixel of a 4x4 block turns and shifts the spiral of taps its own way (an interleaved
// pattern: 16 x AO_TAPS directions per block), and blur.frag's 4x4 depth-aware average turns
// that noise into a smooth result. Written packed with the depth (ao/packing.glsl), so the
// blur reads both in one lookup.
#include "ao/packing.glsl"
uniform sampler2D u_view_depth;  // R32F, linear view depth, u_sky_depth where nothing was drawn
uniform sampler2D u_view_normal; // RGBA8, view-space normal * 0.5 + 0.5
uniform float u_sky_depth;       // tessera.passes.ao.SKY_DEPTH
uniform vec2 u_view_scale;       // (1 / projection[0][0], 1 / projection[1][1]): NDC -> view at depth 1
uniform vec2 u_texel_to_ndc;     // 2 / the AO size
uniform float u_pixels_per_unit; // AO pixels one world unit spans at depth 1
uniform float u_radius;          // world units
uniform float u_intensity;       // 0 none, 1 as estimated
out float out_packed;

const float TWO_PI = 6.28318530718;
// Unit directions of the taps: a golden-angle spiral, tap i at i x 137.5 degrees (AO_TAPS <= 16).
const vec2 SPIRAL[16] = vec2[16](
    vec2(1.0000, 0.0000), vec2(-0.7374, 0.6755), vec2(0.0874, -0.9962), vec2(0.6084, 0.7936),
    vec2(-0.9847, -0.1742), vec2(0.8438, -0.5367), vec2(-0.2596, 0.9657), vec2(-0.4609, -0.8874),
    vec2(0.9393, 0.3430), vec2(-0.9243, 0.3816), vec2(0.4238, -0.9057), vec2(0.2993, 0.9542),
    vec2(-0.8652, -0.5014), vec2(0.9767, -0.2147), vec2(-0.5751, 0.8181), vec2(-0.1285, -0.9917));

// A 4x4 ordered-dither (Bayer) index, 0..15: neighbouring pixels get far-apart values.
int bayer2(ivec2 p) {
    return ((p.x ^ p.y) & 1) * 2 + (p.y & 1);
}
int bayer4(ivec2 p) {
    return 4 * bayer2(p & 1) + bayer2((p >> 1) & 1);
}

ivec2 g_size;

vec3 view_point(ivec2 texel, float depth) {
    vec2 ndc = (vec2(texel) + 0.5) * u_texel_to_ndc - 1.0;
    return vec3(ndc * u_view_scale * depth, -depth);
}

void main() {
    g_size = textureSize(u_view_depth, 0);
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    float depth = texelFetch(u_view_depth, pixel, 0).r;
    if (depth >= u_sky_depth * 0.5) {
        out_packed = pack_ao_depth(1.0, depth);  // the sky: nothing to occlude
        return;
    }
    vec3 p = view_point(pixel, depth);
    vec3 n = normalize(texelFetch(u_view_normal, pixel, 0).xyz * 2.0 - 1.0);
    float radius_pixels = u_radius * u_pixels_per_unit / depth;
    // This pixel's turn of the tap spiral (one rotation for all taps: two trigonometric calls
    // per pixel, not two per tap) and its shift along it.
    float pattern = float(bayer4(pixel)) / 16.0;
    float turn = pattern * TWO_PI;
    mat2 rotation = mat2(cos(turn), sin(turn), -sin(turn), cos(turn));
    const float bias = 0.05;  // ~3 degrees: a facet or a parallax step is not an occluder
    float inverse_radius2 = 1.0 / (u_radius * u_radius);
    float occlusion = 0.0;
    for (int i = 0; i < AO_TAPS; ++i) {
        float along = (float(i) + pattern + 0.5 / 16.0) / float(AO_TAPS);  // 0..1, never 0
        // Off the image the tap is clamped to its edge: another point of the image, seen right.
        ivec2 tap = clamp(pixel + ivec2(floor(rotation * SPIRAL[i] * (along * radius_pixels) + 0.5)), ivec2(0), g_size - 1);
        vec3 v = view_point(tap, texelFetch(u_view_depth, tap, 0).r) - p;
        float v2 = dot(v, v);  // 0 for a tap on the pixel itself: it adds max(-bias, 0) = 0
        float falloff = max(1.0 - v2 * inverse_radius2, 0.0);
        occlusion += max(dot(v, n) * inversesqrt(max(v2, 1e-12)) - bias, 0.0) * falloff;
    }
    out_packed = pack_ao_depth(1.0 - u_intensity * (3.0 / float(AO_TAPS)) * occlusion, depth);
}
