"""Malformed DDS files, generated here: each one is a TesseraError naming the file, quickly, and
never any other exception (the parser's invariants are checked on whatever still parses)."""

from __future__ import annotations

import struct
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from test_dds import make_dds

from tessera.assets.dds import MAX_TEXTURE_BYTES, parse_dds
from tessera.errors import TesseraError
from tessera.fuzz.dds_target import fuzz_one

NAME = "broken.dds"
# Generous for a slow CI machine; a parser that allocates or loops on a forged size takes
# seconds or runs out of memory, far past this.
SECONDS_PER_CASE = 0.25


def legacy_bc1():
    return make_dds(32, 16, mips=6, fourcc=b"DXT1", unit=8, compressed=True)


def dx10_bc7_array():
    return make_dds(16, 16, mips=5, dxgi=98, unit=16, compressed=True, array_size=2, layers=2)


def masked_rgba():
    return make_dds(8, 8, mips=4, pf_flags=0x41, bits=32,
                    masks=(0xFF, 0xFF00, 0xFF0000, 0xFF000000), unit=4, compressed=False)


def refused(data: bytes) -> TesseraError:
    start = time.perf_counter()
    with pytest.raises(TesseraError) as caught:
        parse_dds(data, NAME)
    assert time.perf_counter() - start < SECONDS_PER_CASE
    message = str(caught.value)
    assert message.startswith(f"{NAME}: ") and "\n" not in message
    return caught.value


def patched(data: bytes, offset: int, fmt: str, *values) -> bytes:
    out = bytearray(data)
    struct.pack_into(fmt, out, offset, *values)
    return bytes(out)


@pytest.mark.parametrize("sample", [legacy_bc1, dx10_bc7_array, masked_rgba])
def test_every_truncation_is_refused(sample):
    data = sample()
    cuts = set(range(0, 160)) | set(range(160, len(data), max(1, len(data) // 97)))
    for cut in sorted(c for c in cuts if c < len(data)):
        reason = refused(data[:cut]).reason
        assert ("truncated" in reason) or ("not a DDS file" in reason), (cut, reason)


def test_truncations_of_a_real_file(testdata):
    data = (testdata / "dds" / "fieldstone-rgba.dds").read_bytes()
    for cut in [0, 3, 4, 127, 128, 129, 1000, 262144 + 127, 262144 + 128, len(data) - 16, len(data) - 1]:
        refused(data[:cut])


@pytest.mark.parametrize("magic", [b"DDS\0", b"dds ", b"\x89PNG", b"\0\0\0\0", b" SDD"])
def test_wrong_magic(magic):
    assert "not a DDS file" in refused(magic + legacy_bc1()[4:]).reason


@pytest.mark.parametrize("size", [0, 123, 125, 248, 0xFFFFFFFF])
def test_header_size_other_than_124(size):
    assert "header size" in refused(patched(legacy_bc1(), 4, "<I", size)).reason


@pytest.mark.parametrize("size", [0, 24, 31, 33, 0xFFFFFFFF])
def test_pixel_format_size_other_than_32(size):
    assert "pixel-format size" in refused(patched(legacy_bc1(), 76, "<I", size)).reason


@pytest.mark.parametrize("offset, value, words", [
    (16, 0, "width is 0"), (12, 0, "height is 0"),
    (16, 2**31, "width 2147483648 is larger"), (12, 2**31, "height 2147483648 is larger"),
    (16, 0xFFFFFFFF, "larger than the limit"), (16, 16385, "larger than the limit"),
    (28, 200, "declares 200 mip levels"), (28, 7, "at most 6"), (28, 0xFFFFFFFF, "mip levels"),
])
def test_absurd_header_figures(offset, value, words):
    assert words in refused(patched(legacy_bc1(), offset, "<I", value)).reason


@pytest.mark.parametrize("array_size, words", [
    (0, "array size is 0"), (2049, "larger than the limit"), (2**32 - 1, "larger than the limit"),
    (2000, "truncated"),
])
def test_absurd_array_sizes(array_size, words):
    assert words in refused(patched(dx10_bc7_array(), 128 + 12, "<I", array_size)).reason


@pytest.mark.parametrize("dimension, words", [(4, "volume"), (0, "not a texture"), (1, "not a texture"),
                                              (99, "not a texture"), (2, "1D texture with height")])
def test_dx10_resource_dimensions(dimension, words):
    assert words in refused(patched(dx10_bc7_array(), 128 + 4, "<I", dimension)).reason


def test_header_asking_for_terabytes_is_refused_before_reading():
    data = make_dds(16384, 16384, mips=15, dxgi=2, unit=16, compressed=False, array_size=2048, fill=b"")
    reason = refused(data).reason
    assert f"limit of {MAX_TEXTURE_BYTES}" in reason


def test_volume_and_non_square_cube_maps():
    assert "volume" in refused(patched(legacy_bc1(), 112, "<I", 0x200000)).reason
    assert "square" in refused(patched(legacy_bc1(), 112, "<I", 0x200 | 0xFC00)).reason


def test_dx10_header_missing():
    data = dx10_bc7_array()[:128]
    assert "DX10 header" in refused(data).reason


def test_no_fourcc_and_no_masks():
    assert "neither a FourCC nor channel masks" in refused(patched(legacy_bc1(), 80, "<I", 0)).reason


@pytest.mark.parametrize("sample", [legacy_bc1, dx10_bc7_array, masked_rgba])
def test_every_single_bit_flip_in_the_headers(sample):
    """Flips in the magic and the two sizes must be refused; elsewhere a flip may leave a valid
    file (a reserved field, a mask now naming another format), which must then parse whole."""
    data = sample()
    header_end = 148 if data[84:88] == b"DX10" else 128
    must_refuse = set(range(0, 8)) | set(range(76, 80))
    for byte in range(header_end):
        for bit in range(8):
            flipped = bytearray(data)
            flipped[byte] ^= 1 << bit
            if byte in must_refuse:
                refused(bytes(flipped))
            else:
                fuzz_one(bytes(flipped))  # raises only on a non-TesseraError or broken invariant


_fuzz_settings = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_fuzz_settings
@given(st.binary(max_size=400))
def test_random_bytes_only_raise_tessera_errors(data):
    fuzz_one(data)


@_fuzz_settings
@given(st.binary(max_size=300))
def test_random_bytes_after_a_valid_prefix(tail):
    """Past the magic and header size, so random bytes reach the format and size checks."""
    fuzz_one(b"DDS |\0\0\0" + tail)


@_fuzz_settings
@given(st.sampled_from([legacy_bc1, dx10_bc7_array, masked_rgba]),
       st.lists(st.tuples(st.integers(0, 400), st.integers(0, 255)), max_size=8),
       st.integers(0, 2000))
def test_mutated_valid_files(sample, writes, keep):
    data = bytearray(sample())
    for position, value in writes:
        if position < len(data):
            data[position] = value
    fuzz_one(bytes(data[:keep]))
