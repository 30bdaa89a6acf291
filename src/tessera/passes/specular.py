"""Specular light: normalised Blinn-Phong, a variant of the lit pass (shaders/specular/).

Per material `specular_color` (k_s, 0 = matte) and `shininess` (n) from the scene file; the
lobe is scaled by (n + 8) / (8 pi) and multiplied by N.L (specular.glsl says why), applied to
the sun and to every point and spot light, with the normal-mapped normal when normal mapping
is on. In shadow a light's highlight goes with its visibility (no darkening floor: the seed's
0.25 stands for bounced diffuse light, which makes no highlight).
"""

from __future__ import annotations

import math


def defines(enabled: bool) -> dict:
    return {"SPECULAR": True} if enabled else {}


def lobe(n_dot_h: float, n_dot_l: float, shininess: float) -> float:
    """specular.glsl's factor on k_s x I_l, in Python for the analytic tests."""
    if n_dot_l <= 0.0:
        return 0.0
    return (shininess + 8.0) / (8.0 * math.pi) * max(n_dot_h, 0.0) ** shininess * n_dot_l
