"""Setting uniforms by name, tolerating those a variant compiled out.

GLSL compilers drop unused uniforms, and which ones are unused depends on the `#define`
variant, so every pass sets what it knows and this helper skips what the program lacks.
"""

from __future__ import annotations

from pyglm import glm
import numpy as np

from tessera.gl.debug import label

_GLM_TYPES = (glm.mat4, glm.mat3, glm.vec2, glm.vec3, glm.vec4)


def set_uniforms(program, values: dict) -> None:
    for name, value in values.items():
        member = program.get(name, None)
        if member is None:
            continue
        if isinstance(value, _GLM_TYPES):
            member.write(value.to_bytes())
        elif isinstance(value, np.ndarray):
            member.write(value.astype(np.float32, copy=False).tobytes())
        elif isinstance(value, bool):
            member.value = int(value)
        else:
            member.value = value


class UniformBlock:
    """A uniform buffer (std140 bytes packed by its owner) bound to one binding point, written
    only when its contents change, so an unchanged frame uploads nothing."""

    def __init__(self, ctx, reserve: int, binding: int, name: str):
        self.buffer = ctx.buffer(reserve=reserve, dynamic=True)
        self.binding = binding
        self.uploaded = b""
        label(self.buffer, name)

    def upload_and_bind(self, data: bytes) -> None:
        if data != self.uploaded:
            self.buffer.write(data)
            self.uploaded = data
        self.buffer.bind_to_uniform_block(self.binding)

    def release(self) -> None:
        self.buffer.release()
