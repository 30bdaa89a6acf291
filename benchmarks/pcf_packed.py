"""The sun's 16 PCF compares from fewer texture operations (issue 16, fifth session;
benchmarks/README.md): four texelFetch of an RGBA32F map holding each texel's 2x2 block (a
pre-gathered copy), or two texelFetch of an RGBA32UI copy holding eight 16-bit depths a texel,
against shadow/pcf.glsl's four textureGather(sampler2DShadow). The copies are dummies bound on
unit 15: their content does not change the cost, and the access pattern is the real one -- what
such a map would save, measured before building it.

    .venv/bin/python benchmarks/pcf_packed.py --size 1280x720 --views 4 --rounds 6 --clock cpu
"""
import sys
sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
import breakdown as bd

BODY_OLD = """    vec4 low_low = textureGather(map, (i + vec2(0.0, 0.0)) / size, depth);
    vec4 high_low = textureGather(map, (i + vec2(2.0, 0.0)) / size, depth);
    vec4 low_high = textureGather(map, (i + vec2(0.0, 2.0)) / size, depth);
    vec4 high_high = textureGather(map, (i + vec2(2.0, 2.0)) / size, depth);
    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);"""
BODY_NEW = """    ivec2 c = ivec2(i) - 1;
    vec4 low_low = step(vec4(depth), texelFetch(u_packed, c, 0));
    vec4 high_low = step(vec4(depth), texelFetch(u_packed, c + ivec2(2, 0), 0));
    vec4 low_high = step(vec4(depth), texelFetch(u_packed, c + ivec2(0, 2), 0));
    vec4 high_high = step(vec4(depth), texelFetch(u_packed, c + ivec2(2, 2), 0));
    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);"""
BODY_NEW16 = BODY_NEW.replace("u_packed", "u_packed16")
HEAD = "float pcf_3x3(sampler2DShadow map, vec2 uv, float depth) {"
PACKED = {"shadow/pcf.glsl": [(BODY_OLD, BODY_NEW), (HEAD, "layout(binding = 15) uniform sampler2D u_packed;\n" + HEAD)]}
PACKED16 = {"shadow/pcf.glsl": [(BODY_OLD, BODY_NEW16), (HEAD, "layout(binding = 15) uniform sampler2D u_packed16;\n" + HEAD)]}

state = {}
def packed_texture(dtype):
    def tweak(renderer):
        import numpy as np
        key = dtype
        if key not in state:
            tex = renderer.ctx.texture((2048, 2048), 4, np.full((2048, 2048, 4), 1.0, np.float32).astype(np.float32 if dtype == "f4" else np.float16).tobytes(), dtype=dtype)
            tex.filter = (0x2600, 0x2600)
            state[key] = tex
        # bound right before each frame: other units are left alone, 15 is free
        real = renderer.render
        def render(*a, **k):
            state[key].use(15)
            return real(*a, **k)
        renderer.render = render
    return tweak

BODY_U32 = """    ivec2 c = ivec2(i) - 1;
    uvec4 lo = texelFetch(u_packed_u, ivec2(c.x, c.y >> 1), 0);      // rows c.y, c.y+1: 4 texels x 2 rows, 16 bits each
    uvec4 hi = texelFetch(u_packed_u, ivec2(c.x, (c.y >> 1) + 1), 0); // rows c.y+2, c.y+3
    float d16 = depth * 65535.0;
    vec4 low_low = step(vec4(d16), vec4(lo.x & 0xffffu, lo.x >> 16, lo.y & 0xffffu, lo.y >> 16));
    vec4 high_low = step(vec4(d16), vec4(lo.z & 0xffffu, lo.z >> 16, lo.w & 0xffffu, lo.w >> 16));
    vec4 low_high = step(vec4(d16), vec4(hi.x & 0xffffu, hi.x >> 16, hi.y & 0xffffu, hi.y >> 16));
    vec4 high_high = step(vec4(d16), vec4(hi.z & 0xffffu, hi.z >> 16, hi.w & 0xffffu, hi.w >> 16));
    return pcf_3x3_weighted(low_low, high_low, low_high, high_high, f);"""
PACKED_U32 = {"shadow/pcf.glsl": [(BODY_OLD, BODY_U32), (HEAD, "layout(binding = 15) uniform usampler2D u_packed_u;\n" + HEAD)]}


def packed_u32(renderer):
    import numpy as np
    if "u4" not in state:
        tex = renderer.ctx.texture((2048, 1024), 4, np.full((1024, 2048, 4), 0xffffffff, np.uint32).tobytes(), dtype="u4")
        tex.filter = (0x2600, 0x2600)
        state["u4"] = tex
    real = renderer.render
    def render(*a, **k):
        state["u4"].use(15)
        return real(*a, **k)
    renderer.render = render


sets = {"packed": [
    bd.Variant("lighting+shadows+normalmap (4 gathers)", bd.LSN),
    bd.Variant("  4 texelFetch of a pre-gathered RGBA32F copy", bd.LSN, edits=PACKED, tweak=packed_texture("f4")),
    bd.Variant("  4 texelFetch of a pre-gathered RGBA16F copy", bd.LSN, edits=PACKED16, tweak=packed_texture("f2")),
    bd.Variant("  sun lookup -> 1.0", bd.LSN, edits=bd.SUN_LOOKUP_OFF),
    bd.Variant("  2 texelFetch of an RGBA32UI copy (8 16-bit depths a texel)", bd.LSN, edits=PACKED_U32, tweak=packed_u32),
]}
bd.variant_sets = lambda: sets
sys.exit(bd.main(["--set", "packed"] + sys.argv[1:]))
