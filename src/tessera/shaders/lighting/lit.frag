#version 430 core
// The lit pass: albedo, then (by variant) height normals, normal map, ambient + Lambert with
// the sun's shadow; or one of the debug encodings (normals, tessellation level, flat colour).
#include "lighting.glsl"
#include "debug_colors.glsl"
#include "image_uv.glsl"
#ifdef SHADOWS
#include "shadow/lookup.glsl"
#endif
#ifdef NORMALMAP
#include "normalmap/normalmap.glsl"
#endif
#ifdef HEIGHT_NORMALS
#include "displacement/height_normals.glsl"
#endif

in Fragment {
#include "fragment_fields.glsl"
} frag;

uniform sampler2D u_albedo_map;
uniform vec3 u_albedo_color;
uniform float u_view_max_level;  // tesslevel view: the level shown as red
uniform vec3 u_flat_color;       // wireframe lines

out vec4 out_color;

void main() {
#ifdef VIEW_FLAT
    out_color = vec4(u_flat_color, 1.0);
    return;
#endif
    vec3 normal = normalize(frag.normal);
    vec3 tangent = frag.tangent;
    vec3 bitangent = frag.bitangent;
#ifdef HEIGHT_NORMALS
    height_normal_frame(frag.uv, frag.dpdu, frag.dpdv, normal, tangent, bitangent);
#endif
    if (!gl_FrontFacing) {
        normal = -normal;  // two-sided surfaces (walls seen from behind) light their visible side
    }
#ifdef NORMALMAP
    normal = apply_normal_map(frag.uv, normal, tangent, bitangent);
#endif

#if defined(VIEW_NORMALS)
    out_color = vec4(encode_normal(normal), 1.0);
#elif defined(VIEW_TESSLEVEL)
    out_color = vec4(heat(frag.tess_level, u_view_max_level), 1.0);
#else
    vec3 albedo = texture(u_albedo_map, image_uv(frag.uv)).rgb * u_albedo_color;
    float shadow = 1.0;  // factor on diffuse light: 1 lit, the seed's darkening in shadow
#ifdef SHADOWS
    shadow = shadow_factor(frag.position, normal);
#endif
#ifdef LIGHTING
    vec3 color = ambient_term(albedo) + sun_diffuse(albedo, normal) * shadow;
#else
    vec3 color = albedo * shadow;
#endif
    out_color = vec4(color, 1.0);
#endif
}
