#version 430 core
// The plain (not tessellated) path: a mesh vertex straight to lit.frag.
#include "vertex_inputs.glsl"
#include "camera.glsl"

#ifdef PARALLAX
uniform float u_parallax_shell_offset;  // displacement x the height map's mean: where the shell lies
uniform float u_parallax_shell;         // the same as a height in the slab, 0..1 (gpu_scene.parallax_shell_uniforms)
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
