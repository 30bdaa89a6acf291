#version 430 core
// 2x2 box blur of the raw AO (both at half resolution, so 4x4 full-resolution pixels), the
// size of ssao.frag's rotation pattern so the noise averages out exactly; taps whose depth differs by more than 10% are
// left out so AO does not bleed across silhouettes.
in vec2 screen_uv;
uniform sampler2D u_ao;
uniform sampler2D u_normal_depth;
out vec4 out_ao;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    ivec2 size = textureSize(u_ao, 0);
    float depth = texelFetch(u_normal_depth, pixel * 2, 0).w;
    float sum = 0.0;
    float weight = 0.0;
    for (int y = 0; y < 2; ++y) {
        for (int x = 0; x < 2; ++x) {
            ivec2 q = clamp(pixel + ivec2(x, y), ivec2(0), size - 1);
            float d = texelFetch(u_normal_depth, q * 2, 0).w;
            float w = abs(d - depth) <= 0.1 * max(depth, 1e-4) ? 1.0 : 0.0;
            sum += texelFetch(u_ao, q, 0).r * w;
            weight += w;
        }
    }
    float ao = weight > 0.0 ? sum / weight : 1.0;
    out_ao = vec4(ao, ao, ao, 1.0);
}
