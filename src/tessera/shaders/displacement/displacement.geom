#version 430 core
// Displacement, stage 4 (the thesis' geometry shader): rebuild the displaced triangle's face
// normal and TBN frame (face_frame.glsl). Normals are flat per tessellated triangle by design;
// the height-normal path is the smooth alternative (compare them in the normals view).
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

#include "displacement/face_frame.glsl"

in EvalData {
    vec3 position;
    vec3 normal;
    vec2 uv;
    float tess_level;
} e_in[];

out Fragment {
#include "fragment_fields.glsl"
} frag;

void main() {
    vec3 normal, tangent, bitangent;
    face_frame(e_in[0].position, e_in[1].position, e_in[2].position, e_in[0].uv, e_in[1].uv, e_in[2].uv,
               e_in[0].normal + e_in[1].normal + e_in[2].normal, normal, tangent, bitangent);
    for (int i = 0; i < 3; ++i) {
        frag.position = e_in[i].position;
        frag.normal = normal;
        frag.tangent = tangent;
        frag.bitangent = bitangent;
        frag.uv = e_in[i].uv;
        frag.tess_level = e_in[i].tess_level;
        frag.dpdu = tangent;
        frag.dpdv = bitangent;
        frag.shell_height = 0.0;
#ifdef VERTEX_EXTRAS
        frag.uv_other = vec2(0.0);  // displaced model parts read their base colour's UV set only
        frag.color = vec4(1.0);     // and no vertex colours (the patch stages do not carry them)
#endif
        gl_Position = gl_in[i].gl_Position;
        EmitVertex();
    }
    EndPrimitive();
}
