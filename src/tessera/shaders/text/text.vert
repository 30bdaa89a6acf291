#version 430 core
// Bitmap-font text: glyph quads given in pixels (origin top-left), mapped to NDC here.
in vec2 in_pixel;
in vec2 in_uv;

uniform vec2 u_viewport;  // target size in pixels
uniform vec2 u_offset;    // pixels; the drop shadow is the same quads drawn offset

out vec2 glyph_uv;

void main() {
    vec2 p = in_pixel + u_offset;
    gl_Position = vec4(p.x / u_viewport.x * 2.0 - 1.0, 1.0 - p.y / u_viewport.y * 2.0, 0.0, 1.0);
    glyph_uv = in_uv;
}
