#version 430 core
// Composite into the caller's target: direct light + ambient x AO (AO darkens only the ambient
// term, as the thesis describes: "the inside of a cave gets less ambient light"), or, for the
// `ao` debug view, the blurred AO itself in grey.
in vec2 screen_uv;
uniform sampler2D u_direct;
uniform sampler2D u_ambient;
uniform sampler2D u_ao;
uniform bool u_show_ao;
out vec4 out_color;

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    float ao = texture(u_ao, (vec2(pixel) + 0.5) / vec2(textureSize(u_direct, 0))).r;  // half-res AO, bilinear
    if (u_show_ao) {
        out_color = vec4(vec3(ao), 1.0);
        return;
    }
    out_color = vec4(texelFetch(u_direct, pixel, 0).rgb + texelFetch(u_ambient, pixel, 0).rgb * ao, 1.0);
}
