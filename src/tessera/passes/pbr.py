"""Physically based shading (the `pbr` technique): glTF 2.0's metallic-roughness BRDF
(shaders/pbr/pbr.glsl: GGX distribution, height-correlated Smith visibility, Schlick Fresnel, as
the specification's Appendix B gives them) on the sun, point and spot lights, with every map a
metallic-roughness material carries: base colour (factor x texture x vertex colour), normal
(normalmap, with its scale), metalness and roughness (factors x the texture's B and G), occlusion
(with its strength, on the ambient term only) and emission (factor x texture x emissive strength).

Which materials: those that describe themselves as metallic-roughness (`SurfaceMaterial.shading`):
every glTF material, FBX materials with a PBR shading model, OBJ materials with `Pr`/`Pm`, and a
scene file's `shading = "metallic_roughness"`. The rest -- the default scene, scene primitives,
OBJ/FBX materials with Lambert/Phong values -- keep the thesis' Lambert and Blinn-Phong exactly.
With pbr off, every material is lit that way, from its base colour (the maps other techniques
read still apply: normalmap, specular for classic materials).

On the technique contract this is a shading model (`shading_model`): the lit pass is composed a
second time for the parts it shades, with its `brdf` hook in place of Lambert and the response
hooks (common/lit_hooks.glsl), its material hook setting metalness, roughness, the ambient
reflectance with its occlusion and the emission, and its output hook adding the emission.

Light units stay the thesis' (pbr.glsl says how): a white rough dielectric facing a light of
intensity I shows about I, as a white Lambertian does, so toggling pbr does not change a model's
brightness. `brdf` below is the same BRDF in Python for the analytic tests.
"""

from __future__ import annotations

import math

import numpy as np
from pyglm import glm

from tessera.passes.technique import Technique

DIELECTRIC_F0 = 0.04
MIN_ALPHA = 0.002
# The maps it binds per part, besides the core ones (gpu_materials.MAP_UNITS), on its own units.
MAP_UNITS = {"metallic_roughness": 13, "occlusion": 11, "emissive": 12}
SHADED_MAPS = tuple(MAP_UNITS)


def brdf(base, metallic: float, roughness: float, normal, to_light, to_eye) -> np.ndarray:
    """pbr.glsl's reflected light per unit light intensity (f * pi * N.L, diffuse and specular
    summed), for the analytic tests."""
    base = np.asarray(base, np.float64)
    n, l, v = (np.asarray(x, np.float64) / np.linalg.norm(x) for x in (normal, to_light, to_eye))
    n_dot_l = float(np.dot(n, l))
    if n_dot_l <= 0.0:
        return np.zeros(3)
    n_dot_l = min(n_dot_l, 1.0)
    n_dot_v = min(max(float(np.dot(n, v)), 0.0), 1.0)
    h = l + v
    h = h / np.linalg.norm(h) if np.dot(h, h) > 1e-12 else n
    n_dot_h = min(max(float(np.dot(n, h)), 0.0), 1.0)
    w = (1.0 - min(max(float(np.dot(v, h)), 0.0), 1.0)) ** 5
    alpha = max(roughness * roughness, MIN_ALPHA)
    a2 = alpha * alpha
    distribution = a2 / (math.pi * (n_dot_h * n_dot_h * (a2 - 1.0) + 1.0) ** 2)
    visibility = 0.5 / (n_dot_v * math.sqrt(a2 + (1 - a2) * n_dot_l ** 2) + n_dot_l * math.sqrt(a2 + (1 - a2) * n_dot_v ** 2))
    dielectric_fresnel = DIELECTRIC_F0 + (1.0 - DIELECTRIC_F0) * w
    metal_fresnel = base + (1.0 - base) * w
    diffuse = (1.0 - metallic) * (1.0 - dielectric_fresnel) * base / math.pi
    specular = ((1.0 - metallic) * dielectric_fresnel + metallic * metal_fresnel) * visibility * distribution
    return (diffuse + specular) * math.pi * n_dot_l


def ambient_reflectance(base, metallic: float, occlusion: float = 1.0) -> np.ndarray:
    """pbr.glsl's reflectance of the ambient light."""
    base = np.asarray(base, np.float64)
    f0 = DIELECTRIC_F0 * (1.0 - metallic) + base * metallic
    return ((1.0 - metallic) * (1.0 - DIELECTRIC_F0) * base + f0) * occlusion


class Pbr(Technique):
    """The glTF metallic-roughness BRDF and maps for the materials that describe themselves so."""

    name = "pbr"
    title = "PBR"
    summary = ("glTF 2.0 metallic-roughness BRDF (GGX, Smith, Schlick) with base colour, normal, occlusion, "
               "emissive and metallic-roughness maps, for metallic-roughness materials")
    short = "PBR"
    key = "P"  # not from the pool of number and F keys that users' techniques draw from (F6 first)
    shading_model = "metallic_roughness"
    lit_files = ("pbr/pbr.glsl",)
    hooks = {"material": "pbr_material", "brdf": "pbr_brdf", "output": "pbr_output"}

    @classmethod
    def scene_needs(cls, scene) -> str | None:
        return None if scene_has_metallic_roughness(scene) else "the scene has no metallic-roughness material"

    def bind_object(self, obj, part) -> dict:
        material = part.material
        uniforms = {"u_pbr_metallic": material.surface.metallic, "u_pbr_roughness": material.surface.roughness,
                    "u_pbr_occlusion_strength": material.surface.occlusion_strength,
                    "u_pbr_emissive": glm.vec3(*material.surface.emissive_color)}
        for key in SHADED_MAPS:
            material.bind_map(key, MAP_UNITS[key])
            uniforms[f"u_pbr_{key}_map"] = MAP_UNITS[key]
            uniforms[f"u_pbr_{key}_mapped"] = material.has_map[key]
            uniforms.update(material.map_uniforms(key, f"u_pbr_{key}"))
        return uniforms


def scene_has_metallic_roughness(scene) -> bool:
    """Whether any object's material is a metallic-roughness one: a primitive's by its
    `shading` key, a model's by its own materials unless the scene file sets `shading`. Called
    every frame (Renderer.on_techniques): a model is loaded once and kept on its object, as the
    GPU upload keeps it."""
    from tessera.gpu_scene import object_mesh

    models: dict = {}  # objects placing one file share its mesh
    for obj in scene.objects:
        stated = obj.material.overrides(every_key=obj.model is None).get("shading")
        if stated is not None:
            if stated == Pbr.shading_model:
                return True
            continue
        if obj.model is None:
            continue
        if obj.mesh is None:
            obj.mesh = object_mesh(obj, models)
        if any(m.shading == Pbr.shading_model for m in obj.mesh.materials):
            return True
    return False


TECHNIQUE = Pbr
