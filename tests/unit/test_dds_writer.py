"""write_dds round trips: what the baker writes, load_dds reads back as written.

Block formats are not decoded on the CPU here (the GL tier compares the GPU's decode with the
source image); their level sizes and headers are checked.
"""

from __future__ import annotations

import struct

import numpy as np
import pytest

from tessera.assets.dds import FORMATS, WRITABLE, load_dds, write_dds
from tessera.assets.images import mip_chain


def source_image(height, width, channels, dtype=np.uint8):
    """A smooth pattern with some detail: gradients plus a checker, different per channel."""
    y, x = np.mgrid[0:height, 0:width]
    top = np.iinfo(dtype).max
    planes = [(x / max(1, width - 1)), (y / max(1, height - 1)), ((x // 4 + y // 4) % 2) * 0.5 + 0.25,
              0.5 + 0.5 * np.sin(x * 0.3) * np.cos(y * 0.2)]
    stacked = np.stack(planes[:channels], axis=2)
    return np.round(stacked * top).astype(dtype)


@pytest.mark.parametrize("fmt", sorted(WRITABLE))
@pytest.mark.parametrize("size", [(48, 64), (19, 37), (1, 1), (4, 2)])
def test_round_trip_dims_levels_format(tmp_path, fmt, size):
    channels, dtype = WRITABLE[fmt]
    image = source_image(*size, channels, dtype)
    path = write_dds(tmp_path / f"{fmt}.dds", image, fmt)
    tex = load_dds(path)
    height, width = size
    expected_levels = max(width, height).bit_length()
    assert (tex.format, tex.width, tex.height, tex.mip_count) == (fmt, width, height, expected_levels)
    assert tex.faces == 1 and tex.array_size == 1 and tex.compressed == FORMATS[fmt].compressed
    info = FORMATS[fmt]
    for level, data in enumerate(tex.levels[0]):
        w, h = tex.level_size(level)
        assert len(data) == info.level_bytes(w, h)


@pytest.mark.parametrize("fmt", ["RGBA8", "RG8", "R8", "R16"])
def test_uncompressed_pixels_identical_at_every_level(tmp_path, fmt):
    channels, dtype = WRITABLE[fmt]
    image = source_image(24, 40, channels, dtype)
    tex = load_dds(write_dds(tmp_path / "x.dds", image, fmt))
    for level, expected in enumerate(mip_chain(image)):
        w, h = tex.level_size(level)
        got = np.frombuffer(tex.levels[0][level], dtype=np.dtype(dtype).newbyteorder("<"))
        np.testing.assert_array_equal(got.reshape(h, w, channels), expected)


def test_mipmaps_false_writes_one_level(tmp_path):
    tex = load_dds(write_dds(tmp_path / "x.dds", source_image(16, 16, 4), "BC7", mipmaps=False))
    assert tex.mip_count == 1 and len(tex.levels[0][0]) == 16 * 16


def test_rgb_input_gets_opaque_alpha(tmp_path):
    image = source_image(8, 8, 3)
    tex = load_dds(write_dds(tmp_path / "x.dds", image, "RGBA8", mipmaps=False))
    pixels = np.frombuffer(tex.levels[0][0], np.uint8).reshape(8, 8, 4)
    np.testing.assert_array_equal(pixels[..., :3], image)
    assert (pixels[..., 3] == 255).all()


def test_headers_are_the_conventional_ones(tmp_path):
    """Old tools read DXT1/DXT5/ATI1/ATI2 and mask RGBA8; BC7 and R16 need the DX10 header."""
    expected = {"BC1": b"DXT1", "BC3": b"DXT5", "BC4": b"ATI1", "BC5": b"ATI2", "BC7": b"DX10",
                "R16": b"DX10", "RGBA8": b"\0\0\0\0"}
    for fmt, fourcc in expected.items():
        channels, dtype = WRITABLE[fmt]
        raw = write_dds(tmp_path / f"{fmt}.dds", source_image(8, 8, channels, dtype), fmt).read_bytes()
        assert raw[:4] == b"DDS " and struct.unpack_from("<I", raw, 4)[0] == 124
        assert raw[84:88] == fourcc, fmt


def test_writer_refuses_wrong_input_as_a_bug(tmp_path):
    with pytest.raises(ValueError):
        write_dds(tmp_path / "x.dds", source_image(8, 8, 4), "ASTC")
    with pytest.raises(ValueError):
        write_dds(tmp_path / "x.dds", source_image(8, 8, 4, np.uint16), "RGBA8")
    with pytest.raises(ValueError):
        write_dds(tmp_path / "x.dds", source_image(8, 8, 1), "BC5")
    assert not list(tmp_path.iterdir())  # nothing written on refusal


def test_an_existing_file_is_replaced_whole(tmp_path):
    path = tmp_path / "x.dds"
    path.write_bytes(b"old contents")
    write_dds(path, source_image(8, 8, 1), "R8")
    assert load_dds(path).format == "R8"
    assert [p.name for p in tmp_path.iterdir()] == ["x.dds"]  # no temporary left behind
