// The AO targets after the obscurance pass hold two values in one float texel: the linear view
// depth, with the low 8 bits of its mantissa replaced by the 8-bit occlusion. Depth keeps 15
// bits of relative precision (1/32768: far below what the depth-aware weights distinguish), and
// one texelFetch or textureGather reads both -- the lit pass reads them with one gather.
float pack_ao_depth(float ao, float depth) {
    uint bits = (floatBitsToUint(depth) & 0xFFFFFF00u) | uint(clamp(ao, 0.0, 1.0) * 255.0 + 0.5);
    return uintBitsToFloat(bits);
}

float unpacked_depth(float pair) {
    return uintBitsToFloat(floatBitsToUint(pair) & 0xFFFFFF00u);
}

float unpacked_ao(float pair) {
    return float(floatBitsToUint(pair) & 0xFFu) * (1.0 / 255.0);
}

vec4 unpacked_depth(vec4 pair) {
    return uintBitsToFloat(floatBitsToUint(pair) & uvec4(0xFFFFFF00u));
}

vec4 unpacked_ao(vec4 pair) {
    return vec4(floatBitsToUint(pair) & uvec4(0xFFu)) * (1.0 / 255.0);
}
