"""Normal mapping: a variant of the lit pass (shaders/normalmap/normalmap.glsl).

Objects without a normal map get a flat one (0.5, 0.5, 1), so the path is the same for all.
"""

from __future__ import annotations

NORMAL_MAP_UNIT = 2


def defines(enabled: bool) -> dict:
    return {"NORMALMAP": True} if enabled else {}
