// The one vertex layout every mesh uses (tessera.scene.mesh.VERTEX_FORMAT), the instance's
// matrices (tessera.gpu_scene.INSTANCE_FORMAT), and the optional
// second buffer of meshes that have a second UV set or vertex colours (EXTRA_VERTEX_FORMAT;
// unbound otherwise, when it reads as (0, 0, 0, 1)).
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_tangent;  // xyz tangent, w handedness: bitangent = w * cross(normal, tangent)
in vec2 in_uv1;      // glTF TEXCOORD_1
in vec4 in_color;    // glTF COLOR_0 (white in a second buffer that has only uv1)

// Per instance (tessera.gpu_scene: every draw is instanced, one row per placed part).
in mat4 in_model;
in mat3 in_normal_matrix;  // inverse-transpose of in_model's upper 3x3

uniform mat3 u_uv_transform;   // the material's UV map: KHR_texture_transform, then tiling
uniform int u_uv_set;          // the base colour map's UV set (0 or 1; other maps: map_uv.glsl)

vec2 material_uv() {
    vec2 uv = u_uv_set == 1 ? in_uv1 : in_uv;
    return (u_uv_transform * vec3(uv, 1.0)).xy;
}

// The UV set material_uv() does not read, as stored: maps that read the other set transform it
// themselves (common/map_uv.glsl).
vec2 other_uv() {
    return u_uv_set == 1 ? in_uv : in_uv1;
}

// The sign of the bitangent: the tangent's handedness, reversed under an instance matrix that
// mirrors (a negative scale turns the frame's handedness too).
float tangent_sign() {
    return (in_tangent.w < 0.0 ? -1.0 : 1.0) * (determinant(mat3(in_model)) < 0.0 ? -1.0 : 1.0);
}
