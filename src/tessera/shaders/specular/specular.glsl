// Blinn-Phong specular light, normalised: k_s * (n + 8) / (8 pi) * max(N.H, 0)^n * I_l * max(N.L, 0).
// The (n + 8) / (8 pi) factor keeps the energy a lobe reflects about the same whatever its
// shininess (a sharp highlight is brighter, not just smaller), and the N.L term makes it fade
// out at grazing light instead of flaring there. k_s is the material's specular colour, so
// "polished metal reflects more than concrete" is a scene-file setting.
// An optional specular/gloss map varies both over the surface: its RGB multiplies k_s, its alpha
// n (objects without one get a white texel, so the material's values stand).
#include "image_uv.glsl"

uniform vec3 u_specular_color;  // k_s per material (0 = no highlight)
uniform float u_shininess;      // n per material
uniform sampler2D u_specular_map;

const float SPECULAR_PI = 3.14159265358979;
vec3 g_specular_color = vec3(0.0);  // this fragment's k_s and n: set once by specular_material()
float g_shininess = 1.0;

// The material hook: this fragment's k_s and n.
void specular_material(inout Surface s) {
    vec4 map = sample_map(u_specular_map, s);  // filtered like the albedo (common/surface.glsl)
    g_specular_color = u_specular_color * map.rgb;
    g_shininess = u_shininess * map.a;
}

vec3 blinn_phong(vec3 normal, vec3 to_light, vec3 to_eye, vec3 radiance) {
    float n_dot_l = dot(normal, to_light);
    if (n_dot_l <= 0.0) {
        return vec3(0.0);
    }
    vec3 half_vector = normalize(to_light + to_eye);
    float n = max(g_shininess, 0.0);
    float lobe = (n + 8.0) / (8.0 * SPECULAR_PI) * pow(max(dot(normal, half_vector), 0.0), n);
    return g_specular_color * radiance * (lobe * n_dot_l);
}

// The response hook: the highlight of one light (add_light scales it by the light's visibility).
vec3 specular_response(Surface s, vec3 to_light, vec3 radiance) {
    return blinn_phong(s.normal, to_light, s.to_eye, radiance);
}
