// Mesh UVs have their origin at the bottom-left (v up: OpenGL, FBX, OBJ; glTF is converted on
// load). Image files and DDS store the top row first and are uploaded as stored, so row 0 sits
// at t = 0 -- compressed blocks cannot be flipped cheaply on the CPU. The one flip is here.
vec2 image_uv(vec2 uv) {
    return vec2(uv.x, 1.0 - uv.y);
}
