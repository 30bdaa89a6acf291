// The tesslevel view (displacement's): what displacement spends where, on one heat scale for
// both methods -- triangles per patch where a patch is tessellated, height lookups per pixel
// where the parallax march runs -- blue at 1 to red at u_view_max_count (log2 scale; the HUD
// prints the legend: tessera.passes.displacement.tesslevel_legend).
uniform float u_view_max_count;

// Triangles of one patch whose levels all equal its inner level (equal spacing): between
// concentric rings of n and n-2 segments per side lie 3(2n-2) triangles; the innermost ring
// closes with 6 triangles around a centre (n = 2) or is one triangle (n = 1). The same count
// as tessera.passes.displacement.triangles_per_patch.
float triangles_per_patch(float level) {
    int n = max(1, int(ceil(level - 1e-4)));
    float total = 0.0;
    for (; n > 2; n -= 2) {
        total += 3.0 * float(2 * n - 2);
    }
    return total + (n == 2 ? 6.0 : 1.0);
}

vec3 displacement_tesslevel_view(Surface s) {
    // Under contour a pixel may pay for both: its patch's triangles and its own march.
    float count = max(triangles_per_patch(s.tess_level), s.march_steps);
    return heat(count, u_view_max_count);
}
