// The one vertex layout every mesh uses (tessera.scene.mesh.VERTEX_FORMAT), and the optional
// second buffer of meshes that have a second UV set or vertex colours (EXTRA_VERTEX_FORMAT;
// unbound otherwise, when it reads as (0, 0, 0, 1)).
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_tangent;  // xyz tangent, w handedness: bitangent = w * cross(normal, tangent)
in vec2 in_uv1;      // glTF TEXCOORD_1

uniform mat4 u_model;
uniform mat3 u_normal_matrix;  // inverse-transpose of u_model's upper 3x3
uniform mat3 u_uv_transform;   // the material's UV map: KHR_texture_transform, then tiling
uniform int u_uv_set;          // the UV set the material's maps read (0 or 1)

vec2 material_uv() {
    vec2 uv = u_uv_set == 1 ? in_uv1 : in_uv;
    return (u_uv_transform * vec3(uv, 1.0)).xy;
}
