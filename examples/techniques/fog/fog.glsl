// Distance fog (fog.py): exponential-squared, over the lit pass' final colours.
uniform float u_fog_density;  // k, per world unit
uniform vec3 u_fog_color;

// The share of the surface's light that gets through the fog to the camera.
float fog_transmittance(Surface s) {
    float optical_depth = u_fog_density * distance(s.position, u_eye);
    return exp(-optical_depth * optical_depth);
}

// The output hook: mix towards the fog colour. AO (a built-in, so earlier in the order) has
// scaled `ambient` in its own output hook already; the fog scales both terms and adds its colour
// to `direct` alone, so direct + ambient is the fogged image with or without AO.
void fog_output(Surface s, inout vec3 direct, inout vec3 ambient) {
    float through = fog_transmittance(s);
    direct = mix(u_fog_color, direct, through);
    ambient *= through;
}

// The fog view: how much of each pixel is fog.
vec3 fog_view(Surface s) {
    return vec3(1.0 - fog_transmittance(s));
}
