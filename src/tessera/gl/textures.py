"""Texture upload: DDS (block-compressed levels go to the GPU compressed) and decoded images.

moderngl cannot upload compressed data, so BC levels go through PyOpenGL's
glCompressedTexImage2D, one call per mip level, and the GL texture is then wrapped with
`ctx.external_texture`. moderngl never deletes an external texture, so the wrapper returned
here is an `OwnedTexture`: its release() deletes the GL texture once (a second call does
nothing). Uncompressed DDS data and images become ordinary moderngl textures, every mip level
written from the file (none regenerated on the GPU).

All textures: trilinear filtering when there are mips, repeat wrap, the renderer's maximum
anisotropy (up to MAX_ANISOTROPY), labelled with the file name for debuggers. Rows are top row
first, as stored in the files, so UVs have v = 0 at the top of the image. BC5 normal maps
carry x and y only: the shader rebuilds z = sqrt(1 - x^2 - y^2).
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

import moderngl
import numpy as np

from tessera.assets.dds import FORMATS, DDSTexture, PixelFormat, load_dds
from tessera.assets.images import ImageData, load_image
from tessera.errors import TesseraError
from tessera.gl.debug import label

MAX_ANISOTROPY = 16.0
DDS_SUFFIXES = (".dds",)

_GL_TEXTURE_2D = 0x0DE1
_GL_TEXTURE0 = 0x84C0
_GL_TEXTURE_BINDING_2D = 0x8069
_GL_TEXTURE_BASE_LEVEL = 0x813C
_GL_TEXTURE_MAX_LEVEL = 0x813D
_GL_NO_ERROR = 0


@contextmanager
def bound_on_scratch_unit(GL, ctx: moderngl.Context, glo: int):
    """Bind 2D texture `glo` for raw GL calls on moderngl's scratch unit
    (ctx.default_texture_unit, where moderngl itself binds to write), so the units passes use
    keep their textures; that unit's previous binding comes back afterwards."""
    GL.glActiveTexture(_GL_TEXTURE0 + ctx.default_texture_unit)
    previous = int(GL.glGetIntegerv(_GL_TEXTURE_BINDING_2D))
    GL.glBindTexture(_GL_TEXTURE_2D, glo)
    try:
        yield
    finally:
        GL.glBindTexture(_GL_TEXTURE_2D, previous)


def read_red(texture: moderngl.Texture, level: int = 0) -> np.ndarray:
    """One level's red channel as float32 rows: the driver converts any format, compressed ones
    included (moderngl's read() returns the stored bytes only)."""
    from OpenGL import GL

    width, height = max(1, texture.size[0] >> level), max(1, texture.size[1] >> level)
    pixels = bytearray(width * height * 4)
    with bound_on_scratch_unit(GL, texture.ctx, texture.glo):
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 4)
        GL.glGetTexImage(_GL_TEXTURE_2D, level, _GL_FORMATS[1], _GL_TYPES["f4"], pixels)
    return np.frombuffer(bytes(pixels), dtype=np.float32).reshape(height, width)


class OwnedTexture(moderngl.Texture):
    """A moderngl texture around a GL texture tessera created itself; release() deletes it.

    `format` is the PixelFormat it holds; reading a compressed one back needs glGetTexImage
    (moderngl's read() assumes uncompressed storage).
    """

    def release(self) -> None:
        glo = self._glo
        already_released = isinstance(self.mglo, moderngl.InvalidObject)
        super().release()
        if not already_released and glo:
            self._gl.glDeleteTextures(1, [glo])


def load_texture(glcontext, path: str | os.PathLike, *, srgb: bool | None = None) -> moderngl.Texture:
    """Load a .dds or an image file into a texture.

    srgb=None keeps what the file says: a DDS's format, or for images colour = sRGB and grey
    (height maps, masks) = linear. True/False asks for sRGB or linear sampling of the same
    data; a format with no sRGB variant (BC4/BC5, floats) is refused with srgb=True.
    """
    path = Path(path)
    if path.suffix.lower() in DDS_SUFFIXES:
        return upload_dds(glcontext, load_dds(path), srgb=srgb)
    return upload_image(glcontext, load_image(path), srgb=srgb)


def upload_dds(glcontext, tex: DDSTexture, *, srgb: bool | None = None) -> moderngl.Texture:
    fmt = _sampled_format(tex, srgb)
    _check_supported(glcontext, tex.name, fmt, tex.width, tex.height)
    if tex.layers != 1:
        what = "cube map" if tex.is_cube else f"texture array of {tex.array_size}"
        raise TesseraError(tex.name, f"is a {what}; tessera samples 2D textures only")
    sizes = [tex.level_size(level) for level in range(tex.mip_count)]
    if fmt.compressed:
        texture = _upload_compressed(glcontext, tex.name, fmt, sizes, tex.levels[0])
    else:
        texture = _upload_uncompressed(glcontext.ctx, fmt, sizes, tex.levels[0])
    _set_sampling(texture, tex.mip_count)
    label(texture, tex.name)
    return texture


def upload_image(glcontext, img: ImageData, *, srgb: bool | None = None) -> moderngl.Texture:
    fmt = FORMATS["RGBA8_SRGB" if (img.srgb if srgb is None else srgb) else "RGBA8"]
    _check_supported(glcontext, img.name, fmt, img.width, img.height)
    sizes = [(level.shape[1], level.shape[0]) for level in img.levels]
    texture = _upload_uncompressed(glcontext.ctx, fmt, sizes, [lvl.tobytes() for lvl in img.levels])
    _set_sampling(texture, img.mip_count)
    label(texture, img.name)
    return texture


def _sampled_format(tex: DDSTexture, srgb: bool | None) -> PixelFormat:
    fmt = tex.pixel_format
    if srgb is None or srgb == fmt.srgb:
        return fmt
    if fmt.srgb_twin is None:
        raise TesseraError(tex.name, f"{fmt.name} has no {'sRGB' if srgb else 'linear'} variant")
    return FORMATS[fmt.srgb_twin]


def _check_supported(glcontext, name: str, fmt: PixelFormat, width: int, height: int) -> None:
    caps = glcontext.caps
    if max(width, height) > caps.max_texture_size:
        raise TesseraError(name, f"{width}x{height} is larger than this renderer's maximum texture "
                                 f"size {caps.max_texture_size}")
    if fmt.extension and not caps.extensions.get(fmt.extension, False):
        raise TesseraError(name, f"{fmt.name} needs the {fmt.extension.upper()} texture compression "
                                 f"extension, which {caps.renderer} does not offer")


def _upload_compressed(glcontext, name: str, fmt: PixelFormat, sizes, levels) -> OwnedTexture:
    """One glCompressedTexImage2D per level, bound on moderngl's scratch unit."""
    GL = glcontext.GL
    _clear_gl_errors(GL)  # so a failure below is this upload's, not an earlier call's
    glo = int(GL.glGenTextures(1))
    with bound_on_scratch_unit(GL, glcontext.ctx, glo):
        for level, ((width, height), data) in enumerate(zip(sizes, levels)):
            # PyOpenGL's wrapper takes the data and passes len(data) as imageSize itself.
            GL.glCompressedTexImage2D(_GL_TEXTURE_2D, level, fmt.gl_internal_format, width, height,
                                      0, data)
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_BASE_LEVEL, 0)
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_MAX_LEVEL, len(sizes) - 1)
        error = GL.glGetError()
    if error != _GL_NO_ERROR:
        GL.glDeleteTextures(1, [glo])
        raise TesseraError(name, f"the driver refused the {fmt.name} data (GL error 0x{error:x})")
    texture = glcontext.ctx.external_texture(glo, sizes[0], fmt.components, 0, "f1")
    texture.__class__ = OwnedTexture
    texture._gl = GL
    texture.format = fmt
    return texture


def _clear_gl_errors(GL) -> None:
    """Earlier errors were already reported through KHR_debug; glGetError keeps a few flags."""
    for _ in range(8):
        if GL.glGetError() == _GL_NO_ERROR:
            return


def _upload_uncompressed(ctx: moderngl.Context, fmt: PixelFormat, sizes, levels) -> moderngl.Texture:
    """Level 0 with the texture, then each further level defined with the file's own data
    (define_levels), never generated: the file's mips are what it asked for."""
    texture = ctx.texture(sizes[0], fmt.components, levels[0], dtype=fmt.dtype,
                          internal_format=fmt.gl_internal_format)
    define_levels(texture, sizes, levels, fmt.gl_internal_format, fmt.components, fmt.dtype)
    if fmt.swizzle != "RGBA":
        texture.swizzle = fmt.swizzle
    return texture


# moderngl dtype -> GL pixel type of the data we hand over.
_GL_TYPES = {"f1": 0x1401, "nu1": 0x1401, "u1": 0x1401, "nu2": 0x1403, "u2": 0x1403, "f2": 0x140B, "f4": 0x1406}
_GL_UNSIGNED_INTEGER_FORMATS = {1: 0x8D94, 2: 0x8228, 3: 0x8D98, 4: 0x8D99}  # GL_RED_INTEGER ...
_GL_FORMATS = {1: 0x1903, 2: 0x8227, 3: 0x1907, 4: 0x1908}  # GL_RED, GL_RG, GL_RGB, GL_RGBA


def define_levels(texture: moderngl.Texture, sizes, levels, internal_format: int | None, components: int, dtype: str) -> None:
    """Define mip levels 1..n-1 of `texture` (level 0 exists) from data, one glTexImage2D each,
    and set GL_TEXTURE_MAX_LEVEL. Faster than moderngl's build_mipmaps + overwrite, whose
    glGenerateMipmap computes every level only to have it replaced (~60 ms a 512^2 texture
    on llvmpipe)."""
    if len(levels) <= 1:
        return
    from OpenGL import GL

    gl_format = (_GL_UNSIGNED_INTEGER_FORMATS if dtype in ("u1", "u2") else _GL_FORMATS)[components]
    gl_type = _GL_TYPES[dtype]
    internal = internal_format
    with bound_on_scratch_unit(GL, texture.ctx, texture.glo):
        GL.glPixelStorei(GL.GL_UNPACK_ALIGNMENT, 1)
        if internal is None:
            internal = int(GL.glGetTexLevelParameteriv(_GL_TEXTURE_2D, 0, GL.GL_TEXTURE_INTERNAL_FORMAT))
        for level in range(1, len(levels)):
            width, height = sizes[level]
            GL.glTexImage2D(_GL_TEXTURE_2D, level, internal, width, height, 0, gl_format, gl_type, levels[level])
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_BASE_LEVEL, 0)
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_MAX_LEVEL, len(levels) - 1)


def _set_sampling(texture: moderngl.Texture, mip_count: int) -> None:
    minify = moderngl.LINEAR_MIPMAP_LINEAR if mip_count > 1 else moderngl.LINEAR
    texture.filter = (minify, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = True
    if texture.ctx.max_anisotropy > 1.0:
        texture.anisotropy = min(MAX_ANISOTROPY, texture.ctx.max_anisotropy)


_GL_TEXTURE_WIDTH = 0x1000
_GL_TEXTURE_HEIGHT = 0x1001
_GL_UNSIGNED_BYTE = 0x1401
_GL_READ_FORMATS = _GL_FORMATS  # glGetTexImage takes the same GL_RED ... GL_RGBA


def is_compressed(texture: moderngl.Texture) -> bool:
    fmt = getattr(texture, "format", None)
    return isinstance(texture, OwnedTexture) and fmt is not None and fmt.compressed


def decompressed_copy(glcontext, texture: moderngl.Texture) -> moderngl.Texture:
    """The same 8-bit texture stored uncompressed, every level decoded by the driver itself
    (glGetTexImage), never by our code. For software rasterizers: llvmpipe decodes a BC block
    on every texel fetch, which made BC7/BC5 sampling ~30x slower than RGBA8 in our scene.
    Float block formats (BC6H) are returned unchanged."""
    fmt = texture.format
    if fmt.dtype != "f1" or fmt.components not in _GL_READ_FORMATS:
        return texture
    GL = glcontext.GL
    levels, sizes = [], []
    with bound_on_scratch_unit(GL, glcontext.ctx, texture.glo):
        for level in range(32):
            width = int(GL.glGetTexLevelParameteriv(_GL_TEXTURE_2D, level, _GL_TEXTURE_WIDTH))
            height = int(GL.glGetTexLevelParameteriv(_GL_TEXTURE_2D, level, _GL_TEXTURE_HEIGHT))
            if width == 0 or height == 0:
                break
            pixels = bytearray(width * height * fmt.components)
            GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
            GL.glGetTexImage(_GL_TEXTURE_2D, level, _GL_READ_FORMATS[fmt.components], _GL_UNSIGNED_BYTE, pixels)
            levels.append(bytes(pixels))
            sizes.append((width, height))
    internal = 0x8C43 if fmt.srgb and fmt.components == 4 else None  # GL_SRGB8_ALPHA8
    copy = glcontext.ctx.texture(sizes[0], fmt.components, levels[0], alignment=1, internal_format=internal)
    define_levels(copy, sizes, levels, internal, fmt.components, "f1")
    copy.filter = texture.filter
    copy.repeat_x, copy.repeat_y = texture.repeat_x, texture.repeat_y
    copy.anisotropy = texture.anisotropy
    label(copy, f"{texture.label or 'texture'} (decoded for a software rasterizer)")
    return copy
