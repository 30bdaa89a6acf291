// Per-pass camera: the eye that looks (the viewer's camera, or the light for shadow passes).
uniform mat4 u_view_proj;
uniform vec3 u_eye;
