// The lighting technique's hooks (tessera/passes/lighting.py): the thesis' light, ambient
// k_a * I_a plus the sun's Lambert diffuse k_d * I_l * max(N.L, 0) (common/lighting.glsl), times
// the albedo; the sun's diffuse light is darkened where shadows say it is blocked.

vec3 lighting_sun(Surface s) {
    vec3 sum = vec3(0.0);
    add_light(sum, s, -u_sun_direction, u_sun_radiance, s.sun_shadow, s.sun_visibility);
    return sum;
}

vec3 lighting_ambient(Surface s) {
    return ambient_term(s.ambient_reflectance);  // the albedo, unless a shading model sets its own
}
