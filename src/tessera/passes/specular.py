"""Specular light (the `specular` technique): normalised Blinn-Phong, a variant of the lit pass
(shaders/specular/).

Per material `specular_color` (k_s, 0 = matte) and `shininess` (n) from the scene file or the
model's material (OBJ Ks/Ns, FBX specular colour, factor and exponent); the
lobe is scaled by (n + 8) / (8 pi) and multiplied by N.L (specular.glsl says why), applied to
the sun and to every point and spot light, with the normal-mapped normal when normal mapping
is on. In shadow a light's highlight goes with its visibility (no darkening floor: the seed's
0.25 stands for bounced diffuse light, which makes no highlight).
"""

from __future__ import annotations

import math

from pyglm import glm

from tessera.passes.technique import Technique

SPECULAR_UNIT = 8  # the specular/gloss map (gpu_scene: 3-7 hold the shadow maps)


def lobe(n_dot_h: float, n_dot_l: float, shininess: float) -> float:
    """specular.glsl's factor on k_s x I_l, in Python for the analytic tests."""
    if n_dot_l <= 0.0:
        return 0.0
    return (shininess + 8.0) / (8.0 * math.pi) * max(n_dot_h, 0.0) ** shininess * n_dot_l


class Specular(Technique):
    """Blinn-Phong highlights on every light, from each material's k_s and shininess."""

    name = "specular"
    summary = "normalised Blinn-Phong per material (specular_color, shininess) on the sun, point and spot lights"
    short = "Sp"
    lit_files = ("specular/specular.glsl",)
    hooks = {"material": "specular_material", "response": "specular_response"}

    def bind_object(self, obj, part) -> dict:
        # rgb x specular_color, alpha x shininess; white (as given) for materials without one
        part.material.bind_map("specular_map", SPECULAR_UNIT)
        material = part.material.surface
        return {"u_specular_color": glm.vec3(*material.specular_color), "u_shininess": material.shininess,
                "u_specular_map": SPECULAR_UNIT}


TECHNIQUE = Specular
