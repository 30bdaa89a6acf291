"""What every pass of one frame shares: the camera, the target size, the settings, which
techniques are on and which view is shown.

Built once per frame by the renderer; passes read it and never change it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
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
    # The techniques on in this frame: asked for in the settings, and supported, with what
    # they require on and what they need in the scene (the renderer decides: Renderer.on_techniques).
    on: frozenset = frozenset()
    view: object = None  # the shown View (tessera.passes.technique.View)
    parts: tuple = ()  # the technique instances taking part in this frame, in registry order
    available: tuple = ()  # every technique instance the renderer has (supported here), on or off
    # Some material's map reads coordinates of its own (gpu_materials.GpuMaterial.own_map_uvs):
    # programs drawn for every material alike (views, wireframe) keep map_uv's general code.
    own_map_uvs: bool = True
    # Call before a pass reads what the passes just before it rendered (AO's blur reading its
    # obscurance): on a software rasterizer it waits for them there -- counted as GPU time by
    # the frame's timer (gl/timing.py `barrier`) -- instead of inside the reading draw call;
    # on hardware it does nothing (the GPU orders its own work).
    gpu_barrier: Callable[[], None] = lambda: None

    @property
    def lod_view(self) -> LodView:
        return LodView.perspective(self.camera.eye, self.camera.projection, self.size[1])

    def technique(self, name: str) -> bool:
        """Whether technique `name` is on in this frame."""
        return name in self.on

    def displaced_path(self, role: str):
        """How displaced objects are drawn in a pass of `role` (the first technique taking part
        that answers: displacement), or None: they are drawn as plain meshes."""
        for technique in self.parts:
            path = technique.displaced_path(self, role)
            if path is not None:
                return path
        return None
