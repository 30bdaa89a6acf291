#version 430 core
// Displacement, stage 1: the mesh vertex in world space, handed to the control shader.
#include "vertex_inputs.glsl"

out VertexData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    vec4 tangent;
} v_out;

void main() {
    v_out.position = (u_model * vec4(in_position, 1.0)).xyz;
    v_out.normal = normalize(u_normal_matrix * in_normal);
    v_out.uv = material_uv();
    v_out.tangent = vec4(normalize(mat3(u_model) * in_tangent.xyz), in_tangent.w);
}
