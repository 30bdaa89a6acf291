#version 430 core
// Displacement, stage 3: interpolate the patch at the generated point and push it along the
// normal by height x displacement factor. Three outputs, by variant:
//   SHADOW_PASS  - depth only
//   GS_NORMALS   - to the geometry shader, which rebuilds face normals and the TBN frame
//   (otherwise)  - straight to lit.frag, which derives normals from the height map
// CONTOUR (with PARALLAX): each point displaced by its contour_weight's share of the height
// map's difference from its mean -- fully at grazing angles, not at all (the parallax shell)
// facing the camera -- and lit.frag marches from there.
// SILHOUETTE (with PARALLAX): the patch's slab drawn as a hull lit.frag marches inside and clips:
// its top at the field's highest point (nothing of the surface rises above it) and, where the
// patch has an edge on its part's open UV border (p_walls, the control shader), walls from the
// base up to the top on its three edges: a ray into the slab through its side (a box's top
// seen edge-on from inside the slab) crosses the wall. The control shader asks then for inner
// level 3 at outer level 1: three corners (the walls' feet) and an inner triangle whose points
// go to the corners they lie nearest, at the top -- 7 triangles, the walls' 6 of no UV area.
layout(triangles, equal_spacing, ccw) in;

#include "camera.glsl"
#include "tess_lod.glsl"
#include "image_uv.glsl"

in ControlData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    vec4 tangent;
} c_in[];

patch in vec3 p_dpdu;
patch in vec3 p_dpdv;
#if defined(SILHOUETTE) || defined(CONTOUR)
patch in float p_walls;  // 1: the patch is drawn with walls (an edge on an open border)
patch in float p_hull;   // 1: drawn as a hull (SILHOUETTE: every patch; CONTOUR: the edge-on ones)
#endif

uniform sampler2D u_height_map;
uniform float u_displacement;
#ifdef CONTOUR
uniform float u_parallax_shell;  // the height map's mean as a height in the slab (gpu_scene.parallax_shell_uniforms)
#endif
#if defined(SILHOUETTE) || defined(CONTOUR)
uniform float u_parallax_top;        // the field's highest point in the slab, 0..1 (the same)
#endif

#if defined(SHADOW_PASS)
#elif defined(GS_NORMALS)
out EvalData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    float tess_level;
} e_out;
#else
out Fragment {
#include "fragment_fields.glsl"
} frag;
#endif

void main() {
    // `precise` forbids fused multiply-adds whose rounding would depend on the vertex order:
    // two patches sharing an edge then compute bit-identical points, heights and normals there,
    // and no pinholes open along the seam.
    vec3 b = gl_TessCoord;
#if defined(SILHOUETTE) || defined(CONTOUR)
    bool hull = p_hull > 0.5;
    bool foot = hull && p_walls > 0.5 && min(b.x, min(b.y, b.z)) == 0.0;  // a corner of the patch: a wall's foot
    if (hull && min(b.x, min(b.y, b.z)) > 0.0) {
        b = b.x >= max(b.y, b.z) ? vec3(1.0, 0.0, 0.0) : (b.y >= b.z ? vec3(0.0, 1.0, 0.0) : vec3(0.0, 0.0, 1.0));
    }
#endif
    precise vec3 position = b.x * c_in[0].position + b.y * c_in[1].position + b.z * c_in[2].position;
    precise vec3 normal_sum = b.x * c_in[0].normal + b.y * c_in[1].normal + b.z * c_in[2].normal;
    precise vec2 uv = b.x * c_in[0].uv + b.y * c_in[1].uv + b.z * c_in[2].uv;
    vec3 normal = normalize(normal_sum);

    float height = textureLod(u_height_map, image_uv(uv), height_mip_level(position)).r;
#ifdef CONTOUR
    float mean = u_displacement < 0.0 ? 1.0 - u_parallax_shell : u_parallax_shell;
    height = mix(mean, height, contour_weight(position, normal_sum));
#endif
#if defined(SILHOUETTE) || defined(CONTOUR)
    // the slab's top, or its bottom at a wall's foot (map value 0, or 1 under a negative displacement)
    float hull_height = foot ? (u_displacement < 0.0 ? 1.0 : 0.0) : (u_displacement < 0.0 ? 1.0 - u_parallax_top : u_parallax_top);
    height = hull ? hull_height : height;
#endif
    position += normal * (height * u_displacement);
    gl_Position = u_view_proj * vec4(position, 1.0);

#if defined(SHADOW_PASS)
#elif defined(GS_NORMALS)
    e_out.position = position;
    e_out.normal = normal;
    e_out.uv = uv;
    e_out.tess_level = gl_TessLevelInner[0];
#else
    vec4 tangent = b.x * c_in[0].tangent + b.y * c_in[1].tangent + b.z * c_in[2].tangent;
    frag.position = position;
    frag.normal = normal;
    frag.tangent = normalize(tangent.xyz);
    frag.bitangent = cross(normal, frag.tangent) * (tangent.w < 0.0 ? -1.0 : 1.0);
    frag.uv = uv;
    frag.tess_level = gl_TessLevelInner[0];
    frag.dpdu = p_dpdu;
    frag.dpdv = p_dpdv;
#if defined(CONTOUR) || defined(SILHOUETTE)
    frag.shell_height = u_displacement < 0.0 ? 1.0 - height : height;  // the march's heights run down from the slab's top
#ifdef CONTOUR
    frag.shell_height += hull ? 2.0 : 0.0;  // marks the hull's points for lit.glsl
#endif
#else
    frag.shell_height = 0.0;
#endif
#ifdef VERTEX_EXTRAS
    frag.uv_other = vec2(0.0);  // displaced model parts read their base colour's UV set only
    frag.color = vec4(1.0);     // and no vertex colours (the patch stages do not carry them)
#endif
#endif
}
