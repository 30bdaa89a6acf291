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
    v_out.position = (in_model * vec4(in_position, 1.0)).xyz;
    v_out.normal = normalize(in_normal_matrix * in_normal);
    v_out.uv = material_uv();
    v_out.tangent = vec4(normalize(mat3(in_model) * in_tangent.xyz), tangent_sign());
}
