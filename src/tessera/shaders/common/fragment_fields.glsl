// Fields of the `Fragment` interface block, shared by every stage that feeds lit.frag.
// Included inside the block braces: `out Fragment {` #include `} frag;`
    vec3 position;    // world space
    vec3 normal;      // world space
    vec3 tangent;     // world space
    vec3 bitangent;   // world space
    vec2 uv;          // tiled
    float tess_level; // inner level of the patch (1 for plain meshes)
    vec3 dpdu;        // world-space derivative of the base surface by u (height normals)
    vec3 dpdv;        // ... by v
#ifdef SUN_LIGHT_VARYING
    vec3 sun_light;   // the point in the sun's shadow-map space, 0..1 (shadow/lookup.glsl: from the vertex stage)
#endif
    float shell_height; // PARALLAX: the rasterized point's height in its displacement slab, 0..1 (where the march starts from)
#ifdef VERTEX_EXTRAS
    vec2 uv_other;    // the UV set the base colour map does not read, untransformed (glTF TEXCOORD_0/1)
    vec4 color;       // linear RGBA vertex colour (glTF COLOR_0; white where the mesh has none)
#endif
