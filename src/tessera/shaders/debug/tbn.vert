#version 430 core
// TBN view, its lines: one frame per cell of a screen lattice, captured by the lit pass'
// VIEW_FRAME variant at one pixel per cell (passes/debug_views.py), so whatever surface a cell
// shows -- a plain mesh, a tessellated triangle, a parallax hit below its shell -- gets one
// frame there: tangent (red), bitangent (green) and normal (blue), each a fixed number of
// pixels long. Six vertices per cell, no vertex buffer: gl_VertexID picks the cell and the end.
#include "camera.glsl"

uniform sampler2D u_frame_position;   // xyz the shaded point, w 1 where anything was drawn
uniform sampler2D u_frame_tangent;
uniform sampler2D u_frame_bitangent;
uniform sampler2D u_frame_normal;
uniform float u_tbn_pixels;           // the lines' length on screen, at their origin's depth
uniform float u_pixels_per_unit;      // the camera's pixels per world unit at distance 1

out vec3 line_color;

void main() {
    ivec2 cells = textureSize(u_frame_position, 0);
    int cell = gl_VertexID / 6;
    int axis = (gl_VertexID % 6) / 2;
    bool tip = gl_VertexID % 2 == 1;
    ivec2 texel = ivec2(cell % cells.x, cell / cells.x);
    vec4 origin = texelFetch(u_frame_position, texel, 0);
    line_color = axis == 0 ? vec3(1.0, 0.0, 0.0) : (axis == 1 ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0));
    if (origin.w == 0.0) {
        gl_Position = vec4(2.0, 2.0, 2.0, 1.0);  // the cell shows the sky: outside the clip volume
        return;
    }
    vec3 direction = axis == 0 ? texelFetch(u_frame_tangent, texel, 0).xyz
                   : (axis == 1 ? texelFetch(u_frame_bitangent, texel, 0).xyz : texelFetch(u_frame_normal, texel, 0).xyz);
    float length_world = u_tbn_pixels * distance(origin.xyz, u_eye) / max(u_pixels_per_unit, 1e-6);
    vec3 p = origin.xyz + (tip ? normalize(direction) * length_world : vec3(0.0));
    gl_Position = u_view_proj * vec4(p, 1.0);
}
