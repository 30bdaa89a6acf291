"""DDS textures: our own reader and writer, strict about what it accepts.

The reader follows what trusted loaders (DirectXTex, gli, bgfx) check and then some: magic,
header sizes 124 and 32, dimensions in range, a mip count no longer than the full chain, every
size computed with Python integers (no overflow) and compared with the bytes present *before*
anything is sliced. Whatever is wrong with a file ends as a `TesseraError` naming the file;
`parse_dds` is the in-memory core, which the fuzz target drives with random bytes.

Layout kept from the file: rows top row first, faces/layers each with their full mip chain.
Texels are never decoded here: block-compressed levels go to the GPU as they are
(`tessera.gl.textures`). The GL numbers each format needs are in `FORMATS`, the one table that
says what tessera can sample.

BC5 is a two-channel format (normal maps store x and y); the shader rebuilds z as
sqrt(1 - x^2 - y^2).
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tessera.errors import TesseraError

MAGIC = b"DDS "
HEADER_SIZE = 124
PIXEL_FORMAT_SIZE = 32
DX10_HEADER_SIZE = 20
DATA_OFFSET = len(MAGIC) + HEADER_SIZE  # 128; DX10 files add DX10_HEADER_SIZE

# Largest width/height the parser accepts by default. GL_MAX_TEXTURE_SIZE is checked again at
# upload time (tessera.gl.textures); 16384 is what every current GL 4.3 GPU offers.
MAX_DIMENSION = 16384
# Layers of a texture array (GL 4.3's minimum GL_MAX_ARRAY_TEXTURE_LAYERS is 2048).
MAX_ARRAY_SIZE = 2048
# A file whose header asks for more texel data than this is refused before it is read: no
# scene needs a 2 GiB texture, and a forged header must not make us allocate one.
MAX_TEXTURE_BYTES = 2 << 30

# Header flags and caps (DDS_HEADER in the DirectX docs).
DDSD_MIPMAPCOUNT = 0x20000
DDSD_DEPTH = 0x800000
DDSCAPS2_CUBEMAP = 0x200
DDSCAPS2_CUBEMAP_ALL_FACES = 0xFC00
DDSCAPS2_VOLUME = 0x200000
# Pixel-format flags.
DDPF_ALPHAPIXELS = 0x1
DDPF_ALPHA = 0x2
DDPF_FOURCC = 0x4
DDPF_RGB = 0x40
DDPF_YUV = 0x200
DDPF_LUMINANCE = 0x20000
DDPF_BUMPDUDV = 0x80000
# DX10 header.
DX10_DIMENSION_TEXTURE1D = 2
DX10_DIMENSION_TEXTURE2D = 3
DX10_DIMENSION_TEXTURE3D = 4
DX10_MISC_TEXTURECUBE = 0x4


@dataclass(frozen=True)
class PixelFormat:
    """What one storage format is, in the terms an uploader needs.

    compressed formats: `block_bytes` per 4x4 block, uploaded with glCompressedTexImage2D as
    `gl_internal_format`. Uncompressed: `pixel_bytes` per texel, `components` channels of moderngl
    dtype `dtype`, stored as `gl_internal_format`; `swizzle` says which stored channel each of
    R, G, B, A samples (moderngl's swizzle string, e.g. 'BGRA' for B8G8R8A8 data or 'RRR1' for
    luminance). `extension` names the caps.extensions key the GL needs, if any.
    """

    name: str
    compressed: bool
    gl_internal_format: int
    block_bytes: int = 0
    pixel_bytes: int = 0
    components: int = 4
    dtype: str = "f1"
    swizzle: str = "RGBA"
    srgb: bool = False
    extension: str | None = None
    srgb_twin: str | None = None  # the same storage read as sRGB (or linear, for an sRGB one)

    def level_bytes(self, width: int, height: int) -> int:
        if self.compressed:
            return ((width + 3) // 4) * ((height + 3) // 4) * self.block_bytes
        return width * height * self.pixel_bytes


def _bc(name, gl, block, ext, srgb=False, twin=None, components=4):
    return PixelFormat(name, True, gl, block_bytes=block, components=components,
                       srgb=srgb, extension=ext, srgb_twin=twin)


def _raw(name, gl, pixel, components, dtype="f1", swizzle="RGBA", srgb=False, twin=None):
    return PixelFormat(name, False, gl, pixel_bytes=pixel, components=components, dtype=dtype,
                       swizzle=swizzle, srgb=srgb, srgb_twin=twin)


# Every format tessera can sample, by short name. GL enum values from glext.h.
FORMATS: dict[str, PixelFormat] = {f.name: f for f in (
    _bc("BC1", 0x83F1, 8, "s3tc", twin="BC1_SRGB"),   # COMPRESSED_RGBA_S3TC_DXT1: 1-bit alpha kept
    _bc("BC1_SRGB", 0x8C4D, 8, "s3tc", srgb=True, twin="BC1"),
    _bc("BC2", 0x83F2, 16, "s3tc", twin="BC2_SRGB"),
    _bc("BC2_SRGB", 0x8C4E, 16, "s3tc", srgb=True, twin="BC2"),
    _bc("BC3", 0x83F3, 16, "s3tc", twin="BC3_SRGB"),
    _bc("BC3_SRGB", 0x8C4F, 16, "s3tc", srgb=True, twin="BC3"),
    _bc("BC4", 0x8DBB, 8, "rgtc", components=1),
    _bc("BC4S", 0x8DBC, 8, "rgtc", components=1),
    _bc("BC5", 0x8DBD, 16, "rgtc", components=2),
    _bc("BC5S", 0x8DBE, 16, "rgtc", components=2),
    _bc("BC6H", 0x8E8F, 16, "bptc", components=3),      # unsigned float
    _bc("BC6H_SF", 0x8E8E, 16, "bptc", components=3),   # signed float
    _bc("BC7", 0x8E8C, 16, "bptc", twin="BC7_SRGB"),
    _bc("BC7_SRGB", 0x8E8D, 16, "bptc", srgb=True, twin="BC7"),
    _raw("RGBA8", 0x8058, 4, 4, twin="RGBA8_SRGB"),
    _raw("RGBA8_SRGB", 0x8C43, 4, 4, srgb=True, twin="RGBA8"),
    _raw("RGBX8", 0x8058, 4, 4, swizzle="RGB1", twin="RGBX8_SRGB"),
    _raw("RGBX8_SRGB", 0x8C43, 4, 4, swizzle="RGB1", srgb=True, twin="RGBX8"),
    _raw("BGRA8", 0x8058, 4, 4, swizzle="BGRA", twin="BGRA8_SRGB"),
    _raw("BGRA8_SRGB", 0x8C43, 4, 4, swizzle="BGRA", srgb=True, twin="BGRA8"),
    _raw("BGRX8", 0x8058, 4, 4, swizzle="BGR1", twin="BGRX8_SRGB"),
    _raw("BGRX8_SRGB", 0x8C43, 4, 4, swizzle="BGR1", srgb=True, twin="BGRX8"),
    _raw("RGB8", 0x8051, 3, 3, swizzle="RGB1"),
    _raw("BGR8", 0x8051, 3, 3, swizzle="BGR1"),
    _raw("R8", 0x8229, 1, 1),
    _raw("L8", 0x8229, 1, 1, swizzle="RRR1"),
    _raw("A8", 0x8229, 1, 1, swizzle="000R"),
    _raw("RG8", 0x822B, 2, 2),
    _raw("LA8", 0x822B, 2, 2, swizzle="RRRG"),
    _raw("R16", 0x822A, 2, 1, dtype="nu2"),
    _raw("L16", 0x822A, 2, 1, dtype="nu2", swizzle="RRR1"),
    _raw("RG16", 0x822C, 4, 2, dtype="nu2"),
    _raw("RGBA16", 0x805B, 8, 4, dtype="nu2"),
    _raw("R16F", 0x822D, 2, 1, dtype="f2"),
    _raw("RG16F", 0x822F, 4, 2, dtype="f2"),
    _raw("RGBA16F", 0x881A, 8, 4, dtype="f2"),
    _raw("R32F", 0x822E, 4, 1, dtype="f4"),
    _raw("RG32F", 0x8230, 8, 2, dtype="f4"),
    _raw("RGBA32F", 0x8814, 16, 4, dtype="f4"),
)}

# FourCC codes (legacy header) of formats we sample. DXT2/DXT4 are premultiplied DXT3/DXT5.
FOURCC_FORMATS = {
    b"DXT1": "BC1", b"DXT2": "BC2", b"DXT3": "BC2", b"DXT4": "BC3", b"DXT5": "BC3",
    b"ATI1": "BC4", b"BC4U": "BC4", b"BC4S": "BC4S",
    b"ATI2": "BC5", b"BC5U": "BC5", b"BC5S": "BC5S",
}
# D3DFORMAT numbers some tools write into the FourCC field.
D3DFMT_FORMATS = {36: "RGBA16", 111: "R16F", 112: "RG16F", 113: "RGBA16F",
                  114: "R32F", 115: "RG32F", 116: "RGBA32F"}
# FourCCs of formats OpenGL 4.3 core cannot sample, by what they are.
FOURCC_REFUSED = {
    b"ATC ": "ATC RGB", b"ATCA": "ATC explicit alpha", b"ATCI": "ATC interpolated alpha",
    b"PTC2": "PVRTC 2bpp", b"PTC4": "PVRTC 4bpp",
    b"PVR2": "PVRTC 2bpp", b"PVR4": "PVRTC 4bpp",
    b"ETC1": "ETC1", b"ETC2": "ETC2", b"ET2A": "ETC2 with alpha", b"ETCA": "ETC2 with alpha",
    b"RGBG": "R8G8_B8G8 (packed 4:2:2)", b"GRGB": "G8R8_G8B8 (packed 4:2:2)",
    b"YUY2": "YUY2 (YUV 4:2:2)", b"UYVY": "UYVY (YUV 4:2:2)",
}

# DXGI_FORMAT codes (DX10 header). A TYPELESS code is read as its UNORM variant: the file does
# not say which view was meant, and UNORM is what tools writing TYPELESS mostly mean.
DXGI_FORMATS = {
    2: "RGBA32F", 10: "RGBA16F", 11: "RGBA16", 16: "RG32F", 27: "RGBA8", 28: "RGBA8",
    29: "RGBA8_SRGB", 34: "RG16F", 35: "RG16", 41: "R32F", 48: "RG8", 49: "RG8", 54: "R16F",
    56: "R16", 60: "R8", 61: "R8", 65: "A8",
    70: "BC1", 71: "BC1", 72: "BC1_SRGB", 73: "BC2", 74: "BC2", 75: "BC2_SRGB",
    76: "BC3", 77: "BC3", 78: "BC3_SRGB", 79: "BC4", 80: "BC4", 81: "BC4S",
    82: "BC5", 83: "BC5", 84: "BC5S", 87: "BGRA8", 88: "BGRX8", 90: "BGRA8", 91: "BGRA8_SRGB",
    92: "BGRX8", 93: "BGRX8_SRGB", 94: "BC6H", 95: "BC6H", 96: "BC6H_SF",
    97: "BC7", 98: "BC7", 99: "BC7_SRGB",
}
# Names of DXGI formats we refuse, so the message says what the file holds.
DXGI_REFUSED_NAMES = {
    1: "R32G32B32A32_TYPELESS", 3: "R32G32B32A32_UINT", 6: "R32G32B32_FLOAT",
    12: "R16G16B16A16_UINT", 13: "R16G16B16A16_SNORM", 24: "R10G10B10A2_UNORM",
    26: "R11G11B10_FLOAT", 30: "R8G8B8A8_UINT", 31: "R8G8B8A8_SNORM", 40: "D32_FLOAT",
    45: "D24_UNORM_S8_UINT", 55: "D16_UNORM", 67: "R9G9B9E5_SHAREDEXP",
    85: "B5G6R5_UNORM", 86: "B5G5R5A1_UNORM", 115: "B4G4R4A4_UNORM",
}
_ASTC_BLOCKS = ["4x4", "5x4", "5x5", "6x5", "6x6", "8x5", "8x6", "8x8",
                "10x5", "10x6", "10x8", "10x10", "12x10", "12x12"]
_DXGI_ASTC_FIRST = 133  # DXGI_FORMAT_ASTC_4X4_TYPELESS; four codes per block size

# Uncompressed legacy formats by (bit count, R, G, B, A masks) and the pixel-format flag family.
MASK_FORMATS = {
    ("rgb", 32, 0xFF, 0xFF00, 0xFF0000, 0xFF000000): "RGBA8",
    ("rgb", 32, 0xFF, 0xFF00, 0xFF0000, 0): "RGBX8",
    ("rgb", 32, 0xFF0000, 0xFF00, 0xFF, 0xFF000000): "BGRA8",
    ("rgb", 32, 0xFF0000, 0xFF00, 0xFF, 0): "BGRX8",
    ("rgb", 32, 0xFFFF, 0xFFFF0000, 0, 0): "RG16",
    ("rgb", 24, 0xFF, 0xFF00, 0xFF0000, 0): "RGB8",
    ("rgb", 24, 0xFF0000, 0xFF00, 0xFF, 0): "BGR8",
    ("rgb", 16, 0xFF, 0xFF00, 0, 0): "RG8",
    ("rgb", 16, 0xFFFF, 0, 0, 0): "R16",
    ("rgb", 8, 0xFF, 0, 0, 0): "R8",
    ("luminance", 8, 0xFF, 0, 0, 0): "L8",
    ("luminance", 16, 0xFF, 0, 0, 0xFF00): "LA8",
    ("luminance", 16, 0xFFFF, 0, 0, 0): "L16",
    ("alpha", 8, 0, 0, 0, 0xFF): "A8",
}
# Packed layouts seen in the wild that we name when refusing them.
MASK_REFUSED_NAMES = {
    (16, 0xF800, 0x7E0, 0x1F, 0): "B5G6R5", (16, 0x7C00, 0x3E0, 0x1F, 0x8000): "B5G5R5A1",
    (16, 0xF00, 0xF0, 0xF, 0xF000): "B4G4R4A4", (32, 0x3FF, 0xFFC00, 0x3FF00000, 0xC0000000):
    "R10G10B10A2", (32, 0x3FF00000, 0xFFC00, 0x3FF, 0xC0000000): "B10G10R10A2",
}


@dataclass
class DDSTexture:
    """A parsed DDS file.

    `levels[layer][mip]` holds the bytes of one mip level, where layer = array_index * faces +
    face (faces in +X, -X, +Y, -Y, +Z, -Z order for cube maps) — the order of the file.
    `format` is a key of FORMATS ('BC1', 'RGBA8_SRGB', ...); `pixel_format` is its entry.
    """

    name: str
    format: str
    width: int
    height: int
    mip_count: int
    faces: int
    array_size: int
    levels: list[list[bytes]] = field(repr=False)

    @property
    def pixel_format(self) -> PixelFormat:
        return FORMATS[self.format]

    @property
    def is_cube(self) -> bool:
        return self.faces == 6

    @property
    def compressed(self) -> bool:
        return self.pixel_format.compressed

    @property
    def srgb(self) -> bool:
        return self.pixel_format.srgb

    @property
    def layers(self) -> int:
        return self.faces * self.array_size

    @property
    def byte_count(self) -> int:
        return sum(len(level) for layer in self.levels for level in layer)

    def level_size(self, level: int) -> tuple[int, int]:
        return mip_size(self.width, level), mip_size(self.height, level)


def mip_size(size: int, level: int) -> int:
    return max(1, size >> level)


def full_chain_length(width: int, height: int) -> int:
    """Levels from width x height down to 1x1: floor(log2(max)) + 1."""
    return max(width, height).bit_length()


# ---------------------------------------------------------------------------------- reading


def load_dds(path: str | os.PathLike, *, max_dimension: int = MAX_DIMENSION) -> DDSTexture:
    """Read and validate a DDS file; any problem with it is a TesseraError naming the file."""
    path = Path(path)
    data = _read_file(path)
    return parse_dds(data, path.name, max_dimension=max_dimension)


def _read_file(path: Path) -> bytes:
    try:
        size = path.stat().st_size
        if size > MAX_TEXTURE_BYTES + DATA_OFFSET + DX10_HEADER_SIZE:
            raise TesseraError(path.name, f"file is {size} bytes, more than any texture tessera "
                                          f"loads ({MAX_TEXTURE_BYTES} bytes of texels)")
        return path.read_bytes()
    except FileNotFoundError:
        raise TesseraError(path, "no such file") from None
    except IsADirectoryError:
        raise TesseraError(path, "is a folder, not a DDS file") from None
    except OSError as exc:
        raise TesseraError(path, f"cannot read: {exc.strerror or exc}") from None


@dataclass(frozen=True)
class _Header:
    flags: int
    height: int
    width: int
    depth: int
    mip_count: int
    pf_size: int
    pf_flags: int
    fourcc: bytes
    bit_count: int
    masks: tuple[int, int, int, int]
    caps2: int


_HEADER = struct.Struct("<7I44x2I4s5I4xI12x")  # size..mipcount, reserved, pixel format, caps
assert _HEADER.size == HEADER_SIZE
_DX10 = struct.Struct("<5I")


def parse_dds(data: bytes, name: str, *, max_dimension: int = MAX_DIMENSION) -> DDSTexture:
    """Parse DDS bytes; `name` is what error messages call the file."""
    data = bytes(data)
    if len(data) < len(MAGIC) or data[:4] != MAGIC:
        found = data[:4]
        raise TesseraError(name, f"not a DDS file (starts with {found!r}, expected {MAGIC!r})")
    if len(data) < DATA_OFFSET:
        raise TesseraError(name, f"truncated: {len(data)} bytes, a DDS header needs {DATA_OFFSET}")
    header = _unpack_header(data, name)
    _check_dimensions(header, name, max_dimension)
    offset = DATA_OFFSET
    if header.pf_flags & DDPF_FOURCC and header.fourcc == b"DX10":
        if len(data) < DATA_OFFSET + DX10_HEADER_SIZE:
            raise TesseraError(name, f"truncated: {len(data)} bytes, a DDS file with a DX10 header "
                                     f"needs {DATA_OFFSET + DX10_HEADER_SIZE}")
        format_name, faces, array_size = _read_dx10(data, header, name)
        offset += DX10_HEADER_SIZE
    else:
        format_name = _legacy_format(header, name)
        faces, array_size = _legacy_faces(header, name), 1
    if faces == 6 and header.width != header.height:
        raise TesseraError(name, f"cube map faces must be square, not {header.width}x{header.height}")
    mip_count = _mip_count(header, name)
    levels = _slice_levels(data, offset, name, FORMATS[format_name], header.width,
                           header.height, mip_count, faces * array_size)
    return DDSTexture(name, format_name, header.width, header.height, mip_count, faces,
                      array_size, levels)


def _unpack_header(data: bytes, name: str) -> _Header:
    (size, flags, height, width, _pitch, depth, mips, pf_size, pf_flags, fourcc, bits,
     r, g, b, a, caps2) = _HEADER.unpack_from(data, len(MAGIC))
    if size != HEADER_SIZE:
        raise TesseraError(name, f"header size is {size}, a DDS header is {HEADER_SIZE} bytes")
    if pf_size != PIXEL_FORMAT_SIZE:
        raise TesseraError(name, f"pixel-format size is {pf_size}, expected {PIXEL_FORMAT_SIZE}")
    return _Header(flags, height, width, depth, mips, pf_size, pf_flags, fourcc, bits,
                   (r, g, b, a), caps2)


def _check_dimensions(header: _Header, name: str, max_dimension: int) -> None:
    for label, value in (("width", header.width), ("height", header.height)):
        if value == 0:
            raise TesseraError(name, f"{label} is 0")
        if value > max_dimension:
            raise TesseraError(name, f"{label} {value} is larger than the limit of {max_dimension}")
    is_volume = header.caps2 & DDSCAPS2_VOLUME or (header.flags & DDSD_DEPTH and header.depth > 1)
    if is_volume:
        raise TesseraError(name, f"volume (3D) textures are not supported (depth {header.depth})")


def _mip_count(header: _Header, name: str) -> int:
    """The declared count, 1 when the flag or the count is absent; longer than the chain is an
    error (clamping would hide a corrupt header and misplace every later face)."""
    declared = header.mip_count if header.flags & DDSD_MIPMAPCOUNT else 0
    count = max(1, declared)
    longest = full_chain_length(header.width, header.height)
    if count > longest:
        raise TesseraError(name, f"declares {count} mip levels, but a {header.width}x{header.height}"
                                 f" texture has at most {longest}")
    return count


def _legacy_faces(header: _Header, name: str) -> int:
    if not header.caps2 & DDSCAPS2_CUBEMAP:
        return 1
    if header.caps2 & DDSCAPS2_CUBEMAP_ALL_FACES != DDSCAPS2_CUBEMAP_ALL_FACES:
        raise TesseraError(name, "cube map without all six faces is not supported")
    return 6


def _read_dx10(data: bytes, header: _Header, name: str) -> tuple[str, int, int]:
    dxgi, dimension, misc, array_size, _misc2 = _DX10.unpack_from(data, DATA_OFFSET)
    format_name = _dxgi_format(dxgi, name)
    if dimension == DX10_DIMENSION_TEXTURE3D:
        raise TesseraError(name, "volume (3D) textures are not supported")
    if dimension not in (DX10_DIMENSION_TEXTURE1D, DX10_DIMENSION_TEXTURE2D):
        raise TesseraError(name, f"DX10 resource dimension {dimension} is not a texture")
    if dimension == DX10_DIMENSION_TEXTURE1D and header.height != 1:
        raise TesseraError(name, f"1D texture with height {header.height}")
    if array_size == 0:
        raise TesseraError(name, "DX10 array size is 0")
    if array_size > MAX_ARRAY_SIZE:
        raise TesseraError(name, f"array size {array_size} is larger than the limit of {MAX_ARRAY_SIZE}")
    faces = 6 if misc & DX10_MISC_TEXTURECUBE else 1
    return format_name, faces, array_size


def _dxgi_format(code: int, name: str) -> str:
    if code in DXGI_FORMATS:
        return DXGI_FORMATS[code]
    if _DXGI_ASTC_FIRST <= code < _DXGI_ASTC_FIRST + 4 * len(_ASTC_BLOCKS):
        block = _ASTC_BLOCKS[(code - _DXGI_ASTC_FIRST) // 4]
        raise TesseraError(name, f"ASTC {block} (DXGI format {code}) is not an OpenGL 4.3 core format")
    described = DXGI_REFUSED_NAMES.get(code)
    what = f"DXGI format {code} ({described})" if described else f"unknown DXGI format {code}"
    raise TesseraError(name, f"{what} is not supported")


def _legacy_format(header: _Header, name: str) -> str:
    flags = header.pf_flags
    if flags & DDPF_FOURCC:
        return _fourcc_format(header.fourcc, name)
    if flags & DDPF_YUV:
        raise TesseraError(name, "YUV pixel formats are not supported")
    if flags & DDPF_BUMPDUDV:
        raise TesseraError(name, "signed bump (DUDV) pixel formats are not supported")
    family = ("rgb" if flags & DDPF_RGB else "luminance" if flags & DDPF_LUMINANCE
              else "alpha" if flags & DDPF_ALPHA else None)
    if family is None:
        raise TesseraError(name, f"pixel format has neither a FourCC nor channel masks (flags 0x{flags:x})")
    masks = header.masks if flags & (DDPF_ALPHAPIXELS | DDPF_ALPHA) else (*header.masks[:3], 0)
    key = (family, header.bit_count, *masks)
    if key in MASK_FORMATS:
        return MASK_FORMATS[key]
    layout = MASK_REFUSED_NAMES.get((header.bit_count, *masks))
    described = f" ({layout})" if layout else ""
    r, g, b, a = masks
    raise TesseraError(name, f"uncompressed layout{described} with {header.bit_count} bits, masks "
                             f"R 0x{r:x} G 0x{g:x} B 0x{b:x} A 0x{a:x} is not supported")


def _fourcc_format(fourcc: bytes, name: str) -> str:
    if fourcc in FOURCC_FORMATS:
        return FOURCC_FORMATS[fourcc]
    code = int.from_bytes(fourcc, "little")
    if code in D3DFMT_FORMATS:
        return D3DFMT_FORMATS[code]
    shown = _show_fourcc(fourcc)
    if fourcc[:2] == b"AS":
        raise TesseraError(name, f"{_astc_name(fourcc)} (FourCC {shown}) is not an OpenGL 4.3 core format")
    if fourcc in FOURCC_REFUSED:
        raise TesseraError(name, f"{FOURCC_REFUSED[fourcc]} (FourCC {shown}) is not an OpenGL 4.3 core format")
    raise TesseraError(name, f"unknown FourCC {shown}")


def _astc_name(fourcc: bytes) -> str:
    """'AS44' -> 'ASTC 4x4'; block digits past 9 are not spelled consistently, so just 'ASTC'."""
    w, h = chr(fourcc[2]), chr(fourcc[3])
    return f"ASTC {w}x{h}" if w.isdigit() and h.isdigit() else "ASTC"


def _show_fourcc(fourcc: bytes) -> str:
    if all(32 <= c < 127 for c in fourcc):
        return f"'{fourcc.decode('ascii')}'"
    return f"0x{int.from_bytes(fourcc, 'little'):08x}"


def _slice_levels(data: bytes, offset: int, name: str, fmt: PixelFormat, width: int,
                  height: int, mip_count: int, layers: int) -> list[list[bytes]]:
    sizes = [fmt.level_bytes(mip_size(width, m), mip_size(height, m)) for m in range(mip_count)]
    needed = sum(sizes) * layers
    if needed > MAX_TEXTURE_BYTES:
        raise TesseraError(name, f"texel data of {needed} bytes is more than the limit of "
                                 f"{MAX_TEXTURE_BYTES}")
    present = len(data) - offset
    if present < needed:
        raise TesseraError(name, f"truncated: {fmt.name} {width}x{height}, {mip_count} levels, "
                                 f"{layers} layer(s) need {needed} bytes of texels, the file has {present}")
    levels = []
    for _ in range(layers):
        layer = []
        for size in sizes:
            layer.append(data[offset:offset + size])
            offset += size
        levels.append(layer)
    return levels


def inspect_dds(path: str | os.PathLike) -> dict:
    """The figures `tessera inspect` shows; `bytes` counts texel data (all layers and levels)."""
    tex = load_dds(path)
    return {
        "format": tex.format, "width": tex.width, "height": tex.height, "levels": tex.mip_count,
        "faces": tex.faces, "layers": tex.array_size, "compressed": tex.compressed,
        "srgb": tex.srgb, "bytes": tex.byte_count,
    }


# ---------------------------------------------------------------------------------- writing

# What write_dds produces: format -> (channels it takes, numpy dtype).
WRITABLE = {"RGBA8": (4, np.uint8), "RG8": (2, np.uint8), "R8": (1, np.uint8),
            "R16": (1, np.uint16), "BC1": (4, np.uint8), "BC3": (4, np.uint8),
            "BC4": (1, np.uint8), "BC5": (2, np.uint8), "BC7": (4, np.uint8)}
# Formats written with a legacy FourCC header (readable by old tools); the rest get DX10.
_WRITE_FOURCC = {"BC1": b"DXT1", "BC3": b"DXT5", "BC4": b"ATI1", "BC5": b"ATI2"}
_WRITE_DXGI = {"RGBA8": 28, "RG8": 49, "R8": 61, "R16": 56, "BC7": 98}


def write_dds(path: str | os.PathLike, image: np.ndarray, format: str, mipmaps: bool = True) -> Path:
    """Write an (H, W, C) or (H, W) uint8/uint16 image as DDS, with a box-filtered mip chain.

    For the baker (trusted input): a wrong format or array is a bug, so it raises ValueError.
    Block formats are compressed with etcpak. The file is written atomically.
    """
    from tessera.io import atomic_write

    if format not in WRITABLE:
        raise ValueError(f"write_dds cannot write {format!r}; it writes {sorted(WRITABLE)}")
    pixels = _channels_for(np.asarray(image), format)
    from tessera.assets.images import mip_chain

    chain = mip_chain(pixels) if mipmaps else [pixels]
    payload = b"".join(_encode_level(level, format) for level in chain)
    height, width = pixels.shape[:2]
    return atomic_write(path, dds_header(format, width, height, len(chain)) + payload)


def _channels_for(image: np.ndarray, format: str) -> np.ndarray:
    channels, dtype = WRITABLE[format]
    if image.ndim == 2:
        image = image[:, :, None]
    if image.ndim != 3 or image.shape[0] == 0 or image.shape[1] == 0:
        raise ValueError(f"write_dds needs an (H, W, C) image, got shape {image.shape}")
    if image.dtype != dtype:
        raise ValueError(f"{format} is written from {np.dtype(dtype).name}, got {image.dtype}")
    have = image.shape[2]
    if have == 3 and channels == 4:
        opaque = np.full(image.shape[:2] + (1,), np.iinfo(dtype).max, dtype)
        image = np.concatenate([image, opaque], axis=2)
    elif have < channels:
        raise ValueError(f"{format} needs {channels} channels, the image has {have}")
    return np.ascontiguousarray(image[:, :, :channels])


def _encode_level(level: np.ndarray, format: str) -> bytes:
    if not FORMATS[format].compressed:
        return level.astype("<" + level.dtype.str[1:], copy=False).tobytes()
    import etcpak

    rgba = _pad_to_blocks(_as_rgba(level))
    height, width = rgba.shape[:2]
    raw = rgba.tobytes()
    if format == "BC7":
        return etcpak.compress_bc7(raw, width, height, None)
    return getattr(etcpak, f"compress_{format.lower()}")(raw, width, height)


def _as_rgba(level: np.ndarray) -> np.ndarray:
    """etcpak takes RGBA8: BC4 reads R, BC5 reads R and G."""
    height, width, channels = level.shape
    if channels == 4:
        return level
    rgba = np.zeros((height, width, 4), np.uint8)
    rgba[:, :, :channels] = level
    rgba[:, :, 3] = 255
    return rgba


def _pad_to_blocks(rgba: np.ndarray) -> np.ndarray:
    """Edge-replicate to whole 4x4 blocks (etcpak needs them; texels past the edge are unused)."""
    height, width = rgba.shape[:2]
    pad_y, pad_x = (-height) % 4, (-width) % 4
    if pad_x == 0 and pad_y == 0:
        return np.ascontiguousarray(rgba)
    return np.pad(rgba, ((0, pad_y), (0, pad_x), (0, 0)), mode="edge")


def dds_header(format: str, width: int, height: int, mip_count: int) -> bytes:
    """MAGIC + DDS_HEADER (+ DX10 header) for a 2D texture written by write_dds."""
    fmt = FORMATS[format]
    flags = 0x1 | 0x2 | 0x4 | 0x1000  # CAPS | HEIGHT | WIDTH | PIXELFORMAT
    flags |= 0x80000 if fmt.compressed else 0x8  # LINEARSIZE or PITCH
    caps = 0x1000  # TEXTURE
    if mip_count > 1:
        flags |= DDSD_MIPMAPCOUNT
        caps |= 0x8 | 0x400000  # COMPLEX | MIPMAP
    pitch = fmt.level_bytes(width, height) if fmt.compressed else width * fmt.pixel_bytes
    if format in _WRITE_FOURCC:
        pixel_format = struct.pack("<II4s5I", PIXEL_FORMAT_SIZE, DDPF_FOURCC, _WRITE_FOURCC[format],
                                   0, 0, 0, 0, 0)
        extra = b""
    elif format == "RGBA8":
        pixel_format = struct.pack("<II4s5I", PIXEL_FORMAT_SIZE, DDPF_RGB | DDPF_ALPHAPIXELS, b"\0" * 4,
                                   32, 0xFF, 0xFF00, 0xFF0000, 0xFF000000)
        extra = b""
    else:
        pixel_format = struct.pack("<II4s5I", PIXEL_FORMAT_SIZE, DDPF_FOURCC, b"DX10", 0, 0, 0, 0, 0)
        extra = _DX10.pack(_WRITE_DXGI[format], DX10_DIMENSION_TEXTURE2D, 0, 1, 0)
    header = struct.pack("<7I44x", HEADER_SIZE, flags, height, width, pitch, 0, mip_count)
    header += pixel_format + struct.pack("<4I4x", caps, 0, 0, 0)
    assert len(header) == HEADER_SIZE
    return MAGIC + header + extra
