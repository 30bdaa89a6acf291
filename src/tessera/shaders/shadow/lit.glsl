// The shadows technique's hooks in the lit pass (tessera/passes/shadow.py): the sun's lookup,
// and the receiver lift every light's lookup shares (shadow/params.glsl). Spot and point lights
// look their own maps up (shadow/local.glsl) when SHADOWS is defined.
#include "shadow/lookup.glsl"
#include "shadow/local.glsl"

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
}

// The sun's visibility and the factor on its diffuse light.
void shadows_sun(inout Surface s) {
#ifdef LIGHTING
    // Facing away from the sun, its diffuse and specular light are zero whatever the map says.
    bool sun_matters = dot(s.normal, u_sun_direction) < 0.0;
#else
    bool sun_matters = true;  // unlit: the shadow darkens the texture itself
#endif
    s.sun_visibility = sun_matters ? shadow_visibility(s.position, s.normal) : 0.0;
#if defined(PARALLAX) && defined(RELIEF_SHADOWS)
    // The relief's own shadows, which the shells' map cannot hold (parallax.glsl says why):
    // the point sees the sun only where both let it through.
    bool lit_so_far = gl_FrontFacing && s.sun_visibility > 0.0;
    s.sun_visibility = min(s.sun_visibility, parallax_sun_visibility(lit_so_far, s.uv, s.height,
        parallax_mip(s.position, u_eye), s.dpdu, s.dpdv, s.base_normal, -u_sun_direction));
#endif
    s.sun_shadow = mix(u_shadow_darkening, 1.0, s.sun_visibility);
}
