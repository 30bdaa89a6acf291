#version 430 core
// The plain (not tessellated) path: a mesh vertex straight to lit.frag.
#include "vertex_inputs.glsl"
#include "camera.glsl"

#ifdef PARALLAX
uniform float u_parallax_shell_offset;  // displacement x the height map's mean: where the shell lies
uniform float u_parallax_shell;         // the same as a height in the slab, 0..1 (gpu_scene.parallax_shell_uniforms)
#endif

#ifdef SUN_LIGHT_VARYING
uniform mat4 u_light_matrix;  // the sun's (shadow/lookup.glsl)
#endif

out Fragment {
#include "fragment_fields.glsl"
} frag;

void main() {
    vec4 world = in_model * vec4(in_position, 1.0);
    frag.normal = normalize(in_normal_matrix * in_normal);
#ifdef PARALLAX
    world.xyz += frag.normal * u_parallax_shell_offset;
#endif
    frag.position = world.xyz;
#ifdef SUN_LIGHT_VARYING
    // The sun's projection is orthographic, so its map coordinates are an affine function of the
    // position and interpolate to exactly what the fragment would compute (shadow/lookup.glsl).
    frag.sun_light = (u_light_matrix * world).xyz * 0.5 + 0.5;
#endif
    frag.tangent = normalize(mat3(in_model) * in_tangent.xyz);
    frag.bitangent = cross(frag.normal, frag.tangent) * tangent_sign();
    frag.uv = material_uv();
    frag.tess_level = 1.0;
    frag.dpdu = frag.tangent;
    frag.dpdv = frag.bitangent;
#ifdef PARALLAX
    frag.shell_height = u_parallax_shell;
#else
    frag.shell_height = 0.0;
#endif
#ifdef VERTEX_EXTRAS
    frag.uv_other = other_uv();
    frag.color = in_color;
#endif
    gl_Position = u_view_proj * world;
}
