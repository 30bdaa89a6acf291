"""DDS reader: the real files, every format family, cube maps and arrays, and inspect figures.

Expected figures come from the header bytes read here at their documented offsets, not from
the parser under test.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from tessera.assets.dds import (FORMATS, full_chain_length, inspect_dds, load_dds, mip_size,
                                parse_dds)
from tessera.errors import TesseraError

# ---- an independent DDS builder (offsets from the DirectX DDS_HEADER documentation) ----------


def legacy_header(width, height, *, mips=1, fourcc=b"\0\0\0\0", pf_flags=0x4, bits=0,
                  masks=(0, 0, 0, 0), caps2=0, size=124, pf_size=32, flags=None, depth=0):
    if flags is None:
        flags = 0x1 | 0x2 | 0x4 | 0x1000 | (0x20000 if mips > 1 else 0)
    header = bytearray(128)
    header[0:4] = b"DDS "
    struct.pack_into("<7I", header, 4, size, flags, height, width, 0, depth, mips)
    struct.pack_into("<II4s5I", header, 76, pf_size, pf_flags, fourcc, bits, *masks)
    struct.pack_into("<II", header, 108, 0x1000, caps2)
    return bytes(header)


def dx10_header(dxgi, *, dimension=3, misc=0, array_size=1):
    return struct.pack("<5I", dxgi, dimension, misc, array_size, 0)


def texel_bytes(block_or_pixel_bytes, compressed, width, height, mips, layers=1):
    total = 0
    for level in range(mips):
        w, h = max(1, width >> level), max(1, height >> level)
        total += ((w + 3) // 4) * ((h + 3) // 4) * block_or_pixel_bytes if compressed else w * h * block_or_pixel_bytes
    return total * layers


def make_dds(width, height, *, mips=1, fourcc=None, dxgi=None, bits=0, masks=None,
             pf_flags=None, unit=None, compressed=None, layers=1, dx10_misc=0, array_size=1,
             caps2=0, fill=None):
    """A complete file: header(s) plus deterministic texel bytes of the right length."""
    if dxgi is not None:
        head = legacy_header(width, height, mips=mips, fourcc=b"DX10", caps2=caps2)
        head += dx10_header(dxgi, misc=dx10_misc, array_size=array_size)
    elif fourcc is not None:
        head = legacy_header(width, height, mips=mips, fourcc=fourcc, caps2=caps2)
    else:
        head = legacy_header(width, height, mips=mips, pf_flags=pf_flags, bits=bits,
                             masks=masks, caps2=caps2)
    count = texel_bytes(unit, compressed, width, height, mips, layers)
    body = fill if fill is not None else bytes((i * 7 + 3) % 251 for i in range(count))
    return head + body


# ---- the real files ---------------------------------------------------------------------------

def declared(path):
    """Header fields read by offset: width, height, mip count, fourcc, bit count, masks."""
    raw = path.read_bytes()[:128]
    height, width = struct.unpack_from("<II", raw, 12)
    mips = struct.unpack_from("<I", raw, 28)[0]
    fourcc = raw[84:88]
    bits, *masks = struct.unpack_from("<5I", raw, 88)
    return width, height, mips, fourcc, bits, tuple(masks)


@pytest.mark.parametrize("name, fmt, fourcc", [
    ("fieldstone-rgba.dds", "BC2", b"DXT3"),
    ("fieldstone-n.dds", "BC5", b"ATI2"),
])
def test_real_block_compressed_files(testdata, name, fmt, fourcc):
    path = testdata / "dds" / name
    width, height, mips, file_fourcc, _, _ = declared(path)
    assert file_fourcc == fourcc
    tex = load_dds(path)
    assert (tex.format, tex.width, tex.height, tex.mip_count) == (fmt, width, height, mips)
    assert (width, height, mips) == (512, 512, 10)  # what the testdata README says
    assert tex.compressed and not tex.srgb and tex.faces == 1 and tex.array_size == 1
    block = 16  # both BC2 and BC5 are 16 bytes per 4x4 block
    for level, data in enumerate(tex.levels[0]):
        blocks = max(1, (width >> level) // 4) * max(1, (height >> level) // 4)
        assert len(data) == blocks * block
    # The chain ends exactly at the end of the file: nothing skipped, nothing left over.
    assert 128 + tex.byte_count == path.stat().st_size
    assert tex.levels[0][0] == path.read_bytes()[128:128 + len(tex.levels[0][0])]


@pytest.mark.parametrize("name", ["texture_compression_rgba8.dds", "pf_uv_filtering_test.dds"])
def test_real_uncompressed_files_by_channel_masks(testdata, name):
    path = testdata / "dds" / name
    width, height, mips, _, bits, masks = declared(path)
    expected = {(0xFF, 0xFF00, 0xFF0000, 0xFF000000): "RGBA8",
                (0xFF0000, 0xFF00, 0xFF, 0xFF000000): "BGRA8"}[masks]
    tex = load_dds(path)
    assert (tex.format, tex.width, tex.height, tex.mip_count) == (expected, width, height, max(1, mips))
    assert (width, height, bits, tex.mip_count) == (128, 128, 32, 1)
    assert not tex.compressed
    assert tex.levels[0][0] == path.read_bytes()[128:128 + width * height * 4]


def test_real_astc_file_is_refused_by_name(testdata):
    path = testdata / "dds" / "texture_compression_astc_4x4.dds"
    assert declared(path)[3] == b"AS44"
    with pytest.raises(TesseraError) as caught:
        load_dds(path)
    message = str(caught.value)
    assert message.startswith("texture_compression_astc_4x4.dds: ")
    assert "ASTC 4x4" in message and "'AS44'" in message and "OpenGL 4.3" in message


def test_inspect_figures_match_the_header(testdata):
    path = testdata / "dds" / "fieldstone-n.dds"
    width, height, mips, *_ = declared(path)
    info = inspect_dds(path)
    assert info == {"format": "BC5", "width": width, "height": height, "levels": mips,
                    "faces": 1, "layers": 1, "compressed": True, "srgb": False,
                    "bytes": path.stat().st_size - 128}


# ---- format families --------------------------------------------------------------------------

@pytest.mark.parametrize("fourcc, fmt", [
    (b"DXT1", "BC1"), (b"DXT2", "BC2"), (b"DXT3", "BC2"), (b"DXT4", "BC3"), (b"DXT5", "BC3"),
    (b"ATI1", "BC4"), (b"BC4U", "BC4"), (b"BC4S", "BC4S"), (b"ATI2", "BC5"), (b"BC5U", "BC5"),
    (b"BC5S", "BC5S"),
])
def test_fourcc_block_formats(fourcc, fmt):
    unit = 8 if fmt in ("BC1", "BC4", "BC4S") else 16
    tex = parse_dds(make_dds(16, 8, mips=5, fourcc=fourcc, unit=unit, compressed=True), "x.dds")
    assert tex.format == fmt and tex.compressed and tex.mip_count == 5
    assert [len(level) for level in tex.levels[0]] == [unit * 8, unit * 2, unit, unit, unit]


@pytest.mark.parametrize("code, fmt, unit, compressed", [
    (113, "RGBA16F", 8, False), (114, "R32F", 4, False), (116, "RGBA32F", 16, False),
    (36, "RGBA16", 8, False), (111, "R16F", 2, False), (112, "RG16F", 4, False),
])
def test_d3dfmt_numbers_in_the_fourcc_field(code, fmt, unit, compressed):
    data = make_dds(8, 4, fourcc=struct.pack("<I", code), unit=unit, compressed=compressed)
    assert parse_dds(data, "x.dds").format == fmt


@pytest.mark.parametrize("dxgi, fmt, srgb", [
    (71, "BC1", False), (72, "BC1_SRGB", True), (74, "BC2", False), (75, "BC2_SRGB", True),
    (77, "BC3", False), (78, "BC3_SRGB", True), (80, "BC4", False), (81, "BC4S", False),
    (83, "BC5", False), (84, "BC5S", False), (95, "BC6H", False), (96, "BC6H_SF", False),
    (98, "BC7", False), (99, "BC7_SRGB", True), (28, "RGBA8", False), (29, "RGBA8_SRGB", True),
    (87, "BGRA8", False), (91, "BGRA8_SRGB", True), (88, "BGRX8", False), (61, "R8", False),
    (49, "RG8", False), (56, "R16", False), (35, "RG16", False), (10, "RGBA16F", False),
    (41, "R32F", False), (2, "RGBA32F", False),
])
def test_dx10_dxgi_formats(dxgi, fmt, srgb):
    info = FORMATS[fmt]
    unit = info.block_bytes if info.compressed else info.pixel_bytes
    tex = parse_dds(make_dds(12, 20, mips=3, dxgi=dxgi, unit=unit, compressed=info.compressed), "x.dds")
    assert (tex.format, tex.srgb, tex.compressed) == (fmt, srgb, info.compressed)
    assert [len(level) for level in tex.levels[0]] == [
        info.level_bytes(mip_size(12, m), mip_size(20, m)) for m in range(3)]


@pytest.mark.parametrize("flags, bits, masks, fmt", [
    (0x41, 32, (0xFF, 0xFF00, 0xFF0000, 0xFF000000), "RGBA8"),
    (0x41, 32, (0xFF0000, 0xFF00, 0xFF, 0xFF000000), "BGRA8"),
    (0x40, 32, (0xFF0000, 0xFF00, 0xFF, 0xFF000000), "BGRX8"),  # alpha mask without the flag
    (0x40, 32, (0xFF, 0xFF00, 0xFF0000, 0), "RGBX8"),
    (0x40, 24, (0xFF0000, 0xFF00, 0xFF, 0), "BGR8"),
    (0x40, 24, (0xFF, 0xFF00, 0xFF0000, 0), "RGB8"),
    (0x40, 32, (0xFFFF, 0xFFFF0000, 0, 0), "RG16"),
    (0x40, 16, (0xFF, 0xFF00, 0, 0), "RG8"),
    (0x40, 16, (0xFFFF, 0, 0, 0), "R16"),
    (0x40, 8, (0xFF, 0, 0, 0), "R8"),
    (0x20000, 8, (0xFF, 0, 0, 0), "L8"),
    (0x20001, 16, (0xFF, 0, 0, 0xFF00), "LA8"),
    (0x20000, 16, (0xFFFF, 0, 0, 0), "L16"),
    (0x2, 8, (0, 0, 0, 0xFF), "A8"),
])
def test_uncompressed_formats_by_channel_masks(flags, bits, masks, fmt):
    data = make_dds(6, 5, mips=3, pf_flags=flags, bits=bits, masks=masks, unit=bits // 8, compressed=False)
    tex = parse_dds(data, "x.dds")
    assert tex.format == fmt and FORMATS[fmt].pixel_bytes == bits // 8
    assert [len(level) for level in tex.levels[0]] == [6 * 5 * bits // 8, 3 * 2 * bits // 8, bits // 8]


def test_packed_565_is_refused_with_its_name():
    data = make_dds(4, 4, pf_flags=0x40, bits=16, masks=(0xF800, 0x7E0, 0x1F, 0), unit=2, compressed=False)
    with pytest.raises(TesseraError, match=r"x\.dds: .*B5G6R5.*not supported"):
        parse_dds(data, "x.dds")


@pytest.mark.parametrize("fourcc, named", [
    (b"AS44", "ASTC 4x4"), (b"AS88", "ASTC 8x8"), (b"ATC ", "ATC RGB"), (b"ATCI", "ATC interpolated"),
    (b"PTC4", "PVRTC 4bpp"), (b"ETC1", "ETC1"), (b"ETC2", "ETC2"),
])
def test_formats_opengl_cannot_sample_are_refused_by_name(fourcc, named):
    data = make_dds(16, 16, fourcc=fourcc, unit=16, compressed=True)
    with pytest.raises(TesseraError) as caught:
        parse_dds(data, "fieldstone.dds")
    message = str(caught.value)
    assert message.startswith("fieldstone.dds: ") and named in message
    assert f"'{fourcc.decode()}'" in message and "not an OpenGL 4.3 core format" in message


@pytest.mark.parametrize("dxgi, named", [(134, "ASTC 4x4"), (135, "ASTC 4x4"), (162, "ASTC 8x8"),
                                         (186, "ASTC 12x12")])
def test_dxgi_astc_is_refused_by_name(dxgi, named):
    with pytest.raises(TesseraError, match=f"{named} \\(DXGI format {dxgi}\\) is not an OpenGL 4.3"):
        parse_dds(make_dds(8, 8, dxgi=dxgi, unit=16, compressed=True), "x.dds")


def test_unknown_fourcc_and_dxgi_are_named():
    with pytest.raises(TesseraError, match="unknown FourCC 'QQQQ'"):
        parse_dds(make_dds(4, 4, fourcc=b"QQQQ", unit=16, compressed=True), "x.dds")
    with pytest.raises(TesseraError, match="unknown DXGI format 250"):
        parse_dds(make_dds(4, 4, dxgi=250, unit=16, compressed=True), "x.dds")
    with pytest.raises(TesseraError, match=r"R10G10B10A2_UNORM"):
        parse_dds(make_dds(4, 4, dxgi=24, unit=4, compressed=False), "x.dds")


# ---- mip chains, cube maps, arrays ------------------------------------------------------------

def test_full_chain_of_a_non_square_texture():
    assert full_chain_length(64, 16) == 7 and full_chain_length(1, 1) == 1
    tex = parse_dds(make_dds(64, 16, mips=7, fourcc=b"DXT1", unit=8, compressed=True), "x.dds")
    assert [tex.level_size(m) for m in range(7)] == [(64, 16), (32, 8), (16, 4), (8, 2), (4, 1),
                                                   (2, 1), (1, 1)]


def test_mip_count_without_the_flag_means_one_level():
    data = bytearray(make_dds(8, 8, fourcc=b"DXT1", unit=8, compressed=True))
    struct.pack_into("<I", data, 28, 4)  # a count, but DDSD_MIPMAPCOUNT is not set
    assert parse_dds(bytes(data), "x.dds").mip_count == 1


def test_legacy_cube_map_faces_in_file_order():
    face_bytes = texel_bytes(8, True, 8, 8, 4)
    body = b"".join(bytes([face]) * face_bytes for face in range(6))
    data = make_dds(8, 8, mips=4, fourcc=b"DXT1", unit=8, compressed=True, caps2=0x200 | 0xFC00,
                    layers=6, fill=body)
    tex = parse_dds(data, "sky.dds")
    assert tex.is_cube and tex.faces == 6 and tex.array_size == 1 and len(tex.levels) == 6
    for face, layer in enumerate(tex.levels):
        assert len(layer) == 4 and all(set(level) == {face} for level in layer)


def test_partial_cube_map_is_refused():
    data = make_dds(8, 8, fourcc=b"DXT1", unit=8, compressed=True, caps2=0x200 | 0x400, layers=6)
    with pytest.raises(TesseraError, match="six faces"):
        parse_dds(data, "x.dds")


def test_dx10_array_of_cube_maps():
    data = make_dds(4, 4, mips=3, dxgi=28, unit=4, compressed=False, dx10_misc=0x4, array_size=2, layers=12)
    tex = parse_dds(data, "x.dds")
    assert (tex.faces, tex.array_size, tex.layers, tex.is_cube) == (6, 2, 12, True)
    assert [len(level) for level in tex.levels[11]] == [64, 16, 4]


def test_dx10_texture_array():
    data = make_dds(8, 4, mips=2, dxgi=98, unit=16, compressed=True, array_size=3, layers=3)
    tex = parse_dds(data, "x.dds")
    assert (tex.faces, tex.array_size, tex.format) == (1, 3, "BC7")
    assert tex.levels[2][1] == data[148 + 2 * (32 + 16) + 32:148 + 3 * 48]


def test_trailing_bytes_after_the_chain_are_ignored():
    data = make_dds(8, 8, fourcc=b"DXT1", unit=8, compressed=True) + b"padding"
    assert parse_dds(data, "x.dds").byte_count == 32


def test_load_dds_names_the_file_when_it_cannot_be_read(tmp_path):
    with pytest.raises(TesseraError, match="no such file"):
        load_dds(tmp_path / "missing.dds")
    with pytest.raises(TesseraError, match="folder"):
        load_dds(tmp_path)
    empty = tmp_path / "empty.dds"
    empty.write_bytes(b"")
    with pytest.raises(TesseraError, match="^empty.dds: not a DDS file"):
        load_dds(empty)


def test_levels_are_the_file_bytes_in_order():
    data = make_dds(8, 8, mips=4, pf_flags=0x41, bits=32, masks=(0xFF, 0xFF00, 0xFF0000, 0xFF000000),
                    unit=4, compressed=False)
    tex = parse_dds(data, "x.dds")
    assert b"".join(tex.levels[0]) == data[128:]
    assert np.frombuffer(tex.levels[0][1], np.uint8).size == 4 * 4 * 4
