// The shadows technique's hooks in the lit pass (tessera/passes/shadow.py): the sun's lookup,
// and the receiver lift every light's lookup shares (shadow/params.glsl). Spot and point lights
// look their own maps up (shadow/local.glsl) when SHADOWS is defined.
#include "shadow/lookup.glsl"
#include "shadow/local.glsl"

// Whether the sun's diffuse and specular light can reach the point: facing away from the sun,
// they are zero whatever the map says. Unlit, the shadow darkens the texture itself.
bool sun_faces(Surface s) {
#ifdef LIGHTING
    return dot(s.normal, u_sun_direction) < 0.0;
#else
    return true;
#endif
}

#if defined(PARALLAX) && defined(RELIEF_SHADOWS)
// The height field's own shadow at the march's hit (displacement/parallax.glsl); its lookups
// count with the march's (the tesslevel view).
float relief_sun_visibility(inout Surface s, bool lit_so_far) {
    return parallax_sun_visibility(lit_so_far, s.uv, s.height, parallax_mip(s.position, u_eye), s.to_slab,
                                   -u_sun_direction, s.uv_dx, s.uv_dy, s.march_steps);
}
#endif

// When the shadow passes draw displaced surfaces coarser than the camera pass does, lift the
// receiver onto the casting surface (shadow/params.glsl says why): by the parallax hit's depth
// below the shell (parallax and contour), or at most the object's displacement when tessellated.
void shadows_surface(inout Surface s) {
#ifdef SHADOW_RECEIVER_LIFT
    if (gl_FrontFacing) {
#if defined(PARALLAX)
        float below_caster = max(u_parallax_shell - s.height, 0.0) * abs(u_displacement);  // the shell is this far up
#else
        float below_caster = u_max_displacement;  // a coarser tessellation: at most this far
#endif
        shadow_receiver_lift = s.base_normal * below_caster;
    }
#endif
#if defined(PARALLAX) && defined(RELIEF_SHADOWS) && defined(LIT_VIEW)
    // The lit debug views end before the material hooks (lighting/lit.frag): the relief ray runs
    // here for them, as shadows_sun would, so the tesslevel view counts its lookups too.
    relief_sun_visibility(s, gl_FrontFacing && sun_faces(s) && shadow_visibility(s.position, s.normal) > 0.0);
#endif
}

// The sun's visibility and the factor on its diffuse light.
void shadows_sun(inout Surface s) {
    bool sun_matters = sun_faces(s);
    s.sun_visibility = sun_matters ? shadow_visibility(s.position, s.normal) : 0.0;
#if defined(PARALLAX) && defined(RELIEF_SHADOWS)
    // The relief's own shadows, which the shells' map cannot hold (parallax.glsl says why):
    // the point sees the sun only where both let it through.
    s.sun_visibility = min(s.sun_visibility, relief_sun_visibility(s, gl_FrontFacing && s.sun_visibility > 0.0));
#endif
    s.sun_shadow = mix(u_shadow_darkening, 1.0, s.sun_visibility);
}
