"""What every pass of one frame shares: the camera, the target size, the settings.

Built once per frame by the renderer; passes read it and never change it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pyglm import glm

from tessera.passes.displacement import LodPolicy, LodView


@dataclass(frozen=True)
class CameraView:
    eye: glm.vec3
    target: glm.vec3
    view: glm.mat4
    projection: glm.mat4

    @property
    def view_proj(self) -> glm.mat4:
        return self.projection * self.view

    @staticmethod
    def look_at(eye: glm.vec3, target: glm.vec3, fov_deg: float, aspect: float, near: float, far: float) -> "CameraView":
        forward = glm.normalize(target - eye)
        up = glm.vec3(0, 1, 0) if abs(forward.y) < 0.999 else glm.vec3(0, 0, 1)
        return CameraView(glm.vec3(eye), glm.vec3(target), glm.lookAt(eye, target, up),
                          glm.perspective(math.radians(fov_deg), aspect, near, far))


@dataclass(frozen=True)
class Frame:
    camera: CameraView
    size: tuple[int, int]
    settings: object  # RenderSettings
    lod: LodPolicy
    shadow_lod: LodPolicy | None  # None: the shadow pass tessellates like the camera sees
    gl_max_level: int
    software: bool

    @property
    def lod_view(self) -> LodView:
        return LodView.perspective(self.camera.eye, self.camera.projection, self.size[1])

    def technique(self, name: str) -> bool:
        return name in self.settings.techniques
