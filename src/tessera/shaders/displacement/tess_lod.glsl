// Per-edge tessellation levels and patch culling for the control shader.
//
// Each outer level depends only on its edge's two end points (in a symmetric way), so the two
// patches sharing an edge compute the same level and no cracks open. Policies:
//   fixed  - one level everywhere (tests)
//   seed   - the thesis' rule (its Code 1): average camera distance of the edge's two ends,
//            50 at <= 2.5 units, 30 at <= 5.0, else 15
//   screen - the edge's bounding sphere projected to the screen, divided by a target number
//            of pixels per triangle edge; a sphere (not the projected edge) so that an edge seen
//            end-on still gets the level its length deserves.
//   contour - screen's level, scaled down to 1 as the surface along the edge turns to face the
//            camera (contour_weight): only surfaces seen at a grazing angle are tessellated.
#define LOD_FIXED 0
#define LOD_SEED 1
#define LOD_SCREEN 2
#define LOD_CONTOUR 3

uniform int u_lod_policy;
uniform float u_lod_fixed;
uniform float u_lod_pixels;       // target pixels per triangle edge (screen)
uniform float u_lod_max;          // the policy's cap; the CPU chunks draws by its worst case
uniform vec3 u_lod_eye;           // whose distance/pixels count (the camera, also in shadow passes)
uniform float u_lod_proj_scale;   // pixels per world unit at distance 1 (or absolute if ortho)
uniform bool u_lod_ortho;

uniform bool u_cull_patches;      // the screen policy culls; the thesis' rule (seed) did not
uniform vec4 u_cull_planes[6];    // frustum of the pass (camera, or light for shadows)
uniform bool u_cull_backfaces;
uniform vec3 u_cull_eye;
uniform float u_cull_margin;      // the maximum displacement, so raised geometry is not culled

uniform float u_height_texels_per_unit;  // the object's height-map texel density
uniform vec2 u_contour_grazing;   // contour: |cos| of the view angle where displacement is full .. none
uniform float u_contour_hull;     // contour: |cos| below which a patch is drawn as a clipped hull (0: none)

// How much of its displacement a point of the surface gets under the contour policy: 1 where
// the camera sees the surface at a grazing angle (its silhouettes, the tops and ends of walls:
// where the height field's profile shows), 0 where it faces the camera (the march alone draws
// it there, from the shell). A function of the point and its interpolated normal only, so two
// patches sharing an edge displace it alike and no crack opens between the two methods.
float contour_weight(vec3 p, vec3 n) {
    float facing = abs(dot(normalize(n), normalize(u_lod_eye - p)));
    return 1.0 - smoothstep(u_contour_grazing.x, u_contour_grazing.y, facing);
}

// Whether a contour patch is seen edge-on at one of its corners: then it is drawn as
// `silhouette` draws every patch (a hull at the field's top, clipped by the march per pixel),
// and its silhouette is the march's instead of its coarse geometry's.
bool contour_hull_patch(vec3 p0, vec3 n0, vec3 p1, vec3 n1, vec3 p2, vec3 n2) {
    float f0 = abs(dot(normalize(n0), normalize(u_lod_eye - p0)));
    float f1 = abs(dot(normalize(n1), normalize(u_lod_eye - p1)));
    float f2 = abs(dot(normalize(n2), normalize(u_lod_eye - p2)));
    return min(f0, min(f1, f2)) < u_contour_hull;
}

// The height-map mip the evaluation shader samples: what one pixel covers at this point (like
// a fragment's automatic mip), not the patch's level. It depends only on the position, so
// both patches along a shared edge sample the same texels and no crack opens between them.
float height_mip_level(vec3 p) {
    float d = u_lod_ortho ? 1.0 : distance(p, u_lod_eye);
    return log2(max(u_height_texels_per_unit * d / max(u_lod_proj_scale, 1e-6), 1.0));
}

float seed_level(vec3 a, vec3 b) {
    float d = 0.5 * (distance(a, u_lod_eye) + distance(b, u_lod_eye));
    return d <= 2.5 ? 50.0 : (d <= 5.0 ? 30.0 : 15.0);
}

float screen_level(vec3 a, vec3 b) {
    vec3 center = 0.5 * (a + b);
    float radius = 0.5 * distance(a, b);
    float d = u_lod_ortho ? 1.0 : max(distance(center, u_lod_eye), radius);
    float diameter_pixels = 2.0 * radius * u_lod_proj_scale / max(d, 1e-4);
    return diameter_pixels / u_lod_pixels;
}

float edge_level(vec3 a, vec3 b) {
    float level = u_lod_policy == LOD_FIXED ? u_lod_fixed
                : u_lod_policy == LOD_SEED ? seed_level(a, b)
                : screen_level(a, b);
    return clamp(level, 1.0, u_lod_max);
}

// The contour policy's level of the edge a-b with normals na, nb: symmetric in its two ends.
float contour_edge_level(vec3 a, vec3 na, vec3 b, vec3 nb) {
    float grazing = max(max(contour_weight(a, na), contour_weight(b, nb)), contour_weight(0.5 * (a + b), na + nb));
    return grazing > 0.0 ? mix(1.0, edge_level(a, b), grazing) : 1.0;
}

bool outside_frustum(vec3 p0, vec3 p1, vec3 p2) {
    vec3 center = (p0 + p1 + p2) / 3.0;
    float radius = max(distance(center, p0), max(distance(center, p1), distance(center, p2))) + u_cull_margin;
    for (int i = 0; i < 6; ++i) {
        if (dot(u_cull_planes[i].xyz, center) + u_cull_planes[i].w < -radius) {
            return true;
        }
    }
    return false;
}

// A height field displaced along the normal stays inside a slab of thickness u_cull_margin
// above the base triangle; an eye below that slab sees only its back.
bool facing_away(vec3 p0, vec3 p1, vec3 p2) {
    vec3 n = cross(p1 - p0, p2 - p0);
    float len = length(n);
    if (len < 1e-12) {
        return false;
    }
    return dot(n / len, u_cull_eye - p0) < -u_cull_margin;
}

bool patch_culled(vec3 p0, vec3 p1, vec3 p2) {
    return u_cull_patches && (outside_frustum(p0, p1, p2) || (u_cull_backfaces && facing_away(p0, p1, p2)));
}
