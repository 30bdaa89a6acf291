// Shadow controls every light's lookup shares (the sun's, the spots', the point lights'), so
// one bias/darkening/PCF setting means the same for all (RenderSettings.shadow_*).
uniform float u_shadow_bias;
uniform float u_shadow_darkening;  // the seed's 0.25: share of diffuse light kept in shadow
uniform int u_pcf_taps;            // 1 = single lookup, 3 = 3x3 lookups
// When the shadow passes draw displaced surfaces coarser than the camera does (a shadow LOD
// of their own, or parallax shells), a caster can sit up to one displacement height above the
// surface it shades: every lookup's bias grows by that height, so a surface never shadows itself.
uniform float u_max_displacement;     // this object's, world units
uniform bool u_shadow_coarse_casters;
