"""A scene as plain data: what the scene file says, with paths resolved, nothing loaded yet.

The renderer turns this into GL resources; the benchmark and the viewer only pass it along.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from pyglm import glm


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
    albedo: Path | None = None
    height: Path | None = None
    normal: Path | None = None
    albedo_color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    ambient_k: float = 1.0  # k_a in I = k_a * I_a
    diffuse_k: float = 1.0  # k_d in k_d * I_l * max(N.L, 0)
    displacement: float = 0.0  # world units at height 1.0
    tiling: tuple[float, float] = (1.0, 1.0)
    specular_color: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shininess: float = 32.0
    specular_map: Path | None = None  # rgb scales specular_color, alpha scales shininess


@dataclass
class SceneObject:
    name: str
    model: Path | None = None  # a model file, or
    primitive: str | None = None  # a built-in primitive: plane, box, column, sphere
    primitive_args: dict = field(default_factory=dict)
    transform: Transform = field(default_factory=Transform)
    material: Material = field(default_factory=Material)
    casts_shadows: bool = True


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
