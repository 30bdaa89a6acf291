#version 430 core
// The plain (not tessellated) path: a mesh vertex straight to lit.frag.
#include "vertex_inputs.glsl"
#include "camera.glsl"

#ifdef PARALLAX
uniform float u_parallax_shell_offset;  // displacement x the height map's mean: where the shell lies
#endif

out Fragment {
#include "fragment_fields.glsl"
} frag;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    frag.normal = normalize(u_normal_matrix * in_normal);
#ifdef PARALLAX
    world.xyz += frag.normal * u_parallax_shell_offset;
#endif
    frag.position = world.xyz;
    frag.tangent = normalize(mat3(u_model) * in_tangent.xyz);
    frag.bitangent = cross(frag.normal, frag.tangent) * (in_tangent.w < 0.0 ? -1.0 : 1.0);
    frag.uv = material_uv();
    frag.tess_level = 1.0;
    frag.dpdu = frag.tangent;
    frag.dpdv = frag.bitangent;
    gl_Position = u_view_proj * world;
}
