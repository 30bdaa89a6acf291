// Percentage-closer filtering shared by the sun and the point lights.
// The 3x3 PCF kernel: the mean of a 3x3 grid of hardware 2x2 compares one texel apart, i.e.
// each of the 4x4 texels around the point weighted (1-fx, 1, 1, fx) x (1-fy, 1, 1, fy) / 9,
// (fx, fy) the point's position between texel centres -- a 3-texel box over the compare
// results: a straight edge's penumbra is a linear ramp 3 texels wide. Computed exactly from
// four gathers (each compares a 2x2 block, no filtering) rather than nine filtered lookups:
// llvmpipe pays per lookup, and a branch that skips some still costs about half of them
// (benchmarks/README.md: the lit pass 0.84x at 1280x720, the image unchanged). The sun's
// lookup (shadow/lookup.glsl) reads its map with it.
// The kernel's sum from the four gathered 2x2 blocks (low/high: texels i-1, i / i+1, i+2 on
// each axis, gather component order x (0,1), y (1,1), z (1,0), w (0,0)) and the point's
// position f between texel centres. pcf_3x3_layer (the point lights' cube faces) weighs alike.
float pcf_3x3_weighted(vec4 low_low, vec4 high_low, vec4 low_high, vec4 high_high, vec2 f) {
    // Per-axis weights of each block's (first, second) texel.
    vec2 lx = vec2(1.0 - f.x, 1.0), hx = vec2(1.0, f.x);
    vec2 ly = vec2(1.0 - f.y, 1.0), hy = vec2(1.0, f.y);
    float sum = dot(low_low, vec4(lx.x * ly.y, lx.y * ly.y, lx.y * ly.x, lx.x * ly.x))
              + dot(high_low, vec4(hx.x * ly.y, hx.y * ly.y, hx.y * ly.x, hx.x * ly.x))
              + dot(low_high, vec4(lx.x * hy.y, lx.y * hy.y, lx.y * hy.x, lx.x * hy.x))
              + dot(high_high, vec4(hx.x * hy.y, hx.y * hy.y, hx.y * hy.x, hx.x * hy.x));
    return sum / 9.0;
}

float pcf_3x3(sampler2DShadow map, vec2 uv, float depth) {
    vec2 size = vec2(textureSize(map, 0));
    vec2 t = uv * size - 0.5;   // texel-centre coordinates
    vec2 i = floor(t);
    vec2 f = t - i;              // the 4x4 block is texels i-1 .. i+2 on each axis
    // Gather at a texel corner reads the 2x2 block around it: at i the texels i-1, i; at i+2
    // the texels i+1, i+2. Component order: x (0,1), y (1,1), z (1,0), w (0,0).
    vec4 low_low = textureGather(map, (i + vec2(0.0, 0.0)) / size, depth);
    vec4 high_low = textureGather(map, (i + vec2(2.0, 0.0)) / size, depth);
    vec4 low_high = textureGather(map, (i + vec2(0.0, 2.0)) / size, depth);
    vec4 high_high = textureGather(map, (i + vec2(2.0, 2.0)) / size, depth);
    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);
}

#ifdef SUN_PACKED_PCF
// The same kernel from the sun's packed copy (shadow/pack.frag): texel i holds rows i-1, i of
// columns i-1 .. i+2, so two texelFetch give the 4x4 block, reordered into the gathers' blocks
// for pcf_3x3_weighted. Depths are 16-bit there (rounded up); the compare is `depth <= stored`
// as the sampler2DShadow's "<=". Near the map's edge (within 1.5 texels) the clamped fetch reads
// other texels than the gathers do; the fit leaves no casters there.
uniform usampler2D u_shadow_packed;

vec4 lit_low(uvec2 texels, float depth) {  // rows (r, r+1) of two columns: gather order x (0,1), y (1,1), z (1,0), w (0,0)
    return step(vec4(depth), vec4(texels.y & 0xffffu, texels.y >> 16, texels.x >> 16, texels.x & 0xffffu));
}

float pcf_3x3_packed(vec2 uv, float depth) {
    vec2 size = vec2(textureSize(u_shadow_packed, 0));
    vec2 t = uv * size - 0.5;
    vec2 i = floor(t);
    vec2 f = t - i;
    ivec2 last = ivec2(size) - 1;
    uvec4 low = texelFetch(u_shadow_packed, clamp(ivec2(i), ivec2(0), last), 0);                  // rows i-1, i
    uvec4 high = texelFetch(u_shadow_packed, clamp(ivec2(i) + ivec2(0, 2), ivec2(0), last), 0);  // rows i+1, i+2
    float reference = clamp(depth, 0.0, 1.0) * 65535.0;  // as a fixed-point map's compare clamps it
    return pcf_3x3_weighted(lit_low(low.xz, reference), lit_low(low.yw, reference),
                            lit_low(high.xz, reference), lit_low(high.yw, reference), f);
}
#endif

// The same kernel on one layer of a 2D-array map (the point lights' cube faces), as a loop over
// the four gathers in pcf_3x3's order with pcf_3x3_weighted's weights (the same sum, bit for
// bit). llvmpipe runs a loop until no lane of a SIMD group is left in it, and a loop inside code
// that no lane of the group takes runs its body once, masked: there this costs one gather
// instead of four. A do-while: a for loop pays one more masked pass after its
// last iteration (benchmarks/README.md, "loops on llvmpipe").
float pcf_3x3_layer(sampler2DArrayShadow map, vec2 uv, float layer, float depth) {
    vec2 size = vec2(textureSize(map, 0).xy);
    vec2 t = uv * size - 0.5;
    vec2 i = floor(t);
    vec2 f = t - i;
    vec2 lx = vec2(1.0 - f.x, 1.0), hx = vec2(1.0, f.x);  // pcf_3x3_weighted's per-axis weights
    vec2 ly = vec2(1.0 - f.y, 1.0), hy = vec2(1.0, f.y);
    float sum = 0.0;
    int k = 0;  // gathers low_low, high_low, low_high, high_high
    do {
        bool high_x = (k & 1) != 0, high_y = (k & 2) != 0;
        vec2 wx = high_x ? hx : lx, wy = high_y ? hy : ly;
        vec4 block = textureGather(map, vec3((i + vec2(high_x ? 2.0 : 0.0, high_y ? 2.0 : 0.0)) / size, layer), depth);
        sum += dot(block, vec4(wx.x * wy.y, wx.y * wy.y, wx.y * wy.x, wx.x * wy.x));
    } while (++k < 4);
    return sum / 9.0;
}
