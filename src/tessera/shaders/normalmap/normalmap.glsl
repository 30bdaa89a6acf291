// Normal mapping: the map's RGB in [0,1] -> a tangent-space normal in [-1,1], taken to world
// space by the TBN frame and used in place of the surface normal. z is rebuilt from x and y,
// so two-channel maps (BC5/ATI2, RG8) and three-channel maps work alike. Maps are "OpenGL"
// style (green = +v = up in the image), matching the bitangent dP/dv. x and y are scaled by the
// material's normal_scale (glTF normalTexture.scale, MTL -bm; 1 for the thesis' maps), and the map
// reads its own UV set and transform (common/map_uv.glsl).
#include "image_uv.glsl"
#include "map_uv.glsl"

uniform sampler2D u_normal_map;
uniform float u_normal_scale;
uniform mat3 u_normal_uv;         // map_uv's transform for this map
uniform bool u_normal_uv_other;   // the map reads the other UV set

vec3 apply_normal_map(vec2 uv, vec3 normal, vec3 tangent, vec3 bitangent) {
    // Filtered by the uv's own footprint, unlike the albedo (sample_map): at a parallax hit's
    // occlusion edges that flattens the map's detail, much as the sub-pixel truth's steep
    // triangles there do -- filtered like the albedo it measured 0.9 dB further from the truth
    // (640x360 quality run).
    vec2 xy = texture(u_normal_map, image_uv(uv)).rg * 2.0 - 1.0;
    vec3 n = vec3(xy, sqrt(max(1.0 - dot(xy, xy), 0.0)));
    n.xy *= u_normal_scale;
    mat3 tbn = mat3(normalize(tangent), normalize(bitangent), normal);
    return normalize(tbn * n);
}

// The normal hook (tessera/passes/normalmap.py).
void normalmap_normal(inout Surface s) {
    s.normal = apply_normal_map(map_uv(s, u_normal_uv, u_normal_uv_other), s.normal, s.tangent, s.bitangent);
}
