// The one vertex layout every mesh uses (tessera.scene.mesh.VERTEX_FORMAT).
in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_tangent;  // xyz tangent, w handedness: bitangent = w * cross(normal, tangent)

uniform mat4 u_model;
uniform mat3 u_normal_matrix;  // inverse-transpose of u_model's upper 3x3
uniform vec2 u_tiling;         // material UV tiling
