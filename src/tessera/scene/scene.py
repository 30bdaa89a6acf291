"""A scene as plain data: what the scene file says, with paths resolved, nothing loaded yet.

The renderer turns this into GL resources; the benchmark and the viewer only pass it along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from pathlib import Path

from pyglm import glm

from tessera.scene.material import TextureRef  # noqa: F401 - named in annotations


# What the renderer draws of a scene's local lights: the lit pass has room for this many of each
# kind (std140 uniform blocks), and with shadows on the first that many with `casts_shadows` of
# each kind get a shadow map (the samplers the lit pass binds). The scene loader refuses more
# lights than the renderer has room for, so `inspect` and `render` agree.
MAX_POINT_LIGHTS = 8
MAX_SPOT_LIGHTS = 8
MAX_SHADOWED_POINT_LIGHTS = 2
MAX_SHADOWED_SPOT_LIGHTS = 2


@dataclass
class Transform:
    translation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)  # applied X, then Y, then Z
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def matrix(self) -> glm.mat4:
        m = glm.translate(glm.mat4(1.0), glm.vec3(*self.translation))
        rx, ry, rz = (math.radians(a) for a in self.rotation_deg)
        m = glm.rotate(m, rz, glm.vec3(0, 0, 1))
        m = glm.rotate(m, ry, glm.vec3(0, 1, 0))
        m = glm.rotate(m, rx, glm.vec3(1, 0, 0))
        return glm.scale(m, glm.vec3(*self.scale))


@dataclass
class Material:
    """An object's material as the scene file (or code) states it.

    For a primitive every key is the material. For a model the model's own materials
    (tessera.scene.material.SurfaceMaterial, one per sub-mesh) are drawn, and each key the
    scene file *wrote* replaces the model's value (`explicit`; None = every key, as for a
    material built in code). Maps are file paths, or for a model an image it embeds
    (`TextureRef(embedded=...)`, written `embedded:NAME`).
    """

    albedo: "Path | TextureRef | None" = None
    height: "Path | TextureRef | None" = None
    normal: "Path | TextureRef | None" = None
    albedo_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    ambient_k: float = 1.0  # k_a in I = k_a * I_a
    diffuse_k: float = 1.0  # k_d in k_d * I_l * max(N.L, 0)
    displacement: float = 0.0  # world units at height 1.0
    tiling: tuple[float, float] = (1.0, 1.0)
    specular_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 32.0
    specular_map: "Path | TextureRef | None" = None  # rgb scales specular_color, alpha scales shininess
    # The metallic-roughness terms (glTF's names; the `pbr` technique shades with them).
    opacity: float = 1.0
    normal_scale: float = 1.0
    occlusion: "Path | TextureRef | None" = None
    occlusion_strength: float = 1.0
    emissive: "Path | TextureRef | None" = None
    emissive_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    metallic: float = 0.0  # a primitive is a dielectric unless the file says otherwise
    roughness: float = 1.0
    metallic_roughness: "Path | TextureRef | None" = None
    alpha_mode: str = "opaque"
    alpha_cutoff: float = 0.5
    double_sided: bool = False
    # "classic" (Lambert + Blinn-Phong) or "metallic_roughness" (shaded by the `pbr` technique
    # while it is on); a model's own materials say which they are (scene/material.py).
    shading: str = "classic"
    explicit: frozenset | None = field(default=None, compare=False)

    def overrides(self, every_key: bool = False) -> dict:
        """The keys this material sets over a model's (`every_key`: all of them, as for a
        primitive, which has no material of its own), with their values."""
        keys = [f.name for f in fields(self) if f.name != "explicit"]
        chosen = every_key or self.explicit is None
        return {k: getattr(self, k) for k in keys if chosen or k in self.explicit}


@dataclass
class SceneObject:
    """One thing to draw. `mesh` may hold the model already loaded (a scene built from a
    model file loads it to frame it; the GPU upload then reuses it)."""

    name: str
    model: Path | None = None  # a model file, or
    primitive: str | None = None  # a built-in primitive: plane, box, column, sphere
    primitive_args: dict = field(default_factory=dict)
    transform: Transform = field(default_factory=Transform)
    material: Material = field(default_factory=Material)
    casts_shadows: bool = True
    mesh: object = field(default=None, repr=False, compare=False)  # a loaded tessera.scene.mesh.Mesh


@dataclass
class DirectionalLight:
    direction: tuple[float, float, float] = (-0.4, -1.0, -0.3)  # the way the light travels
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    casts_shadows: bool = True


@dataclass
class PointLight:
    position: tuple[float, float, float] = (0.0, 2.0, 0.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float = 10.0
    casts_shadows: bool = False


@dataclass
class SpotLight:
    position: tuple[float, float, float] = (0.0, 3.0, 0.0)
    direction: tuple[float, float, float] = (0.0, -1.0, 0.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    range: float = 15.0
    inner_deg: float = 20.0
    outer_deg: float = 30.0
    casts_shadows: bool = False


@dataclass
class Camera:
    """Orbit (the benchmark's camera) or fixed. `at(t)` gives eye and target at time t seconds."""

    mode: str = "orbit"
    target: tuple[float, float, float] = (0.0, 1.0, 0.0)
    radius: float = 8.0
    height: float = 3.0
    period_s: float = 20.0  # one full orbit
    position: tuple[float, float, float] = (6.0, 3.0, 6.0)  # for mode == "fixed"
    fov_deg: float = 60.0
    near: float = 0.1
    far: float = 100.0

    def at(self, t: float) -> tuple[glm.vec3, glm.vec3]:
        target = glm.vec3(*self.target)
        if self.mode == "fixed":
            return glm.vec3(*self.position), target
        angle = 2.0 * math.pi * (t / self.period_s) if self.period_s else 0.0
        eye = target + glm.vec3(self.radius * math.sin(angle), self.height - self.target[1], self.radius * math.cos(angle))
        return eye, target


@dataclass
class Ambient:
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 0.25  # I_a


@dataclass
class ShadowSettings:
    map_size: int = 2048
    darkening: float = 0.25  # the seed's factor: diffuse light kept in shadow
    depth_bias: float = 0.002
    slope_bias: float = 1.5  # polygon offset factor
    pcf: bool = True


@dataclass
class Scene:
    path: Path | None
    camera: Camera = field(default_factory=Camera)
    ambient: Ambient = field(default_factory=Ambient)
    sun: DirectionalLight | None = field(default_factory=DirectionalLight)
    point_lights: list[PointLight] = field(default_factory=list)
    spot_lights: list[SpotLight] = field(default_factory=list)
    objects: list[SceneObject] = field(default_factory=list)
    shadows: ShadowSettings = field(default_factory=ShadowSettings)
    font: Path | None = None  # the bitmap-font atlas (baked); None = text pass disabled
    font_metrics: Path | None = None  # its glyph metrics (JSON, tessera.font/1), beside the atlas
    # "stored": the thesis' look, maps sampled as stored and the result written as is;
    # "linear": colour maps decoded from sRGB, light added in linear space, the image
    # encoded to sRGB for display (README.md "Colours"). Models opened directly use "linear".
    color_pipeline: str = "stored"
    # What a scene file left out, for tessera.scene.framing to fill in once the meshes are
    # loaded: no [camera] (frame the scene's bounds), no light at all (the default sun).
    camera_given: bool = True
    lights_given: bool = True
    # What building the scene left out (a model file's fifth point light, ...), by name: listed
    # once by render/view with what the models ask for and tessera does not draw.
    notes: list[str] = field(default_factory=list)
    # A model's texture that does not load is listed in `notes` and left out, not an error
    # (`--ignore-missing-textures`: real files name textures from their author's disk).
    ignore_missing_textures: bool = False
