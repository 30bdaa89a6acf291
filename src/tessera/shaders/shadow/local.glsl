// Shared by the spot (perspective) and point (cube) shadow lookups: the depth a perspective
// projection with planes (near, far) stores for a point at view distance z, in [0, 1], and the
// bias, applied to that distance before the conversion so one setting means the same at every
// range: a fraction (u_shadow_bias x 4) of the distance, grown at grazing angles as the sun's is.
#include "shadow/params.glsl"

float perspective_depth01(float z, float near_plane, float far_plane) {
    float ndc = (far_plane + near_plane) / (far_plane - near_plane)
              - 2.0 * far_plane * near_plane / ((far_plane - near_plane) * max(z, 1e-4));
    return ndc * 0.5 + 0.5;
}

float biased_distance(float z, vec3 normal, vec3 to_light) {
    float cos_theta = clamp(dot(normal, to_light), 0.05, 1.0);
    float slope = clamp(sqrt(1.0 - cos_theta * cos_theta) / cos_theta, 1.0, 4.0);
    return z * (1.0 - 4.0 * u_shadow_bias * slope);
}
