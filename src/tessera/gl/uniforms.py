"""Setting uniforms by name, tolerating those a variant compiled out.

GLSL compilers drop unused uniforms, and which ones are unused depends on the `#define`
variant, so every pass sets what it knows and this helper skips what the program lacks.
"""

from __future__ import annotations

from pyglm import glm
import numpy as np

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
