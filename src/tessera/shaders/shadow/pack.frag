#version 430 core
// The sun's map repacked for its 3x3 PCF on software renderers (passes/shadow.py PackedSunMap,
// shadow/pcf.glsl pcf_3x3_packed): texel (x, y) holds the 16-bit depths of the 4x2 texels
// x-1 .. x+2, y-1 .. y (clamped to the map, as CLAMP_TO_EDGE reads them), two a component, so
// the kernel's 4x4 block is two texelFetch instead of four gathers -- llvmpipe pays per texture
// operation, not per texel (benchmarks/README.md). Each depth is rounded up: a quantized depth
// is never nearer the light than the stored one, so quantizing never adds shadow.
uniform sampler2D u_depth;  // the sun's map, compare mode off while this pass reads it

out uvec4 out_packed;

uvec4 quantized(vec4 depths) {
    return uvec4(ceil(clamp(depths, 0.0, 1.0) * 65535.0));
}

void main() {
    // A gather at texel corner (x, y) reads texels (x-1, x) x (y-1, y), clamped to the edge by the
    // map's wrap: x (x-1, y), y (x, y), z (x, y-1), w (x-1, y-1). Two gathers give the 4x2 block
    // (8 reads a texel cost llvmpipe ~4x as long: it pays per operation).
    vec2 size = vec2(textureSize(u_depth, 0));
    vec2 corner = floor(gl_FragCoord.xy);
    uvec4 low = quantized(textureGather(u_depth, corner / size));                     // columns x-1, x
    uvec4 high = quantized(textureGather(u_depth, (corner + vec2(2.0, 0.0)) / size));  // columns x+1, x+2
    out_packed = uvec4(low.w | (low.z << 16), high.w | (high.z << 16),   // row y-1
                       low.x | (low.y << 16), high.x | (high.y << 16));  // row y
}
