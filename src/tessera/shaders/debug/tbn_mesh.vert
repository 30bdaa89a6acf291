#version 430 core
// TBN view for plain meshes: world-space vertices for tbn.geom (the tessellated path feeds it
// from displacement.tese instead).
#include "vertex_inputs.glsl"
#include "camera.glsl"

out EvalData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    float tess_level;
} e_out;

void main() {
    vec4 world = in_model * vec4(in_position, 1.0);
    e_out.position = world.xyz;
    e_out.normal = normalize(in_normal_matrix * in_normal);
    e_out.uv = material_uv();
    e_out.tess_level = 1.0;
    gl_Position = u_view_proj * world;
}
