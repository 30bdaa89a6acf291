// Displacement's hook in the lit pass (tessera/passes/displacement.py): the surface a displaced
// object shows. With PARALLAX each fragment marches its view ray through the height field below
// the shell and is shaded where it meets it, with the displaced surface's normal there; with
// HEIGHT_NORMALS (tessellated, --normals height) the normal comes from the height map's
// derivatives. Plain objects (neither define) keep their rasterized surface.
#if defined(HEIGHT_NORMALS) || defined(PARALLAX)
#include "displacement/height_normals.glsl"
#endif
#ifdef PARALLAX
#include "displacement/parallax.glsl"
#endif

void displacement_surface(inout Surface s) {
#if defined(PARALLAX)
    vec3 dpdu = s.dpdu, dpdv = s.dpdv;  // CONTOUR, SILHOUETTE: the patch's base surface, from the control shader
#if !defined(CONTOUR) && !defined(SILHOUETTE)
    screen_uv_frame(s.position, s.uv, dpdu, dpdv);  // the shell is the base surface, moved up
#endif
    float mip;
    s.to_slab = slab_from_world(dpdu, dpdv, s.normal);  // the relief shadows' ray reads it too (shadow/lit.glsl)
#if defined(SILHOUETTE)
    if (!slab_march(u_eye, s.to_slab, true, s.position, s.uv, s.height, mip, s.march_steps)) {
        discard;  // the ray left the slab without meeting the field: what lies behind shows
    }
    gl_FragDepth = window_depth(s.position);  // the hit's, behind the hull: occlusion by the surface itself
#elif defined(CONTOUR)
    // Contour's edge-on patches are clipped hulls (displacement.tese marks their points' heights
    // with +2), without depth of their own: the draw keeps its rasterized, multisampled depth.
    bool hull = s.height >= 2.0;
    s.height -= hull ? 2.0 : 0.0;
    if (!slab_march(u_eye, s.to_slab, hull, s.position, s.uv, s.height, mip, s.march_steps)
        || !(hull || gl_FrontFacing)) {
        discard;  // drawn unculled for the hulls: the rest shows its front only
    }
#else
    parallax_march(u_eye, s.to_slab, s.position, s.uv, s.height, mip, s.march_steps);
#endif
    parallax_normal_frame(s.uv, mip, dpdu, dpdv, s.normal, s.tangent, s.bitangent);
#elif defined(HEIGHT_NORMALS)
    height_normal_frame(s.uv, s.dpdu, s.dpdv, s.normal, s.tangent, s.bitangent);
#endif
}
