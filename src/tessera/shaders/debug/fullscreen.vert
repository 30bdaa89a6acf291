#version 430 core
// One triangle covering the screen, no vertex buffer: positions from gl_VertexID.
out vec2 screen_uv;

void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    screen_uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
