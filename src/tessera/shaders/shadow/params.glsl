// Shadow controls every light's lookup shares (the sun's, the spots', the point lights'), so
// one bias/darkening/PCF setting means the same for all (RenderSettings.shadow_*).
uniform float u_shadow_bias;
uniform float u_shadow_darkening;  // the seed's 0.25: share of diffuse light kept in shadow
uniform int u_pcf_taps;            // 1 = single lookup, 3 = 3x3 PCF (the spot and point lights; the sun's is SUN_PCF)
// When the shadow passes draw displaced surfaces coarser than the camera pass does (a shadow
// LOD of their own, or parallax shells), the casting surface can lie up to one displacement
// above the point a fragment shows. The lit pass then lifts every lookup's receiver point along
// the base normal by that much (at most), onto the caster, so a surface never shadows itself
// -- for the sun, spot and point lights alike, whatever their angle. Set once per fragment.
// SHADOW_RECEIVER_LIFT (passes/shadow.py) compiles the lift in only where a frame draws displaced
// surfaces with such casters: elsewhere it is zero, and llvmpipe would still pay for moving
// every lookup by it.
uniform float u_max_displacement;     // this object's, world units
vec3 shadow_receiver_lift = vec3(0.0);
