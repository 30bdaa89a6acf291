"""Texture upload on a real GL (llvmpipe in CI): compressed levels reach the GPU compressed and
decode to what the file holds, every level is there, and sampling sees the right channels.

What the GPU decodes is compared with a reference: for the real BC2/BC5 files a small decoder
written here from the S3TC/RGTC specifications, for the files write_dds makes the source image.
"""

from __future__ import annotations

import dataclasses
import struct
from types import SimpleNamespace

import moderngl
import numpy as np
import pytest
from PIL import Image

from tessera.assets.dds import FORMATS, WRITABLE, load_dds, parse_dds, write_dds
from tessera.assets.images import mip_chain
from tessera.errors import TesseraError
from tessera.gl.textures import OwnedTexture, load_texture, upload_dds

GL_TEXTURE_2D = 0x0DE1
GL_TEXTURE_BINDING_2D = 0x8069
GL_TEXTURE0 = 0x84C0
GL_TEXTURE_WIDTH = 0x1000
GL_TEXTURE_HEIGHT = 0x1001
GL_TEXTURE_INTERNAL_FORMAT = 0x1003
GL_TEXTURE_COMPRESSED = 0x86A1
GL_TEXTURE_COMPRESSED_IMAGE_SIZE = 0x86A0
GL_PACK_ALIGNMENT = 0x0D05
GL_RGBA = 0x1908
GL_RED = 0x1903
GL_UNSIGNED_BYTE = 0x1401
GL_UNSIGNED_SHORT = 0x1403
GL_FLOAT = 0x1406


# ---- GL helpers -------------------------------------------------------------------------------

def level_parameter(gl, texture, level, name):
    GL = gl.GL
    previous = int(GL.glGetIntegerv(GL_TEXTURE_BINDING_2D))
    GL.glBindTexture(GL_TEXTURE_2D, texture.glo)
    value = GL.glGetTexLevelParameteriv(GL_TEXTURE_2D, level, name)
    GL.glBindTexture(GL_TEXTURE_2D, previous)
    return int(np.asarray(value).reshape(-1)[0])


def get_tex_image(gl, texture, level, width, height, fmt=GL_RGBA, type_=GL_UNSIGNED_BYTE, channels=4,
                  dtype=np.uint8):
    """glGetTexImage: the stored texels (decoded by the driver for compressed formats)."""
    GL = gl.GL
    out = np.zeros((height, width, channels), dtype)
    previous = int(GL.glGetIntegerv(GL_TEXTURE_BINDING_2D))
    GL.glBindTexture(GL_TEXTURE_2D, texture.glo)
    GL.glPixelStorei(GL_PACK_ALIGNMENT, 1)
    GL.glGetTexImage(GL_TEXTURE_2D, level, fmt, type_, out)
    GL.glBindTexture(GL_TEXTURE_2D, previous)
    return out


_FETCH_VS = """#version 430
in vec2 position;
void main() { gl_Position = vec4(position, 0.0, 1.0); }
"""
_FETCH_FS = """#version 430
uniform sampler2D tex;
uniform int level;
out vec4 color;
void main() { color = texelFetch(tex, ivec2(gl_FragCoord.xy), level); }
"""


@pytest.fixture(scope="module")
def sampler(gl):
    """Render one texel per pixel through a sampler (so swizzles apply), framebuffer row y =
    texel row y, i.e. the file's row order."""
    ctx = gl.ctx
    program = ctx.program(vertex_shader=_FETCH_VS, fragment_shader=_FETCH_FS)
    quad = ctx.buffer(np.array([-1, -1, 1, -1, -1, 1, 1, 1], np.float32).tobytes())
    vao = ctx.vertex_array(program, [(quad, "2f", "position")])

    framebuffers = {}

    def sample(texture, level, width, height):
        if (width, height) not in framebuffers:
            framebuffers[width, height] = ctx.simple_framebuffer((width, height), components=4)
        fbo = framebuffers[width, height]
        fbo.use()
        ctx.enable_only(moderngl.NOTHING)  # this draw's own state: no depth test left over from a renderer
        texture.use(0)
        program["tex"] = 0
        program["level"] = level
        vao.render(moderngl.TRIANGLE_STRIP)
        return np.frombuffer(fbo.read(components=4), np.uint8).reshape(height, width, 4)

    yield sample
    from tessera.gl.targets import unbind_framebuffers

    unbind_framebuffers(ctx)  # a bound framebuffer must not be deleted (moderngl re-binds it later)
    for fbo in framebuffers.values():
        fbo.release()
    vao.release()
    quad.release()
    program.release()


# ---- reference block decoders (S3TC / RGTC specifications) ------------------------------------

def _blocks(data, block_bytes):
    return np.frombuffer(data, np.uint8).reshape(-1, block_bytes)


def _assemble(texels, width, height):
    """(N, 16, C) blocks in row-major block order -> (height, width, C) image."""
    bw, bh = (width + 3) // 4, (height + 3) // 4
    image = texels.reshape(bh, bw, 4, 4, -1).transpose(0, 2, 1, 3, 4).reshape(bh * 4, bw * 4, -1)
    return image[:height, :width]


def _little(blocks, start, count):
    value = np.zeros(len(blocks), np.uint64)
    for k in range(count):
        value |= blocks[:, start + k].astype(np.uint64) << np.uint64(8 * k)
    return value


def decode_colour_4(blocks):
    """S3TC colour block in four-colour mode (as in BC2/BC3): (N, 16, 3) floats."""
    def expand(c):
        r, g, b = (c >> 11) & 31, (c >> 5) & 63, c & 31
        return np.stack([(r << 3) | (r >> 2), (g << 2) | (g >> 4), (b << 3) | (b >> 2)], -1).astype(float)
    p0, p1 = expand(_little(blocks, 0, 2)), expand(_little(blocks, 2, 2))
    palette = np.stack([p0, p1, (2 * p0 + p1) / 3, (p0 + 2 * p1) / 3], axis=1)
    shifts = np.arange(16, dtype=np.uint64) * np.uint64(2)
    index = ((_little(blocks, 4, 4)[:, None] >> shifts) & np.uint64(3)).astype(int)
    return palette[np.arange(len(blocks))[:, None], index]


def decode_rgtc_channel(blocks):
    """BC4 unsigned block: (N, 16) floats."""
    r0, r1 = blocks[:, 0].astype(float), blocks[:, 1].astype(float)
    eight = [r0, r1] + [((7 - k) * r0 + k * r1) / 7 for k in range(1, 7)]
    six = [r0, r1] + [((5 - k) * r0 + k * r1) / 5 for k in range(1, 5)] + [0 * r0, 0 * r0 + 255]
    palette = np.where((r0 > r1)[:, None], np.stack(eight, 1), np.stack(six, 1))
    shifts = np.arange(16, dtype=np.uint64) * np.uint64(3)
    index = ((_little(blocks, 2, 6)[:, None] >> shifts) & np.uint64(7)).astype(int)
    return palette[np.arange(len(blocks))[:, None], index]


def reference_bc2(data, width, height):
    blocks = _blocks(data, 16)
    shifts = np.arange(16, dtype=np.uint64) * np.uint64(4)
    alpha = ((_little(blocks, 0, 8)[:, None] >> shifts) & np.uint64(15)).astype(float) * 17
    texels = np.concatenate([decode_colour_4(blocks[:, 8:]), alpha[..., None]], axis=2)
    return _assemble(texels, width, height)


def reference_bc5(data, width, height):
    blocks = _blocks(data, 16)
    red, green = decode_rgtc_channel(blocks[:, :8]), decode_rgtc_channel(blocks[:, 8:])
    texels = np.stack([red, green, np.zeros_like(red), np.full_like(red, 255)], axis=2)
    return _assemble(texels, width, height)


# ---- the real files ---------------------------------------------------------------------------

def assert_levels(gl, texture, tex):
    for level in range(tex.mip_count):
        assert (level_parameter(gl, texture, level, GL_TEXTURE_WIDTH),
                level_parameter(gl, texture, level, GL_TEXTURE_HEIGHT)) == tex.level_size(level)
    assert level_parameter(gl, texture, tex.mip_count, GL_TEXTURE_WIDTH) == 0  # nothing past the chain


@pytest.mark.parametrize("name, reference", [("fieldstone-rgba.dds", reference_bc2),
                                             ("fieldstone-n.dds", reference_bc5)])
def test_real_block_compressed_files_decode_like_the_reference(gl, no_gl_errors, testdata, name, reference):
    tex = load_dds(testdata / "dds" / name)
    texture = upload_dds(gl, tex)
    try:
        assert isinstance(texture, OwnedTexture) and texture.size == (tex.width, tex.height)
        assert_levels(gl, texture, tex)
        for level in (0, 3, tex.mip_count - 1):
            # Stored compressed, in the file's own format and byte count: not decoded on the CPU.
            assert level_parameter(gl, texture, level, GL_TEXTURE_COMPRESSED) == 1
            assert level_parameter(gl, texture, level, GL_TEXTURE_INTERNAL_FORMAT) == \
                tex.pixel_format.gl_internal_format
            assert level_parameter(gl, texture, level, GL_TEXTURE_COMPRESSED_IMAGE_SIZE) == \
                len(tex.levels[0][level])
            width, height = tex.level_size(level)
            decoded = get_tex_image(gl, texture, level, width, height).astype(int)
            expected = np.round(reference(tex.levels[0][level], width, height)).astype(int)
            difference = np.abs(decoded - expected)
            assert difference.max() <= 3 and difference.mean() < 0.5, (level, difference.max())
        assert texture.label == name
    finally:
        texture.release()


@pytest.mark.parametrize("name", ["texture_compression_rgba8.dds", "pf_uv_filtering_test.dds"])
def test_real_uncompressed_files_read_back_exactly(gl, no_gl_errors, testdata, sampler, name):
    tex = load_dds(testdata / "dds" / name)
    texture = load_texture(gl, testdata / "dds" / name)
    try:
        expected = np.frombuffer(tex.levels[0][0], np.uint8).reshape(tex.height, tex.width, 4)
        np.testing.assert_array_equal(get_tex_image(gl, texture, 0, tex.width, tex.height), expected)
        np.testing.assert_array_equal(sampler(texture, 0, tex.width, tex.height), expected)
        assert_levels(gl, texture, tex)
    finally:
        texture.release()


def test_astc_file_is_refused_by_name(gl, testdata):
    with pytest.raises(TesseraError, match="ASTC 4x4"):
        load_texture(gl, testdata / "dds" / "texture_compression_astc_4x4.dds")


# ---- what write_dds makes ---------------------------------------------------------------------

def smooth_image(height, width):
    """Colours on one line per block (all RGB channels follow one smooth field), the kind of
    content block compression is made for; alpha follows a second field."""
    y, x = np.mgrid[0:height, 0:width]
    field = 0.5 + 0.35 * np.sin(x / 10.0 + 0.3) * np.cos(y / 13.0) + 0.1 * x / width
    planes = [field, 0.1 + 0.7 * field, 0.05 + 0.5 * field, 0.3 + 0.6 * y / height]
    return np.round(np.stack(planes, axis=2) * 255).astype(np.uint8)


# Mean absolute error (of 255) allowed at level 0 against the source, per format, with margin
# over what llvmpipe gives (etcpak's BC1/BC3 colour is a fast encoder with 5:6:5 endpoints; BC7
# and the RGTC channels keep more precision). Smaller levels hold higher-frequency content, so
# level L may be off by (1 + L) times as much; the average colour stays within MEAN_GAP.
DECODE_TOLERANCE = {"BC1": 3.0, "BC3": 3.0, "BC7": 1.5, "BC4": 1.5, "BC5": 1.5,
                    "RGBA8": 0.0, "RG8": 0.0, "R8": 0.0}
MEAN_GAP = 2.5
# What the sampler returns for channels a format does not store.
CHANNELS = {"BC1": 3, "BC3": 4, "BC7": 4, "BC4": 1, "BC5": 2, "RGBA8": 4, "RG8": 2, "R8": 1}


@pytest.mark.parametrize("fmt", sorted(DECODE_TOLERANCE))
def test_written_files_sample_like_their_source(gl, no_gl_errors, tmp_path, sampler, fmt):
    source = smooth_image(48, 64)
    channels = CHANNELS[fmt]
    stored = source[..., :WRITABLE[fmt][0]]
    tex = load_dds(write_dds(tmp_path / f"{fmt}.dds", stored, fmt))
    texture = upload_dds(gl, tex)
    try:
        assert_levels(gl, texture, tex)
        expected_chain = mip_chain(source)
        for level in (0, 2):
            width, height = tex.level_size(level)
            got = sampler(texture, level, width, height).astype(int)
            expected = expected_chain[level].astype(int)
            error = np.abs(got[..., :channels] - expected[..., :channels]).mean()
            assert error <= DECODE_TOLERANCE[fmt] * (1 + level), (level, error)
            mean_gap = np.abs(got[..., :channels].mean(axis=(0, 1)) - expected[..., :channels].mean(axis=(0, 1)))
            assert mean_gap.max() <= MEAN_GAP, (level, mean_gap)
            missing = got[..., channels:3]
            assert (missing == 0).all()  # BC4/BC5/R8/RG8 sample 0 in channels they lack
    finally:
        texture.release()


def test_r16_keeps_sixteen_bits_at_every_level(gl, no_gl_errors, tmp_path):
    y, x = np.mgrid[0:16, 0:32]
    height_map = (x * 2000 + y * 7).astype(np.uint16)
    tex = load_dds(write_dds(tmp_path / "h.dds", height_map, "R16"))
    texture = upload_dds(gl, tex)
    try:
        for level, expected in enumerate(mip_chain(height_map[..., None])):
            width, height = tex.level_size(level)
            got = get_tex_image(gl, texture, level, width, height, GL_RED, GL_UNSIGNED_SHORT, 1, np.uint16)
            np.testing.assert_array_equal(got, expected)
    finally:
        texture.release()


@pytest.mark.parametrize("dxgi, dtype, channels, gl_format", [
    (41, np.float32, 1, GL_RED), (2, np.float32, 4, GL_RGBA), (10, np.float16, 4, GL_RGBA),
])
def test_float_formats_keep_their_values(gl, no_gl_errors, dxgi, dtype, channels, gl_format):
    width, height = 5, 3
    values = (np.arange(width * height * channels, dtype=np.float32).reshape(height, width, channels) - 7.25) * 1.5
    header = bytearray(148)
    header[0:4] = b"DDS "
    struct.pack_into("<7I", header, 4, 124, 0x100F, height, width, 0, 0, 1)
    struct.pack_into("<II4s", header, 76, 32, 0x4, b"DX10")
    struct.pack_into("<5I", header, 128, dxgi, 3, 0, 1, 0)
    tex = parse_dds(bytes(header) + values.astype(dtype).tobytes(), "f.dds")
    texture = upload_dds(gl, tex)
    try:
        got = get_tex_image(gl, texture, 0, width, height, gl_format, GL_FLOAT, channels, np.float32)
        np.testing.assert_array_equal(got, values.astype(dtype).astype(np.float32))
    finally:
        texture.release()


# ---- channel layouts via the sampler ----------------------------------------------------------

def masked_dds(pf_flags, bits, masks, texels: bytes, width, height):
    header = bytearray(128)
    header[0:4] = b"DDS "
    struct.pack_into("<7I", header, 4, 124, 0x100F, height, width, 0, 0, 1)
    struct.pack_into("<II4s5I", header, 76, 32, pf_flags, b"\0" * 4, bits, *masks)
    return bytes(header) + texels


@pytest.mark.parametrize("pf_flags, bits, masks, stored, sampled", [
    (0x41, 32, (0xFF0000, 0xFF00, 0xFF, 0xFF000000), [10, 20, 30, 40], [30, 20, 10, 40]),   # BGRA8
    (0x40, 32, (0xFF0000, 0xFF00, 0xFF, 0), [10, 20, 30, 40], [30, 20, 10, 255]),           # BGRX8
    (0x40, 24, (0xFF0000, 0xFF00, 0xFF, 0), [10, 20, 30], [30, 20, 10, 255]),               # BGR8
    (0x20000, 8, (0xFF, 0, 0, 0), [77], [77, 77, 77, 255]),                                 # L8
    (0x20001, 16, (0xFF, 0, 0, 0xFF00), [77, 99], [77, 77, 77, 99]),                        # LA8
    (0x2, 8, (0, 0, 0, 0xFF), [123], [0, 0, 0, 123]),                                       # A8
])
def test_channel_layouts_sample_as_rgba(gl, no_gl_errors, sampler, pf_flags, bits, masks, stored, sampled):
    width, height = 6, 3
    tex = parse_dds(masked_dds(pf_flags, bits, masks, bytes(stored) * (width * height), width, height), "m.dds")
    texture = upload_dds(gl, tex)
    try:
        got = sampler(texture, 0, width, height)
        assert (got == np.array(sampled, np.uint8)).all(), (tex.format, got[0, 0])
    finally:
        texture.release()


# ---- ownership, sampling state, refusals ------------------------------------------------------

def bc1_texture(tmp_path, size=(32, 32)):
    return load_dds(write_dds(tmp_path / "t.dds", smooth_image(*size), "BC1"))


def test_release_deletes_the_gl_texture_exactly_once(gl, no_gl_errors, tmp_path):
    texture = upload_dds(gl, bc1_texture(tmp_path))
    glo = texture.glo
    assert gl.GL.glIsTexture(glo)
    texture.release()
    assert not gl.GL.glIsTexture(glo)
    replacement = gl.ctx.texture((2, 2), 4)  # may reuse the name; a second release must not free it
    texture.release()
    assert gl.GL.glIsTexture(replacement.glo)
    replacement.release()


def test_upload_leaves_the_units_textures_are_used_on_alone(gl, no_gl_errors, tmp_path):
    """Like moderngl, uploads bind on the context's scratch unit, not unit 0 where a pass's
    texture.use(0) put its texture."""
    bound = gl.ctx.texture((2, 2), 4)
    bound.use(0)
    texture = upload_dds(gl, bc1_texture(tmp_path))
    gl.GL.glActiveTexture(GL_TEXTURE0)
    assert int(gl.GL.glGetIntegerv(GL_TEXTURE_BINDING_2D)) == bound.glo
    texture.release()
    bound.release()


def test_sampling_state_and_label(gl, no_gl_errors, tmp_path):
    texture = upload_dds(gl, bc1_texture(tmp_path))
    try:
        assert texture.filter == (moderngl.LINEAR_MIPMAP_LINEAR, moderngl.LINEAR)
        assert texture.repeat_x and texture.repeat_y
        assert texture.anisotropy == min(16.0, gl.ctx.max_anisotropy)
        assert texture.label == "t.dds"
    finally:
        texture.release()


def test_srgb_override(gl, no_gl_errors, tmp_path):
    tex = bc1_texture(tmp_path)
    texture = upload_dds(gl, tex, srgb=True)
    try:
        assert level_parameter(gl, texture, 0, GL_TEXTURE_INTERNAL_FORMAT) == FORMATS["BC1_SRGB"].gl_internal_format
    finally:
        texture.release()
    bc5 = load_dds(write_dds(tmp_path / "n.dds", smooth_image(8, 8)[..., :2], "BC5"))
    with pytest.raises(TesseraError, match="BC5 has no sRGB variant"):
        upload_dds(gl, bc5, srgb=True)


def fake_context(gl, **caps_changes):
    return SimpleNamespace(ctx=gl.ctx, GL=gl.GL, debug=gl.debug,
                           caps=dataclasses.replace(gl.caps, **caps_changes))


def test_larger_than_gl_max_texture_size_is_refused(gl, tmp_path):
    with pytest.raises(TesseraError, match=r"t\.dds: 32x32 is larger than this renderer's maximum texture size 16"):
        upload_dds(fake_context(gl, max_texture_size=16), bc1_texture(tmp_path))


def test_missing_compression_extension_is_refused(gl, tmp_path):
    extensions = dict(gl.caps.extensions, s3tc=False)
    with pytest.raises(TesseraError, match="BC1 needs the S3TC texture compression extension"):
        upload_dds(fake_context(gl, extensions=extensions), bc1_texture(tmp_path))


def test_cube_maps_are_refused_for_upload(gl):
    header = bytearray(128)
    header[0:4] = b"DDS "
    struct.pack_into("<7I", header, 4, 124, 0x100F, 4, 4, 0, 0, 1)
    struct.pack_into("<II4s", header, 76, 32, 0x4, b"DXT1")
    struct.pack_into("<II", header, 108, 0x1000, 0x200 | 0xFC00)
    tex = parse_dds(bytes(header) + bytes(8 * 6), "sky.dds")
    with pytest.raises(TesseraError, match="sky.dds: is a cube map"):
        upload_dds(gl, tex)


def test_load_texture_dispatches_on_the_extension(gl, no_gl_errors, tmp_path, sampler):
    colour = smooth_image(16, 16)
    Image.fromarray(colour, "RGBA").save(tmp_path / "c.png")
    Image.fromarray(colour[..., 0], "L").save(tmp_path / "h.png")
    texture = load_texture(gl, tmp_path / "c.png")
    grey = load_texture(gl, tmp_path / "h.png")
    try:
        assert level_parameter(gl, texture, 0, GL_TEXTURE_INTERNAL_FORMAT) == FORMATS["RGBA8_SRGB"].gl_internal_format
        assert level_parameter(gl, grey, 0, GL_TEXTURE_INTERNAL_FORMAT) == FORMATS["RGBA8"].gl_internal_format
        assert texture.label == "c.png" and level_parameter(gl, texture, 4, GL_TEXTURE_WIDTH) == 1
        np.testing.assert_array_equal(get_tex_image(gl, texture, 0, 16, 16), colour)
        np.testing.assert_array_equal(get_tex_image(gl, texture, 2, 4, 4), mip_chain(colour)[2])
    finally:
        texture.release()
        grey.release()
    with pytest.raises(TesseraError, match="no such file"):
        load_texture(gl, tmp_path / "missing.dds")


def test_data_the_driver_refuses_is_a_clean_error(gl, tmp_path):
    """Only reachable by building a DDSTexture by hand (the parser sizes every level), but the
    upload must still fail cleanly: a GL error becomes a TesseraError."""
    tex = bc1_texture(tmp_path, (8, 8))
    tex.levels[0][0] = tex.levels[0][0][:-8]  # one 4x4 block short
    before = gl.debug.errors
    with pytest.raises(TesseraError, match=r"t\.dds: the driver refused the BC1 data \(GL error 0x501\)"):
        upload_dds(gl, tex)
    assert gl.debug.errors > before  # KHR_debug saw it too
