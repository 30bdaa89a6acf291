// What the rasterised surface hands to the fragment stage, whichever path produced it
// (plain mesh, tessellated with geometry-shader normals, tessellated with height normals).
struct Surface {
    vec3 position;   // world space
    vec3 normal;     // world space, unit
    vec3 tangent;    // world space
    vec3 bitangent;  // world space
    vec2 uv;         // tiled
    float tess_level;
};
