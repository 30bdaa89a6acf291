#version 430 core
// Shadow-map view: the sun's depth map in grey, near = dark, with contrast stretched to the
// depth range actually used so the casters stand out.
in vec2 screen_uv;
uniform sampler2D u_depth;
uniform vec2 u_depth_range;  // (min, max) depth to map to black..white
out vec4 out_color;

void main() {
    float d = texture(u_depth, screen_uv).r;
    float v = clamp((d - u_depth_range.x) / max(u_depth_range.y - u_depth_range.x, 1e-6), 0.0, 1.0);
    out_color = vec4(vec3(v), 1.0);
}
