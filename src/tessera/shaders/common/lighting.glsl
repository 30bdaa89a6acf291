// Ambient I = k_a * I_a and Lambert diffuse k_d * I_l * max(N.L, 0), as in the thesis.
// Colours are linear and written without gamma so analytic tests can predict pixel values.
uniform vec3 u_ambient;        // I_a (colour * intensity)
uniform float u_ambient_k;     // k_a
uniform float u_diffuse_k;     // k_d
uniform vec3 u_sun_direction;  // unit, the way the light travels
uniform vec3 u_sun_radiance;   // I_l (colour * intensity)

vec3 ambient_term(vec3 albedo) {
    return u_ambient_k * u_ambient * albedo;
}

float lambert(vec3 normal, vec3 to_light) {
    return max(dot(normal, to_light), 0.0);
}
