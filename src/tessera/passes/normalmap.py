"""Normal mapping (the `normalmap` technique): a variant of the lit pass
(shaders/normalmap/normalmap.glsl).

Objects without a normal map get a flat one (0.5, 0.5, 1), so the path is the same for all.
"""

from __future__ import annotations

from tessera.passes.technique import THESIS, Technique

NORMAL_MAP_UNIT = 2


class NormalMap(Technique):
    """The material's normal map replaces the surface normal (tangent space -> world by TBN)."""

    name = "normalmap"
    summary = "the material's normal map, tangent space to world by the TBN frame, replaces the surface normal"
    short = "N"
    bench = THESIS
    lit_files = ("normalmap/normalmap.glsl",)
    hooks = {"normal": "normalmap_normal"}


TECHNIQUE = NormalMap
