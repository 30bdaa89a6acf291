#version 430 core
// The lit pass: albedo, then (by variant) height normals, normal map, ambient + Lambert with
// the sun's shadow, Blinn-Phong specular, point and spot lights with their shadows; or one of
// the debug encodings (normals, tessellation level, flat colour).
//
// With AO_OUTPUTS the pass writes three targets instead of one colour, so ambient occlusion
// needs no second geometry pass: direct light (0), the ambient term AO will scale (1), and the
// view-space normal with the linear view depth (2). tessera.passes.ao composites them.
#include "lighting.glsl"
#include "debug_colors.glsl"
#include "image_uv.glsl"
// Files the point and spot lights share come first and unconditionally: an include is expanded
// once per stage, so one first met inside a disabled #ifdef would be missing for the other.
#include "pointlights/attenuation.glsl"
#ifdef SHADOWS
#include "shadow/lookup.glsl"
#include "shadow/local.glsl"
#endif
#ifdef SPECULAR
#include "specular/specular.glsl"
#endif
#ifdef POINT_LIGHTS
#include "pointlights/pointlights.glsl"
#endif
#ifdef SPOT_LIGHTS
#include "spotlights/spotlights.glsl"
#endif
#ifdef NORMALMAP
#include "normalmap/normalmap.glsl"
#endif
#if defined(HEIGHT_NORMALS) || defined(PARALLAX)
#include "displacement/height_normals.glsl"
#endif
#ifdef PARALLAX
#include "displacement/parallax.glsl"
#endif

in Fragment {
#include "fragment_fields.glsl"
} frag;

uniform sampler2D u_albedo_map;
uniform vec3 u_albedo_color;
uniform float u_view_max_level;  // tesslevel view: the level shown as red
uniform vec3 u_flat_color;       // wireframe lines
uniform vec3 u_eye;              // camera position (specular)
uniform mat4 u_view;             // camera view matrix (AO normals and depth)

#ifdef AO_OUTPUTS
layout(location = 0) out vec4 out_color;
layout(location = 1) out vec4 out_ambient;
layout(location = 2) out vec4 out_normal_depth;
#else
out vec4 out_color;
#endif

void write_color(vec3 direct, vec3 ambient, vec3 normal, vec3 position) {
#ifdef AO_OUTPUTS
    out_color = vec4(direct, 1.0);
    out_ambient = vec4(ambient, 1.0);
    vec4 view_position = u_view * vec4(position, 1.0);
    out_normal_depth = vec4(normalize(mat3(u_view) * normal), -view_position.z);
#else
    out_color = vec4(direct + ambient, 1.0);
#endif
}

void main() {
#ifdef VIEW_FLAT
    out_color = vec4(u_flat_color, 1.0);
    return;
#endif
    vec3 normal = normalize(frag.normal);
    vec3 tangent = frag.tangent;
    vec3 bitangent = frag.bitangent;
    // The surface point this fragment shows: where it was rasterized, or (parallax) where its
    // view ray meets the height field below the shell.
    vec3 position = frag.position;
    vec2 uv = frag.uv;
#if defined(PARALLAX)
    vec3 dpdu, dpdv;
    float height, mip;
    parallax_march(u_eye, normal, position, uv, height, mip, dpdu, dpdv);
    parallax_normal_frame(uv, mip, dpdu, dpdv, normal, tangent, bitangent);
#elif defined(HEIGHT_NORMALS)
    height_normal_frame(uv, frag.dpdu, frag.dpdv, normal, tangent, bitangent);
#endif
#ifdef SHADOWS
    if (u_shadow_coarse_casters && gl_FrontFacing) {
#if defined(PARALLAX)
        float below_caster = max(u_parallax_shell - height, 0.0) * abs(u_displacement);  // the shell is this far up
#else
        float below_caster = u_max_displacement;  // a coarser tessellation: at most this far
#endif
        shadow_receiver_lift = normalize(frag.normal) * below_caster;
    }
#endif
    if (!gl_FrontFacing) {
        normal = -normal;  // two-sided surfaces (walls seen from behind) light their visible side
    }
#ifdef NORMALMAP
    normal = apply_normal_map(uv, normal, tangent, bitangent);
#endif

#if defined(VIEW_NORMALS)
    out_color = vec4(encode_normal(normal), 1.0);
#elif defined(VIEW_TESSLEVEL)
    out_color = vec4(heat(frag.tess_level, u_view_max_level), 1.0);
#else
    vec3 albedo = texture(u_albedo_map, image_uv(uv)).rgb * u_albedo_color;
    vec3 to_eye = normalize(u_eye - position);
#ifdef SPECULAR
    specular_material(uv);
#endif
    float visibility = 1.0;  // share of the sun that reaches the fragment
    float shadow = 1.0;      // the factor on its diffuse light: the seed's darkening in shadow
#ifdef SHADOWS
#ifdef LIGHTING
    // Facing away from the sun, its diffuse and specular light are zero whatever the map says.
    bool sun_matters = dot(normal, u_sun_direction) < 0.0;
#else
    bool sun_matters = true;  // unlit: the shadow darkens the texture itself
#endif
    visibility = sun_matters ? shadow_visibility(position, normal) : 0.0;
    shadow = mix(u_shadow_darkening, 1.0, visibility);
#endif
    vec3 direct = vec3(0.0);
    vec3 ambient = vec3(0.0);
#if defined(LIGHTING) || defined(POINT_LIGHTS) || defined(SPOT_LIGHTS)
#ifdef LIGHTING
    ambient = ambient_term(albedo);
    direct = sun_diffuse(albedo, normal) * shadow;
#ifdef SPECULAR
    direct += blinn_phong(normal, -u_sun_direction, to_eye, u_sun_radiance) * visibility;
#endif
#endif
#ifdef POINT_LIGHTS
    direct += point_lights(albedo, normal, position, to_eye);
#endif
#ifdef SPOT_LIGHTS
    direct += spot_lights(albedo, normal, position, to_eye);
#endif
#else
    direct = albedo * shadow;  // no light at all: the texture as authored, shadows still shown
#endif
    write_color(direct, ambient, normal, position);
#endif
}
