// A material map's own texture coordinates. glTF gives every texture its UV set (TEXCOORD_n)
// and KHR_texture_transform; tessera's surface carries the base colour map's (s.uv: that set,
// its transform and the tiling; parallax moves it) and the other set as stored (s.uv_other).
// A map on the base colour's set is reached from s.uv by the affine map between the two
// transforms, so parallax's offset carries over; a map on the other set transforms that set.
// Both matrices come from gpu_materials.GpuMaterial.map_uniforms (the identity for a map that
// shares the base colour's coordinates, which every thesis material does).
#include "image_uv.glsl"

vec2 map_uv(Surface s, mat3 transform, bool other_set) {
#ifdef MAPS_ON_BASE_UV
    // Every map of this material reads the base colour's coordinates (gpu_scene.MaterialVariant
    // .own_map_uvs): the identity transform, compiled out -- llvmpipe pays for the matrix and the
    // select on every pixel (about 3 % of lighting+shadows+normalmap).
    return s.uv;
#else
    return (transform * vec3(other_set ? s.uv_other : s.uv, 1.0)).xy;
#endif
}

// A material map at its own coordinates. Under parallax it is filtered over the surface's pixel
// footprint, as sample_map filters the base colour (the footprint carried through the map's
// transform); a map on the other UV set, and any map of a mesh drawn as it is, by its own
// derivatives (plain texture(): explicit gradients cost llvmpipe more).
vec4 sample_map_uv(sampler2D map, Surface s, mat3 transform, bool other_set) {
#ifndef PARALLAX
    return texture(map, image_uv(map_uv(s, transform, other_set)));  // the uv is the rasterized one
#endif
#ifndef MAPS_ON_BASE_UV
    if (other_set) {
        return texture(map, image_uv(map_uv(s, transform, true)));
    }
    vec2 dx = mat2(transform) * s.uv_dx;
    vec2 dy = mat2(transform) * s.uv_dy;
#else
    vec2 dx = s.uv_dx;
    vec2 dy = s.uv_dy;
#endif
    return textureGrad(map, image_uv(map_uv(s, transform, false)), vec2(dx.x, -dx.y), vec2(dy.x, -dy.y));
}
