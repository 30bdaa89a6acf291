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
from pathlib import Path

import moderngl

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
    """One glCompressedTexImage2D per level, bound on moderngl's scratch unit
    (ctx.default_texture_unit, where moderngl itself binds to write), so the units passes use
    keep their textures; that unit's previous binding is restored."""
    GL = glcontext.GL
    _clear_gl_errors(GL)  # so a failure below is this upload's, not an earlier call's
    GL.glActiveTexture(_GL_TEXTURE0 + glcontext.ctx.default_texture_unit)
    previous = int(GL.glGetIntegerv(_GL_TEXTURE_BINDING_2D))
    glo = int(GL.glGenTextures(1))
    GL.glBindTexture(_GL_TEXTURE_2D, glo)
    try:
        for level, ((width, height), data) in enumerate(zip(sizes, levels)):
            # PyOpenGL's wrapper takes the data and passes len(data) as imageSize itself.
            GL.glCompressedTexImage2D(_GL_TEXTURE_2D, level, fmt.gl_internal_format, width, height,
                                      0, data)
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_BASE_LEVEL, 0)
        GL.glTexParameteri(_GL_TEXTURE_2D, _GL_TEXTURE_MAX_LEVEL, len(sizes) - 1)
        error = GL.glGetError()
    finally:
        GL.glBindTexture(_GL_TEXTURE_2D, previous)
    if error != _GL_NO_ERROR:
        GL.glDeleteTextures(1, [glo])
        raise TesseraError(name, f"the driver refused the {fmt.name} data (GL error 0x{error:x})")
    texture = glcontext.ctx.external_texture(glo, sizes[0], fmt.components, 0, "f1")
    texture.__class__ = OwnedTexture
    texture._gl = GL
    return texture


def _clear_gl_errors(GL) -> None:
    """Earlier errors were already reported through KHR_debug; glGetError keeps a few flags."""
    for _ in range(8):
        if GL.glGetError() == _GL_NO_ERROR:
            return


def _upload_uncompressed(ctx: moderngl.Context, fmt: PixelFormat, sizes, levels) -> moderngl.Texture:
    """Level 0 with the texture, then build_mipmaps to allocate levels 1..n-1 (and set
    GL_TEXTURE_MAX_LEVEL), each then overwritten with the file's own level."""
    texture = ctx.texture(sizes[0], fmt.components, levels[0], dtype=fmt.dtype,
                          internal_format=fmt.gl_internal_format)
    if len(levels) > 1:
        texture.build_mipmaps(0, len(levels) - 1)
        for level in range(1, len(levels)):
            texture.write(levels[level], level=level)
    if fmt.swizzle != "RGBA":
        texture.swizzle = fmt.swizzle
    return texture


def _set_sampling(texture: moderngl.Texture, mip_count: int) -> None:
    minify = moderngl.LINEAR_MIPMAP_LINEAR if mip_count > 1 else moderngl.LINEAR
    texture.filter = (minify, moderngl.LINEAR)
    texture.repeat_x = texture.repeat_y = True
    if texture.ctx.max_anisotropy > 1.0:
        texture.anisotropy = min(MAX_ANISOTROPY, texture.ctx.max_anisotropy)
