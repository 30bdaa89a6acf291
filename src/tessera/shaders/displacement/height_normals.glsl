// Smooth normals after displacement without a geometry shader: differentiate the displaced
// surface P'(u,v) = P(u,v) + N * s * h(u,v) by u and v, using the base surface's UV
// derivatives (from the control shader) and central differences of the height map.
#include "image_uv.glsl"

uniform sampler2D u_height_map;
uniform float u_displacement;

// The displaced surface's frame from the height map's slopes (per unit u and v).
void height_slope_frame(float dh_du, float dh_dv, vec3 dpdu, vec3 dpdv, inout vec3 normal, out vec3 tangent, out vec3 bitangent) {
    vec3 du = dpdu + normal * (u_displacement * dh_du);
    vec3 dv = dpdv + normal * (u_displacement * dh_dv);
    vec3 n = cross(du, dv);
    if (dot(n, normal) < 0.0) {
        n = -n;  // mirrored UVs: keep the outward side
    }
    normal = normalize(n);
    tangent = normalize(du - normal * dot(normal, du));
    bitangent = cross(normal, tangent) * (dot(cross(normal, tangent), dv) < 0.0 ? -1.0 : 1.0);
}

void height_normal_frame(vec2 uv, vec3 dpdu, vec3 dpdv, inout vec3 normal, out vec3 tangent, out vec3 bitangent) {
    vec2 texel = 1.0 / vec2(textureSize(u_height_map, 0));
    float dh_du = (texture(u_height_map, image_uv(uv + vec2(texel.x, 0.0))).r - texture(u_height_map, image_uv(uv - vec2(texel.x, 0.0))).r) / (2.0 * texel.x);
    float dh_dv = (texture(u_height_map, image_uv(uv + vec2(0.0, texel.y))).r - texture(u_height_map, image_uv(uv - vec2(0.0, texel.y))).r) / (2.0 * texel.y);
    height_slope_frame(dh_du, dh_dv, dpdu, dpdv, normal, tangent, bitangent);
}
