// Debug encodings shared by the debug views.

// The seed's normal encoding (section 2.5): each component mapped from [-1, 1] to [0, 1].
vec3 encode_normal(vec3 n) {
    return n * 0.5 + 0.5;
}

// A count (tessellation work) as a heat map, log2 scale: blue (1) -> cyan -> green -> orange -> red (max).
vec3 heat(float level, float max_level) {
    float x = clamp(log2(max(level, 1.0)) / log2(max(max_level, 2.0)), 0.0, 1.0);
    return clamp(vec3(2.0 * x - 0.5, 1.5 - abs(2.0 * x - 1.0) * 1.5, 1.5 - 2.0 * x), 0.0, 1.0);
}
