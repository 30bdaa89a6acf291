// The metallic-roughness BRDF of glTF 2.0 (the specification's Appendix B) for the sun, point and
// spot lights, with every map of the material (tessera/passes/pbr.py says which materials):
//
//   f = mix(dielectric, metal, metallic)
//   dielectric = (1 - F_d) * base / pi + F_d * Vis * D      F_d = 0.04 + 0.96 (1 - V.H)^5
//   metal      = F_m * Vis * D                              F_m = base + (1 - base) (1 - V.H)^5
//   D   = a^2 / (pi ((N.H)^2 (a^2 - 1) + 1)^2)              (Trowbridge-Reitz / GGX, a = roughness^2)
//   Vis = 1 / (2 (N.V sqrt(a^2 + (1 - a^2)(N.L)^2) + N.L sqrt(a^2 + (1 - a^2)(N.V)^2)))
//                                                           (height-correlated Smith, G / (4 N.L N.V))
//
// Light units: tessera's light intensity I is what a white Lambertian facing the light shows
// (the thesis' k_d I N.L), so the irradiance is pi I and a light reflects f * pi * I * N.L. A
// model thus has the same brightness with pbr on and off, and under the thesis' light.
// The diffuse part is darkened by the light's shadow factor (the seed's 0.25 stands for bounced
// light), the specular part goes with the share of the light that arrives, as in specular.glsl.
//
// Ambient light (a uniform sky of radiance I_a, no image-based light yet) reflects what such
// a sky would: the diffuse albedo plus the Fresnel reflectance at normal incidence, times the
// occlusion map (which darkens ambient light only). Emission is added last, untouched by light,
// shadows and AO.
#include "image_uv.glsl"
#include "map_uv.glsl"

uniform float u_pbr_metallic;            // metallicFactor
uniform float u_pbr_roughness;           // roughnessFactor (perceptual)
uniform sampler2D u_pbr_metallic_roughness_map;  // G: roughness, B: metalness (white without one)
uniform mat3 u_pbr_metallic_roughness_uv;
uniform bool u_pbr_metallic_roughness_uv_other;
uniform sampler2D u_pbr_occlusion_map;   // R: ambient occlusion (white without one)
uniform mat3 u_pbr_occlusion_uv;
uniform bool u_pbr_occlusion_uv_other;
uniform float u_pbr_occlusion_strength;
uniform sampler2D u_pbr_emissive_map;    // emitted colour, sRGB-decoded in the linear pipeline
uniform mat3 u_pbr_emissive_uv;
uniform bool u_pbr_emissive_uv_other;
uniform vec3 u_pbr_emissive;             // emissiveFactor x KHR_materials_emissive_strength
uniform bool u_pbr_metallic_roughness_mapped;  // the material has the map (else its factor alone:
uniform bool u_pbr_occlusion_mapped;           // llvmpipe pays for every lookup, even of a 1x1
uniform bool u_pbr_emissive_mapped;            // stand-in, ~10 % of the pass each)

const float PBR_PI = 3.14159265358979;
const float PBR_DIELECTRIC_F0 = 0.04;   // glTF's dielectric: an index of refraction of 1.5
const float PBR_MIN_ALPHA = 0.002;      // a = 0 is a mirror the formulas cannot evaluate (the spec's note)

// This fragment's material, set once by pbr_material() for every light.
float g_pbr_metallic = 0.0;
float g_pbr_alpha = 1.0;
vec3 g_pbr_emitted = vec3(0.0);

float pbr_distribution(float n_dot_h, float alpha) {
    float a2 = alpha * alpha;
    float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    return a2 / (PBR_PI * d * d);
}

float pbr_visibility(float n_dot_l, float n_dot_v, float alpha) {
    float a2 = alpha * alpha;
    float to_light = n_dot_v * sqrt(a2 + (1.0 - a2) * n_dot_l * n_dot_l);
    float to_eye = n_dot_l * sqrt(a2 + (1.0 - a2) * n_dot_v * n_dot_v);
    return 0.5 / (to_light + to_eye);  // > 0: n_dot_l > 0 and alpha > 0
}

// The material hook: metalness and roughness (factor x map), the ambient reflectance with its
// occlusion, and the emission.
void pbr_material(inout Surface s) {
    vec4 mr = u_pbr_metallic_roughness_mapped ? sample_map_uv(u_pbr_metallic_roughness_map, s,
        u_pbr_metallic_roughness_uv, u_pbr_metallic_roughness_uv_other) : vec4(1.0);
    g_pbr_metallic = clamp(u_pbr_metallic * mr.b, 0.0, 1.0);
    float roughness = clamp(u_pbr_roughness * mr.g, 0.0, 1.0);
    g_pbr_alpha = max(roughness * roughness, PBR_MIN_ALPHA);
    float occlusion = 1.0;
    if (u_pbr_occlusion_mapped) {
        occlusion = sample_map_uv(u_pbr_occlusion_map, s, u_pbr_occlusion_uv, u_pbr_occlusion_uv_other).r;
        occlusion = 1.0 + u_pbr_occlusion_strength * (occlusion - 1.0);
    }
    vec3 f0 = mix(vec3(PBR_DIELECTRIC_F0), s.albedo, g_pbr_metallic);
    s.ambient_reflectance = ((1.0 - g_pbr_metallic) * (1.0 - PBR_DIELECTRIC_F0) * s.albedo + f0) * occlusion;
    g_pbr_emitted = u_pbr_emissive;
    if (u_pbr_emissive_mapped) {
        g_pbr_emitted *= sample_map_uv(u_pbr_emissive_map, s, u_pbr_emissive_uv, u_pbr_emissive_uv_other).rgb;
    }
}

// The brdf hook: one light's reflection (add_light calls it in this technique's variant).
vec3 pbr_brdf(Surface s, vec3 to_light, vec3 radiance, float shadow, float visibility) {
    float n_dot_l = dot(s.normal, to_light);
    if (n_dot_l <= 0.0) {
        return vec3(0.0);
    }
    n_dot_l = min(n_dot_l, 1.0);
    float n_dot_v = clamp(dot(s.normal, s.to_eye), 0.0, 1.0);
    vec3 sum = to_light + s.to_eye;
    vec3 half_vector = dot(sum, sum) > 1e-12 ? normalize(sum) : s.normal;
    float n_dot_h = clamp(dot(s.normal, half_vector), 0.0, 1.0);
    float fresnel_w = pow(1.0 - clamp(dot(s.to_eye, half_vector), 0.0, 1.0), 5.0);
    float dielectric_fresnel = PBR_DIELECTRIC_F0 + (1.0 - PBR_DIELECTRIC_F0) * fresnel_w;
    vec3 metal_fresnel = s.albedo + (1.0 - s.albedo) * fresnel_w;
    float microfacet = pbr_visibility(n_dot_l, n_dot_v, g_pbr_alpha) * pbr_distribution(n_dot_h, g_pbr_alpha);
    float metallic = g_pbr_metallic;
    vec3 diffuse = (1.0 - metallic) * (1.0 - dielectric_fresnel) * s.albedo / PBR_PI;
    vec3 specular = ((1.0 - metallic) * dielectric_fresnel + metallic * metal_fresnel) * microfacet;
    return (diffuse * shadow + specular * visibility) * (PBR_PI * n_dot_l) * radiance;
}

// The output hook: emitted light, which nothing darkens.
void pbr_output(Surface s, inout vec3 direct, inout vec3 ambient) {
    direct += g_pbr_emitted;
}
