// Ambient occlusion's hooks in the lit pass (tessera/passes/ao.py): the occlusion computed
// before it, at the AO resolution, scales the ambient term (only: "the inside of a cave gets
// less ambient light"; direct light is left alone). Each fragment reads the 2x2 AO texels
// around it (one gather: occlusion and depth are packed together, ao/packing.glsl) and weights
// them bilinearly and by how close their depth is to its own, so a silhouette takes the
// occlusion of its own surface, never the one behind it.
#include "ao/packing.glsl"

uniform sampler2D u_ao_map;  // R32F: blurred obscurance packed with the pre-pass' linear view depth
uniform vec2 u_ao_scale;     // AO size / lit-pass size

float ambient_occlusion(Surface s) {
    vec2 texel = gl_FragCoord.xy * u_ao_scale - 0.5;  // in AO texels, 0 at the first centre
    vec2 base = floor(texel);
    vec2 f = texel - base;
    // textureGather order: (0,1) (1,1) (1,0) (0,0)
    vec4 pair = textureGather(u_ao_map, (base + 1.0) / vec2(textureSize(u_ao_map, 0)), 0);
    vec4 bilinear = vec4((1.0 - f.x) * f.y, f.x * f.y, f.x * (1.0 - f.y), (1.0 - f.x) * (1.0 - f.y));
    // weight = bilinear / (relative depth difference + 0.1 %), the depth factored out; the
    // rasterized depth, as the pre-pass drew it (a parallax hit lies below its shell)
    float depth = -(u_view * vec4(frag.position, 1.0)).z;  // lit.frag's frag and u_view
    vec4 w = bilinear / (abs(unpacked_depth(pair) - depth) + 1e-3 * depth) + 1e-6;
    return dot(unpacked_ao(pair), w) / dot(w, vec4(1.0));
}

// The output hook: AO scales the ambient term.
void ao_output(Surface s, inout vec3 direct, inout vec3 ambient) {
    ambient *= ambient_occlusion(s);
}

// The `ao` view: the factor alone, white where open.
vec3 ao_view(Surface s) {
    return vec3(ambient_occlusion(s));
}
