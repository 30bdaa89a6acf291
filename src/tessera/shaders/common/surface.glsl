#include "image_uv.glsl"

// The point a fragment of the lit pass shows, as the techniques' hooks see and change it
// (common/lit_hooks.glsl). lit.frag fills it from the rasterized surface; surface hooks move it
// (displacement's parallax march), normal hooks turn its normal (normal maps), material hooks
// add what the lights read (the sun's shadow visibility).
struct Surface {
    vec3 position;        // world space: the point shaded
    vec3 normal;          // world space, unit: the shading normal (towards the viewer on two-sided surfaces)
    vec3 tangent;         // world space: dP/du
    vec3 bitangent;       // world space: dP/dv
    vec2 uv;              // tiled texture coordinates (the base colour map's: its UV set and transform)
    vec2 uv_other;        // the other UV set, untransformed (model materials whose maps read two; else 0)
    vec2 uv_dx;           // the rasterized surface's d(uv)/d(screen x) and /d(screen y): the footprint a
    vec2 uv_dy;           // material map is filtered over (sample_map), kept when a hook moves uv
    vec3 base_normal;     // world space, unit: the rasterized surface's own normal, before any hook
    vec3 dpdu;            // world-space derivatives of the base surface by u and v (height normals)
    vec3 dpdv;
    mat3 to_slab;         // parallax: world -> the base surface's (du, dv, dh) frame (displacement/parallax.glsl
                          // slab_from_world), for the march and the relief shadows' ray; else 0
    float tess_level;     // inner tessellation level of the patch (1 for plain meshes)
    float march_steps;    // height lookups the parallax march made for this pixel (0: no march)
    float height;         // the displaced surface's height at this point, 0..1 in its slab (parallax: the
                          // rasterized point's before the march, the hit's after; else 0)
    vec3 albedo;          // the material's colour here (from the material stage on)
    float alpha;          // its coverage: base colour alpha x opacity (x vertex colour alpha)
    vec3 ambient_reflectance;  // what ambient light reflects (from the material stage on): the albedo,
                          // unless a shading model says otherwise (pbr: its BRDF's, times occlusion)
    vec3 to_eye;          // unit, towards the camera (from the material stage on)
    float sun_visibility; // share of the sun reaching the point: 1 without shadows
    float sun_shadow;     // the factor on the sun's diffuse light: the seed's darkening in shadow, 1 without
};

// A material map at the surface's uv, filtered over the rasterized surface's pixel footprint
// (Surface.uv_dx/uv_dy). A parallax hit's uv jumps between neighbouring pixels at every
// occlusion edge of the height field (a brick's lip in front of the mortar); filtered by those
// jumps, the texture blurred to its average colour along every edge (640x360 quality run,
// albedo only: 36.2 -> 37.8 dB). Without a march the uv is the rasterized one, and plain texture()
// filters it over that footprint: llvmpipe then picks the mip level once per 2x2 quad instead of
// per pixel from explicit gradients (lighting+shadows+normalmap ~0.97x at 1280x720,
// benchmarks/README.md).
vec4 sample_map(sampler2D map, Surface s) {
#ifdef PARALLAX
    return textureGrad(map, image_uv(s.uv), vec2(s.uv_dx.x, -s.uv_dx.y), vec2(s.uv_dy.x, -s.uv_dy.y));
#else
    return texture(map, image_uv(s.uv));
#endif
}
