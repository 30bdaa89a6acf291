"""What the point and spot lights share as techniques: the scene's lights of one kind in the lit
pass (a uniform block), and their shadow maps when the `shadows` technique is on.

Each kind supplies its GPU owner (`passes.pointlights.PointLights`, `passes.spotlights.SpotLights`:
`compile`, `render_shadows`, `bind`, `release`), the scene list it reads, its scene-file key and
its `#define`s.
"""

from __future__ import annotations

from tessera.errors import TesseraError
from tessera.passes.technique import Technique


class LocalLights(Technique):
    scene_key = ""  # "point_light": the scene file's [[point_light]] tables, Scene.point_lights
    most = 0  # the lit pass' room for lights of this kind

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

    def render_maps(self, frame) -> None:
        if frame.technique("shadows") and frame.view.main != "own":
            self.lights.render_shadows(frame, self.gpu.gpu_scene)

    def bind(self, frame) -> dict:
        return self.lights.bind(frame, frame.technique("shadows"))

    def release(self) -> None:
        self.lights.release()
