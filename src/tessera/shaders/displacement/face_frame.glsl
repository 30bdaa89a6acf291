// The TBN frame of one (displaced) triangle: face normal from the cross product of its edges,
// tangent and bitangent from its UV deltas, Gram-Schmidt against the normal, UV handedness kept.
// Degenerate triangles fall back to the interpolated normal instead of producing NaN.
void face_frame(vec3 p0, vec3 p1, vec3 p2, vec2 t0, vec2 t1, vec2 t2, vec3 fallback_normal,
                out vec3 normal, out vec3 tangent, out vec3 bitangent) {
    vec3 e1 = p1 - p0;
    vec3 e2 = p2 - p0;
    vec3 face = cross(e1, e2);
    normal = length(face) > 1e-12 ? normalize(face) : normalize(fallback_normal);

    vec2 d1 = t1 - t0;
    vec2 d2 = t2 - t0;
    float det = d1.x * d2.y - d2.x * d1.y;
    vec3 any_tangent = abs(normal.y) < 0.9 ? cross(vec3(0.0, 1.0, 0.0), normal) : cross(normal, vec3(0.0, 0.0, 1.0));
    vec3 t = abs(det) > 1e-12 ? (e1 * d2.y - e2 * d1.y) / det : any_tangent;
    vec3 b = abs(det) > 1e-12 ? (e2 * d1.x - e1 * d2.x) / det : cross(normal, t);
    t = t - normal * dot(normal, t);
    tangent = length(t) > 1e-12 ? normalize(t) : normalize(any_tangent);
    float handedness = dot(cross(normal, tangent), b) < 0.0 ? -1.0 : 1.0;
    bitangent = cross(normal, tangent) * handedness;
}
