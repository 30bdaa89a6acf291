#version 430 core
// TBN view: at each triangle's centre, three short lines along its tangent (red),
// bitangent (green) and normal (blue), from the same face_frame() the displacement GS uses.
layout(triangles) in;
layout(line_strip, max_vertices = 6) out;

#include "camera.glsl"
#include "displacement/face_frame.glsl"

in EvalData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    float tess_level;
} e_in[];

uniform float u_tbn_length;
out vec3 line_color;

void line(vec3 from, vec3 direction, vec3 color) {
    line_color = color;
    gl_Position = u_view_proj * vec4(from, 1.0);
    EmitVertex();
    line_color = color;
    gl_Position = u_view_proj * vec4(from + direction * u_tbn_length, 1.0);
    EmitVertex();
    EndPrimitive();
}

void main() {
    vec3 normal, tangent, bitangent;
    face_frame(e_in[0].position, e_in[1].position, e_in[2].position, e_in[0].uv, e_in[1].uv, e_in[2].uv,
               e_in[0].normal + e_in[1].normal + e_in[2].normal, normal, tangent, bitangent);
    vec3 center = (e_in[0].position + e_in[1].position + e_in[2].position) / 3.0;
    line(center, tangent, vec3(1.0, 0.0, 0.0));
    line(center, bitangent, vec3(0.0, 1.0, 0.0));
    line(center, normal, vec3(0.0, 0.0, 1.0));
}
