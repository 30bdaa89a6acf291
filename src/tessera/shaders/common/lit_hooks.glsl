// The lit pass' hooks: the GLSL half of the technique contract (tessera/passes/technique.py).
//
// A technique names its hook functions by stage (`Technique.hooks`) and defines them in its
// `lit_files`; tessera/passes/lighting.py includes those files and generates the dispatchers
// below (`#include <techniques>` in lit.frag), calling every technique taking part in registry
// order. lit.frag runs the stages in this order:
//
//   surface   void f(inout Surface s)   where and what the fragment shows (displacement's march,
//                                       shadows' receiver lift); the normal is not yet flipped
//                                       for back faces
//   normal    void f(inout Surface s)   the shading normal (normal maps), after the back-face flip
//   (a lit debug view returns here:   vec3 f(Surface s) is the colour written)
//   material  void f(inout Surface s)   what the lights read, once per fragment (specular's k_s
//                                       and n, the sun's shadow visibility); s.albedo, s.to_eye set
//   light     vec3 f(Surface s)         the direct light of this technique's lights (the sun, point
//                                       and spot lights): each light through add_light() below
//   response  vec3 f(Surface s, vec3 to_light, vec3 radiance)
//                                       light reflected besides Lambert's, per light, unshadowed
//                                       (specular); add_light scales it by the light's visibility
//   brdf      vec3 f(Surface s, vec3 to_light, vec3 radiance, float shadow, float visibility)
//                                       a shading model's whole reflection of one light (pbr):
//                                       in the lit-pass variant of the materials it shades
//                                       (SHADING_MODEL), it replaces Lambert and the response hooks
//   ambient   vec3 f(Surface s)         ambient light (AO darkens this part only)
//   output    void f(Surface s, inout vec3 direct, inout vec3 ambient)
//                                       the final colours, in registry order (AO scales the
//                                       ambient term here; a later hook, fog, sees it scaled);
//                                       lit.frag writes direct + ambient
//
// With no light or ambient hook taking part the pass is unlit: the texture as authored, times
// the sun's shadow factor.
#include "surface.glsl"

void techniques_surface(inout Surface s);
void techniques_normal(inout Surface s);
void techniques_material(inout Surface s);
void techniques_light(Surface s, inout vec3 direct);
void techniques_response(inout vec3 sum, Surface s, vec3 to_light, vec3 radiance, float visibility);
void techniques_brdf(inout vec3 sum, Surface s, vec3 to_light, vec3 radiance, float shadow, float visibility);
void techniques_ambient(Surface s, inout vec3 ambient);
void techniques_output(Surface s, inout vec3 direct, inout vec3 ambient);

// One light's contribution to `sum`: Lambert diffuse times `shadow` (the seed's darkening where
// the light is blocked), then every response hook times `visibility` (the share of the light
// that arrives: a highlight is not darkened to 0.25, it goes). In a shading model's variant,
// its brdf hook instead (it applies `shadow` and `visibility` itself).
void add_light(inout vec3 sum, Surface s, vec3 to_light, vec3 radiance, float shadow, float visibility) {
#ifdef SHADING_MODEL
    techniques_brdf(sum, s, to_light, radiance, shadow, visibility);
#else
    sum += u_diffuse_k * radiance * lambert(s.normal, to_light) * s.albedo * shadow;
    techniques_response(sum, s, to_light, radiance, visibility);
#endif
}
