#version 430 core
// Displacement, stage 2: one outer level per edge from that edge alone, inner = max(outer),
// patches outside the pass frustum (or facing away) culled by giving them level 0.
layout(vertices = 3) out;

#include "tess_lod.glsl"

in VertexData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    vec4 tangent;
} v_in[];

out ControlData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    vec4 tangent;
} c_out[];

patch out vec3 p_dpdu;          // base surface derivatives by UV, for height-derivative normals
patch out vec3 p_dpdv;
#if defined(SILHOUETTE) || defined(CONTOUR)
patch out float p_walls;        // 1: an edge lies on the part's open UV border (displacement.tese)
patch out float p_hull;         // 1: drawn as a hull (SILHOUETTE: every patch; CONTOUR: the edge-on ones)
uniform vec4 u_uv_domain;       // the part's open UV borders (umin, vmin, umax, vmax): passes/parallax.py
uniform float u_uv_domain_tolerance;  // how near a vertex lies to a border to be on it

// Which open borders a UV lies on, one bit per side (umin, vmin, umax, vmax).
int border_sides(vec2 uv) {
    float e = u_uv_domain_tolerance;
    return (uv.x <= u_uv_domain.x + e ? 1 : 0) | (uv.y <= u_uv_domain.y + e ? 2 : 0)
         | (uv.x >= u_uv_domain.z - e ? 4 : 0) | (uv.y >= u_uv_domain.w - e ? 8 : 0);
}
#endif

// World-space derivatives of the (flat) patch by its UVs, from the edge and UV deltas.
void uv_derivatives(out vec3 dpdu, out vec3 dpdv) {
    vec3 e1 = v_in[1].position - v_in[0].position;
    vec3 e2 = v_in[2].position - v_in[0].position;
    vec2 d1 = v_in[1].uv - v_in[0].uv;
    vec2 d2 = v_in[2].uv - v_in[0].uv;
    float det = d1.x * d2.y - d2.x * d1.y;
    if (abs(det) < 1e-12) {
        dpdu = v_in[0].tangent.xyz;
        dpdv = cross(v_in[0].normal, v_in[0].tangent.xyz) * v_in[0].tangent.w;
        return;
    }
    dpdu = (e1 * d2.y - e2 * d1.y) / det;
    dpdv = (e2 * d1.x - e1 * d2.x) / det;
}

void main() {
    c_out[gl_InvocationID].position = v_in[gl_InvocationID].position;
    c_out[gl_InvocationID].normal = v_in[gl_InvocationID].normal;
    c_out[gl_InvocationID].uv = v_in[gl_InvocationID].uv;
    c_out[gl_InvocationID].tangent = v_in[gl_InvocationID].tangent;
    if (gl_InvocationID != 0) {
        return;
    }
    vec3 p0 = v_in[0].position, p1 = v_in[1].position, p2 = v_in[2].position;
    if (patch_culled(p0, p1, p2)) {
        gl_TessLevelOuter[0] = gl_TessLevelOuter[1] = gl_TessLevelOuter[2] = 0.0;
        gl_TessLevelInner[0] = 0.0;
        return;
    }
    // Outer level i belongs to the edge opposite vertex i.
#ifdef CONTOUR
    vec3 n0 = v_in[0].normal, n1 = v_in[1].normal, n2 = v_in[2].normal;
    float e0 = contour_edge_level(p1, n1, p2, n2);
    float e1 = contour_edge_level(p2, n2, p0, n0);
    float e2 = contour_edge_level(p0, n0, p1, n1);
#else
    float e0 = edge_level(p1, p2);
    float e1 = edge_level(p2, p0);
    float e2 = edge_level(p0, p1);
#endif
    float inner = max(e0, max(e1, e2));
#if defined(SILHOUETTE) || defined(CONTOUR)
    // An edge whose two ends lie on one open border is the surface's end (a diagonal from one
    // border to another is not): a hull patch there gets walls.
    int s0 = border_sides(v_in[0].uv), s1 = border_sides(v_in[1].uv), s2 = border_sides(v_in[2].uv);
    p_walls = ((s0 & s1) | (s1 & s2) | (s2 & s0)) != 0 ? 1.0 : 0.0;
#ifdef SILHOUETTE
    p_hull = 1.0;
#else
    p_hull = contour_hull_patch(p0, n0, p1, n1, p2, n2) ? 1.0 : 0.0;
    p_walls = p_hull;  // walls on every edge: its neighbours may be contour's lower, displaced patches
#endif
    if (p_hull > 0.5) {
        e0 = e1 = e2 = 1.0;
        inner = p_walls > 0.5 ? 3.0 : 1.0;
    }
#endif
    gl_TessLevelOuter[0] = e0;
    gl_TessLevelOuter[1] = e1;
    gl_TessLevelOuter[2] = e2;
    gl_TessLevelInner[0] = inner;
    uv_derivatives(p_dpdu, p_dpdv);
}
