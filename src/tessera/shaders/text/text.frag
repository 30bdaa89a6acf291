#version 430 core
// Colour from the uniform, coverage from the atlas (alpha-blended over the frame).
in vec2 glyph_uv;
uniform sampler2D u_atlas;
uniform vec4 u_color;
out vec4 out_color;

void main() {
    float coverage = texture(u_atlas, glyph_uv).r;
    out_color = vec4(u_color.rgb, u_color.a * coverage);
}
