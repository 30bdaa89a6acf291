"""The images a material's maps name, decoded without GL (for the upload and for `inspect`).

A `TextureRef` names a file or an image the model file embeds (`Mesh.images`). Either is
decoded by the loaders the scene's own textures use (DDS by tessera.assets.dds, PNG/JPEG/TGA
by tessera.assets.images), so an embedded image is refused for exactly the reasons a file
would be. Every failure is one line naming the model file, the material, the map and the
image: ``spider.obj: material 'Skin': albedo texture '.\\wal67ar_small.jpg': no such file``.
"""

from __future__ import annotations

import os
from pathlib import Path

from tessera.errors import TesseraError
from tessera.scene.material import EmbeddedImage, TextureRef

DDS_MAGIC = b"DDS "
FILE_SUFFIXES = (".dds", ".png", ".jpg", ".jpeg", ".tga")


def read_map(ref: TextureRef, images: dict[str, EmbeddedImage]):
    """The decoded image (an ImageData, or a DDSTexture) `ref` names."""
    if ref.embedded is not None:
        image = images.get(ref.embedded)
        if image is None:
            known = ", ".join(f"embedded:{name}" for name in images) or "none"
            raise TesseraError(ref.shown, f"the model file holds no such image (it holds: {known})")
        return _decode_bytes(image.data, ref.embedded)
    path = Path(ref.path)
    if path.suffix.lower() not in FILE_SUFFIXES:
        raise TesseraError(ref.shown, f"unsupported texture format '{path.suffix or 'no extension'}' "
                                      f"(tessera reads {', '.join(FILE_SUFFIXES)})")
    if not path.is_file():
        raise TesseraError(ref.shown, f"no such file (looked for {_shown(path)})")
    if path.suffix.lower() == ".dds":
        from tessera.assets.dds import load_dds

        return load_dds(path)
    from tessera.assets.images import load_image

    return load_image(path)


def _decode_bytes(data: bytes, name: str):
    if data[:4] == DDS_MAGIC:
        from tessera.assets.dds import parse_dds

        return parse_dds(data, name)
    from tessera.assets.images import decode_image

    return decode_image(data, name)


def map_error(source, material: str, key: str, ref: TextureRef, error: TesseraError) -> TesseraError:
    """`error` (about one image) as a line about the model file's material."""
    return TesseraError(source, f"material '{material}': {key} texture '{ref.shown}': {error.reason}")


def _shown(path: Path) -> str:
    try:
        return os.path.relpath(path)
    except ValueError:
        return str(path)
