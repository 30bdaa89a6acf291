// The tessellation-level view (displacement's): each patch's inner level as a heat map, blue at
// level 1 to red at the LOD policy's maximum.
uniform float u_view_max_level;

vec3 displacement_tesslevel_view(Surface s) {
    return heat(s.tess_level, u_view_max_level);
}
