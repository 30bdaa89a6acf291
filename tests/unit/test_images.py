"""Image loading via Pillow: modes to RGBA8, the mip chain, and bad files refused by name."""

from __future__ import annotations

import io
import struct
import time
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from PIL import Image

from tessera.assets.images import MAX_PIXELS, inspect_image, load_image, mip_chain
from tessera.errors import TesseraError


def pattern(height, width):
    y, x = np.mgrid[0:height, 0:width]
    return np.stack([x * 255 // max(1, width - 1), y * 255 // max(1, height - 1),
                     (x * 7 + y * 13) % 256, np.full_like(x, 200)], axis=2).astype(np.uint8)


def test_mip_chain_box_filter_by_hand():
    image = np.array([[[0], [2], [4], [8]],
                      [[2], [4], [6], [10]]], dtype=np.uint8)  # 4 wide, 2 high
    chain = mip_chain(image)
    assert [level.shape[:2] for level in chain] == [(2, 4), (1, 2), (1, 1)]
    np.testing.assert_array_equal(chain[1][..., 0], [[2, 7]])   # (0+2+2+4)/4, (4+8+6+10)/4
    np.testing.assert_array_equal(chain[2][..., 0], [[5]])      # (2+7)/2 = 4.5 rounds up


def test_mip_chain_sizes_of_odd_images():
    chain = mip_chain(np.zeros((3, 5, 1), np.uint16))
    assert [level.shape[:2] for level in chain] == [(3, 5), (1, 2), (1, 1)]
    assert all(level.dtype == np.uint16 for level in chain)


def test_mip_chain_keeps_the_mean_of_a_power_of_two_image():
    image = pattern(32, 64)
    for level in mip_chain(image):
        np.testing.assert_allclose(level.reshape(-1, 4).mean(axis=0), image.reshape(-1, 4).mean(axis=0),
                                   atol=1.0)


@pytest.mark.parametrize("fmt, suffix", [("PNG", ".png"), ("TGA", ".tga")])
def test_lossless_rgba_round_trip(tmp_path, fmt, suffix):
    pixels = pattern(20, 36)
    path = tmp_path / f"a{suffix}"
    Image.fromarray(pixels, "RGBA").save(path, format=fmt)
    image = load_image(path)
    assert (image.width, image.height, image.mode, image.format) == (36, 20, "RGBA", fmt)
    np.testing.assert_array_equal(image.levels[0], pixels)
    assert image.mip_count == 6 and image.levels[-1].shape == (1, 1, 4)
    for got, expected in zip(image.levels, mip_chain(pixels)):
        np.testing.assert_array_equal(got, expected)


def test_rgb_grey_palette_and_16_bit_modes(tmp_path):
    rgb = pattern(8, 8)[..., :3]
    Image.fromarray(rgb, "RGB").save(tmp_path / "rgb.png")
    loaded = load_image(tmp_path / "rgb.png")
    np.testing.assert_array_equal(loaded.levels[0][..., :3], rgb)
    assert (loaded.levels[0][..., 3] == 255).all() and loaded.srgb

    grey = np.arange(64, dtype=np.uint8).reshape(8, 8) * 4
    Image.fromarray(grey, "L").save(tmp_path / "grey.png")
    loaded = load_image(tmp_path / "grey.png")
    assert loaded.mode == "L" and not loaded.srgb
    np.testing.assert_array_equal(loaded.levels[0][..., 1], grey)

    deep = (np.arange(64, dtype=np.uint16).reshape(8, 8) * 1000)
    Image.fromarray(deep).save(tmp_path / "deep.png")  # 16-bit grey PNG
    loaded = load_image(tmp_path / "deep.png")
    np.testing.assert_array_equal(loaded.levels[0][..., 0], (deep >> 8).astype(np.uint8))

    Image.fromarray(rgb, "RGB").convert("P").save(tmp_path / "pal.png")
    assert load_image(tmp_path / "pal.png").levels[0].shape == (8, 8, 4)


def test_jpeg_is_close_to_its_source(tmp_path):
    pixels = pattern(32, 32)[..., :3].copy()
    pixels[..., 2] = 128  # smooth: JPEG's loss on gradients is a few levels, on noise far more
    Image.fromarray(pixels, "RGB").save(tmp_path / "a.jpg", quality=95)
    image = load_image(tmp_path / "a.jpg")
    assert image.format == "JPEG"
    assert np.abs(image.levels[0][..., :3].astype(int) - pixels).mean() < 3


def test_inspect_image(tmp_path):
    Image.fromarray(pattern(16, 48), "RGBA").save(tmp_path / "a.png")
    assert inspect_image(tmp_path / "a.png") == {"format": "PNG", "width": 48, "height": 16,
                                                 "mode": "RGBA", "levels": 6}


def png_claiming(width, height):
    """A valid PNG signature and IHDR claiming a huge size, with a few bytes of pixel data."""
    def chunk(kind, payload):
        return struct.pack(">I", len(payload)) + kind + payload + struct.pack(">I", zlib.crc32(kind + payload))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64))
            + chunk(b"IEND", b""))


@pytest.mark.parametrize("size", [(100_000, 100_000), (20_000, 4), (9000, 9000)])
def test_decompression_bombs_are_refused_before_decoding(tmp_path, size):
    path = tmp_path / "bomb.png"
    path.write_bytes(png_claiming(*size))
    start = time.perf_counter()
    with pytest.raises(TesseraError, match=r"^bomb\.png: .*(larger than the limit|decompression bomb)"):
        load_image(path)
    assert time.perf_counter() - start < 1.0
    assert size[0] * size[1] > MAX_PIXELS or max(size) > 16384


def test_broken_files_are_refused_by_name(tmp_path):
    good = tmp_path / "good.png"
    Image.fromarray(pattern(64, 64), "RGBA").save(good)
    raw = good.read_bytes()
    cases = {"truncated.png": raw[: len(raw) // 2], "header-only.png": raw[:40], "garbage.png": b"hello" * 20,
             "empty.png": b"", "flipped.png": raw[:60] + bytes([raw[60] ^ 0xFF]) + raw[61:]}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(TesseraError) as caught:
            load_image(tmp_path / name)
        assert str(caught.value).startswith(f"{name}: "), caught.value


def test_formats_outside_png_jpeg_tga_are_refused(tmp_path):
    Image.fromarray(pattern(4, 4)[..., :3], "RGB").save(tmp_path / "a.bmp")
    with pytest.raises(TesseraError, match="not a PNG, JPEG, TGA image"):
        load_image(tmp_path / "a.bmp")


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(TesseraError, match="no such file"):
        load_image(tmp_path / "none.png")
    with pytest.raises(TesseraError, match="is not a file"):
        load_image(tmp_path)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fmt=st.sampled_from(["PNG", "TGA", "JPEG"]),
       writes=st.lists(st.tuples(st.integers(0, 2000), st.integers(0, 255)), min_size=1, max_size=6),
       keep=st.integers(0, 4000))
def test_mutated_images_only_raise_tessera_errors(tmp_path, fmt, writes, keep):
    buffer = io.BytesIO()
    Image.fromarray(pattern(24, 24), "RGBA").convert("RGB" if fmt == "JPEG" else "RGBA").save(buffer, format=fmt)
    data = bytearray(buffer.getvalue())
    for position, value in writes:
        if position < len(data):
            data[position] = value
    path = tmp_path / f"m.{fmt.lower()}"
    path.write_bytes(bytes(data[:keep]))
    try:
        image = load_image(path)
    except TesseraError as error:
        assert str(error).startswith("m."), error
    else:
        assert image.levels[0].dtype == np.uint8 and image.levels[0].shape[2] == 4
