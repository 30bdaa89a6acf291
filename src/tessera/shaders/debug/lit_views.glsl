// The core debug views that are a colour of the lit pass (tessera/passes/debug_views.py).

// The shading normal in the seed's encoding n * 0.5 + 0.5 (after displacement and normal maps).
vec3 debug_normals_view(Surface s) {
    return encode_normal(s.normal);
}
