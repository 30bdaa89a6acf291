#version 430 core
// Shadow pass for plain meshes: position only, from the light. Under PARALLAX displaced meshes
// cast from their parallax shell, the surface the camera pass draws them on. ALPHA_MASK (masked
// and blended materials) also hands depth.frag the base colour's coordinates and vertex alpha,
// so a cut-out casts the shadow of what is drawn.
#include "vertex_inputs.glsl"
#include "camera.glsl"

#ifdef PARALLAX
uniform float u_parallax_shell_offset;
#endif
#ifdef ALPHA_MASK
out vec2 v_uv;
out float v_alpha;
#endif

void main() {
    vec4 world = in_model * vec4(in_position, 1.0);
#ifdef PARALLAX
    world.xyz += normalize(in_normal_matrix * in_normal) * u_parallax_shell_offset;
#endif
#ifdef ALPHA_MASK
    v_uv = material_uv();
#ifdef VERTEX_EXTRAS
    v_alpha = in_color.a;
#else
    v_alpha = 1.0;
#endif
#endif
    gl_Position = u_view_proj * world;
}
