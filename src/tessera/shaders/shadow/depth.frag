#version 430 core
// Depth only: the rasteriser writes depth; there is no colour attachment. ALPHA_MASK: fragments
// whose coverage (base colour alpha x opacity x vertex alpha) is below the cutoff cast nothing,
// as lighting/lit.frag draws nothing there.
#ifdef ALPHA_MASK
#include "image_uv.glsl"

in vec2 v_uv;
in float v_alpha;
uniform sampler2D u_albedo_map;
uniform float u_opacity;
uniform float u_alpha_cutoff;
#endif

void main() {
#ifdef ALPHA_MASK
    if (texture(u_albedo_map, image_uv(v_uv)).a * u_opacity * v_alpha < u_alpha_cutoff) {
        discard;
    }
#endif
}
