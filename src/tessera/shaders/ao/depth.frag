#version 430 core
// Ambient occlusion's pre-pass (tessera/passes/ao.py): the lit pass' geometry (tessellated as
// the lit pass draws it at this size, or parallax shells) at the AO resolution, without MSAA,
// writing each fragment's linear view depth and its view-space normal. The normal is the
// surface's own (rebuilding it from depths failed at creases: a floor seen at a grazing angle
// changes depth faster per pixel than the step up onto a wall, so the wall looked like the
// floor's neighbour). The parallax march is not run here: it cost as much as all of AO's
// other passes, for mortar grooves whose occlusion barely shows in the lit image (dark mortar;
// benchmarks/README.md).
in Fragment {
#include "fragment_fields.glsl"
} frag;

uniform mat4 u_view;  // the camera's
layout(location = 0) out float out_depth;
layout(location = 1) out vec4 out_normal;  // n * 0.5 + 0.5, towards the camera

void main() {
    out_depth = -(u_view * vec4(frag.position, 1.0)).z;
    vec3 n = normalize(mat3(u_view) * frag.normal);
    out_normal = vec4((gl_FrontFacing ? n : -n) * 0.5 + 0.5, 1.0);
}
