#version 430 core
// Shadow pass for plain meshes: position only, from the light. Under PARALLAX displaced meshes
// cast from their parallax shell, the surface the camera pass draws them on.
#include "vertex_inputs.glsl"
#include "camera.glsl"

#ifdef PARALLAX
uniform float u_parallax_shell_offset;
#endif

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
#ifdef PARALLAX
    world.xyz += normalize(u_normal_matrix * in_normal) * u_parallax_shell_offset;
#endif
    gl_Position = u_view_proj * world;
}
