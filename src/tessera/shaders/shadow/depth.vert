#version 430 core
// Shadow pass for plain meshes: position only, from the light.
#include "vertex_inputs.glsl"
#include "camera.glsl"

void main() {
    gl_Position = u_view_proj * (u_model * vec4(in_position, 1.0));
}
