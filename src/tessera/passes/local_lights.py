"""What the point and spot lights share as techniques: the scene's lights of one kind in the lit
pass (a uniform block), and their shadow maps when the `shadows` technique is on.

Each kind supplies its GPU owner (`passes.pointlights.PointLights`, `passes.spotlights.SpotLights`:
`compile`, `render_shadows`, `bind`, `release`), the scene list it reads, its scene-file key,
its `#define`s and its lights' volumes (`volumes`, `volumes_reach`), by which the lit pass
leaves a light out of the draws whose geometry it cannot reach (passes/light_reach.py).
"""

from __future__ import annotations

from functools import partial

import numpy as np

from tessera.errors import TesseraError
from tessera.passes.light_reach import Reach
from tessera.passes.technique import Technique


class LocalLights(Technique):
    scene_key = ""  # "point_light": the scene file's [[point_light]] tables, Scene.point_lights
    most = 0  # the lit pass' room for lights of this kind
    lights_define = ""  # "POINT_LIGHTS": the lit pass' count of this kind's lights in use
    shadow_maps_define = ""  # "POINT_SHADOW_MAPS": the lit pass' count of this kind's shadow maps
    pcf_define = ""  # "POINT_SHADOW_PCF": 1 or 0, PCF on (where the lookup would choose at run time)
    reach_define = ""  # "POINT_LIGHT_REACH": per draw, bit i: light i may reach its geometry
    shadow_reach_define = ""  # "POINT_SHADOW_REACH": those of them with a shadow map

    def __init__(self, gpu):
        super().__init__(gpu)
        self.lights = self.make_lights(gpu)

    def make_lights(self, gpu):
        raise NotImplementedError

    @classmethod
    def scene_lights(cls, scene) -> list:
        return getattr(scene, f"{cls.scene_key}s")

    @classmethod
    def scene_needs(cls, scene) -> str | None:
        return None if cls.scene_lights(scene) else f"the scene has no [[{cls.scene_key}]]"

    @classmethod
    def check_scene(cls, scene) -> None:
        """The lit pass has room for `most` lights of this kind; more is the scene file's error."""
        lights = cls.scene_lights(scene)
        if len(lights) > cls.most:
            where = str(scene.path) if scene.path else "scene"
            raise TesseraError(where, f"{len(lights)} [[{cls.scene_key}]] tables; tessera draws at most {cls.most}")

    def prepare(self, frame) -> None:
        if frame.technique("shadows"):
            self.lights.compile(frame, self.gpu.gpu_scene)

    def lit_defines(self, frame, variant: str) -> dict:
        """What the lit pass' loops over this kind's lights need to know, compiled in. The
        lights in use (`lights_define`): llvmpipe reads a uniform block at a run-time index
        lane by lane, at a constant one once, so with the count known each light's fields are
        read at their constant index. How many of this kind's shadow maps are in use: llvmpipe
        runs every branch of a shader, masked (benchmarks/README.md), so a lookup choosing
        between two maps by the light's slot pays for both, and a lookup under `slot >= 0` is
        paid by lights without a map too: with the count a constant, one map is read without a
        choice and none is not looked up at all. Whether PCF is on (`pcf_define`), so only one
        of the two lookups is in the program. A light's shadow switched on or off, or PCF (the
        viewer's panel), compiles the program for the new values at the next frame. Not under
        `--dispatch subroutines`, where switching the lights on must not need another program:
        there the files read any count at run time (their default)."""
        from tessera.passes.lighting import by_subroutines

        if by_subroutines(frame, "lit"):
            return {}
        defines = {self.lights_define: min(len(self.lights.lights), self.most)}
        if frame.technique("shadows"):
            defines[self.shadow_maps_define] = sum(1 for slot in self.lights.slots if slot >= 0)
            if self.pcf_define:
                defines[self.pcf_define] = int(bool(frame.settings.pcf))
        return defines

    def light_reach(self, frame) -> Reach | None:
        """The lights in use as the lit pass may leave them out of a draw: their volumes, and
        which have a shadow map. None under `--dispatch subroutines`, where the count is read
        at run time and a light moving must compile nothing (every draw keeps every light)."""
        from tessera.passes.lighting import by_subroutines

        if by_subroutines(frame, "lit"):
            return None
        lights = self.lights.lights[:self.most]
        shadowed = 0
        if frame.technique("shadows"):
            shadowed = sum(1 << i for i, slot in enumerate(self.lights.slots[:self.most]) if slot >= 0)
        volumes = self.volumes(lights)
        key = (self.reach_define, tuple(volumes.ravel().tolist()), shadowed)
        return Reach(self.reach_define, self.shadow_reach_define, len(lights), shadowed, key,
                     partial(self.volumes_reach, volumes))

    @staticmethod
    def volumes(lights) -> np.ndarray:
        """(lights, n) float64: what bounds each light's reach, as its shader tests it."""
        raise NotImplementedError

    @staticmethod
    def volumes_reach(volumes: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
        """(boxes, lights) bool: light l may light a point of world box n (conservative)."""
        raise NotImplementedError

    def render_maps(self, frame) -> None:
        if frame.technique("shadows") and frame.view.main != "own":
            self.lights.render_shadows(frame, self.gpu.gpu_scene)

    def bind(self, frame) -> dict:
        return self.lights.bind(frame, frame.technique("shadows"))

    def release(self) -> None:
        self.lights.release()
