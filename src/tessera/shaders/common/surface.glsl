// The point a fragment of the lit pass shows, as the techniques' hooks see and change it
// (common/lit_hooks.glsl). lit.frag fills it from the rasterized surface; surface hooks move it
// (displacement's parallax march), normal hooks turn its normal (normal maps), material hooks
// add what the lights read (the sun's shadow visibility).
struct Surface {
    vec3 position;        // world space: the point shaded
    vec3 normal;          // world space, unit: the shading normal (towards the viewer on two-sided surfaces)
    vec3 tangent;         // world space: dP/du
    vec3 bitangent;       // world space: dP/dv
    vec2 uv;              // tiled texture coordinates
    vec3 base_normal;     // world space, unit: the rasterized surface's own normal, before any hook
    vec3 dpdu;            // world-space derivatives of the base surface by u and v (height normals)
    vec3 dpdv;
    float tess_level;     // inner tessellation level of the patch (1 for plain meshes)
    float height;         // the displaced surface's height at this point, 0..1 in its slab (parallax; else 0)
    vec3 albedo;          // the material's colour here (from the material stage on)
    vec3 to_eye;          // unit, towards the camera (from the material stage on)
    float sun_visibility; // share of the sun reaching the point: 1 without shadows
    float sun_shadow;     // the factor on the sun's diffuse light: the seed's darkening in shadow, 1 without
};
