#version 430 core
// The raw obscurance's 4x4 depth-aware average (at the AO resolution): any 4x4 window holds each
// of ssao.frag's 16 interleaved patterns once, so their noise averages out exactly; a texel
// whose depth differs from the centre's by more than 10 % is another surface and is left out,
// so occlusion does not bleed across silhouettes. Four gathers read the 16 pair texels
// (ao/packing.glsl); the result is written pair the same way for the lit pass.
#include "ao/packing.glsl"

uniform sampler2D u_raw;  // R32F: obscurance pair with depth
out float out_packed;

void main() {
    vec2 size = vec2(textureSize(u_raw, 0));
    vec2 pixel = floor(gl_FragCoord.xy);
    float depth = unpacked_depth(texelFetch(u_raw, ivec2(pixel), 0).r);
    float tolerance = 0.1 * depth;
    float sum = 0.0;
    float weight = 0.0;
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x) {
            // texels pixel - 2 .. pixel + 1 in each direction, a 2x2 quad per gather
            vec2 corner = (pixel + vec2(-1.0 + 2.0 * float(x), -1.0 + 2.0 * float(y))) / size;
            vec4 pair = textureGather(u_raw, corner, 0);
            vec4 w = vec4(lessThanEqual(abs(unpacked_depth(pair) - depth), vec4(tolerance)));
            sum += dot(unpacked_ao(pair), w);
            weight += dot(w, vec4(1.0));
        }
    }
    out_packed = pack_ao_depth(weight > 0.0 ? sum / weight : 1.0, depth);
}
