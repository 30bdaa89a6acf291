"""Spot lights (the `spotlights` technique): a point that shines one way, with perspective
shadow maps (shaders/spotlights/).

Each light adds a direction and inner/outer cone angles to a point light: full radiance inside
the inner cone, none outside the outer one, a smoothstep between (spotlights.glsl), times the
point lights' distance falloff. Up to MAX_SPOT_LIGHTS per scene in a std140 uniform block; the
first MAX_SHADOWED_SPOTS with `casts_shadows` get a perspective depth map whose frustum just
holds the outer cone, rendered by the shared `shadow.render_depth`.
"""

from __future__ import annotations

import math

from pyglm import glm
import numpy as np

from tessera.gl.debug import label
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.uniforms import UniformBlock
from tessera.passes.displacement import LodView
from tessera.passes.light_reach import cones_meet_boxes, spheres_meet_boxes
from tessera.passes.local_lights import LocalLights
from tessera.passes.shadow import LightView, compile_depth, render_depth, set_depth_filter, shadow_slots
from tessera.passes.technique import Setting
from tessera.scene.scene import MAX_SPOT_LIGHTS, MAX_SHADOWED_SPOT_LIGHTS as MAX_SHADOWED_SPOTS  # the scene format's limits

SPOT_LIGHT_BINDING = 2  # uniform block binding of SpotLightBlock
SPOT_SHADOW_UNITS = (4, 5)
SHADOW_NEAR = 0.05
MIN_MAP_SIZE = 16  # smaller requests are raised to this
FRUSTUM_MARGIN_DEG = 2.0  # the map's half-angle beyond the outer cone, so PCF taps stay inside
FLOATS_PER_LIGHT = 32  # 4 vec4 + 1 mat4

assert len(SPOT_SHADOW_UNITS) == MAX_SHADOWED_SPOTS == 2  # one sampler per slot in the shader


def cone_factor(cos_angle: float, inner_deg: float, outer_deg: float) -> float:
    """The smoothstep of spotlights.glsl, for tests: 1 inside `inner`, 0 outside `outer`."""
    lo, hi = math.cos(math.radians(outer_deg)), math.cos(math.radians(inner_deg))
    if hi <= lo:
        return 1.0 if cos_angle >= lo else 0.0
    t = min(max((cos_angle - lo) / (hi - lo), 0.0), 1.0)
    return t * t * (3.0 - 2.0 * t)


def defines() -> dict:
    return {"MAX_SPOT_LIGHTS": MAX_SPOT_LIGHTS,
            "MAX_SHADOWED_SPOTS": MAX_SHADOWED_SPOTS, "SPOT_LIGHT_BINDING": SPOT_LIGHT_BINDING,
            "SPOT_SHADOW_UNIT0": SPOT_SHADOW_UNITS[0], "SPOT_SHADOW_UNIT1": SPOT_SHADOW_UNITS[1]}


def light_view(light, map_size: int) -> LightView:
    """The perspective view of a spot's shadow map: from the light, down its axis."""
    eye = glm.vec3(*light.position)
    direction = glm.normalize(glm.vec3(*light.direction))
    up = glm.vec3(0, 1, 0) if abs(direction.y) < 0.99 else glm.vec3(1, 0, 0)
    fov = math.radians(min(2.0 * (light.outer_deg + FRUSTUM_MARGIN_DEG), 170.0))
    projection = glm.perspective(fov, 1.0, SHADOW_NEAR, max(light.range, SHADOW_NEAR * 2))
    view_proj = projection * glm.lookAt(eye, eye + direction, up)
    return LightView("spot shadow", view_proj, eye, LodView.perspective(eye, projection, map_size))


def pack_block(lights, slots, map_size: int) -> bytes:
    """SpotLightBlock in std140: ivec4 count, then per light 4 vec4s and a mat4."""
    data = np.zeros((MAX_SPOT_LIGHTS, FLOATS_PER_LIGHT), dtype=np.float32)
    for i, (light, slot) in enumerate(zip(lights[:MAX_SPOT_LIGHTS], slots)):
        direction = glm.normalize(glm.vec3(*light.direction))
        radiance = np.asarray(light.color, dtype=np.float32) * light.intensity
        matrix = light_view(light, map_size).view_proj if slot >= 0 else glm.mat4(1.0)
        data[i, :16] = (*light.position, light.range, *direction, math.cos(math.radians(light.outer_deg)),
                        *radiance, math.cos(math.radians(light.inner_deg)), slot, SHADOW_NEAR, max(light.range, SHADOW_NEAR * 2), map_size)
        data[i, 16:] = np.frombuffer(matrix.to_bytes(), dtype=np.float32)  # column-major, as std140 wants
    header = np.array([min(len(lights), MAX_SPOT_LIGHTS), 0, 0, 0], dtype=np.int32)
    return header.tobytes() + data.tobytes()


class SpotLights:
    """The lit pass' spot-light block and the perspective shadow maps of the lights that cast."""

    def __init__(self, glcontext, programs, scene):
        self.ctx = glcontext.ctx
        self.programs = programs
        self.scene = scene  # lights are read live, so an edit (the viewer's panel) shows next frame
        self.block = UniformBlock(self.ctx, len(pack_block([], [], 1)), SPOT_LIGHT_BINDING, "spot lights")
        self.maps: list = []  # (depth texture, framebuffer) per slot
        self.map_size = 0

    @property
    def lights(self) -> list:
        return self.scene.spot_lights

    @property
    def slots(self) -> list[int]:
        return shadow_slots(self.lights, MAX_SHADOWED_SPOTS)

    def _ensure_maps(self, size: int) -> None:
        wanted = sum(1 for s in self.slots if s >= 0)
        if size == self.map_size and len(self.maps) == wanted:
            return
        self._release_maps()
        self.map_size = size
        for i in range(wanted):
            depth = self.ctx.depth_texture((size, size))
            depth.repeat_x = depth.repeat_y = False
            depth.compare_func = "<="
            fbo = self.ctx.framebuffer(depth_attachment=depth)
            label(depth, f"spot light {i} shadow map {size}^2")
            label(fbo, f"spot light {i} shadow pass")
            self.maps.append((depth, fbo))

    def render_shadows(self, frame, gpu_scene) -> None:
        size = int(min(max(frame.settings.spot_shadow_map_size, MIN_MAP_SIZE), self.ctx.info["GL_MAX_TEXTURE_SIZE"]))
        self._ensure_maps(size)
        for light, slot in zip(self.lights, self.slots):
            if slot >= 0:
                render_depth(self.ctx, self.programs, frame, gpu_scene, self.maps[slot][1], size, light_view(light, size))

    def compile(self, frame, gpu_scene) -> None:
        if any(s >= 0 for s in self.slots):
            compile_depth(self.programs, frame, gpu_scene, light_view(self.lights[self.slots.index(0)], 16))

    def bind(self, frame, with_shadows: bool) -> dict:
        slots = self.slots if with_shadows else [-1] * len(self.lights)
        data = pack_block(self.lights, slots, self.map_size or 1)
        self.block.upload_and_bind(data)
        if with_shadows:
            for (depth, _), unit in zip(self.maps, SPOT_SHADOW_UNITS):
                set_depth_filter(depth, frame.settings.pcf)
                depth.use(unit)
        return {}  # the samplers carry their units (layout binding)

    def _release_maps(self) -> None:
        if self.maps:
            unbind_framebuffers(self.ctx)
        for depth, fbo in self.maps:
            fbo.release()
            depth.release()
        self.maps = []
        self.map_size = 0

    def release(self) -> None:
        self._release_maps()
        self.block.release()


class SpotLightsTechnique(LocalLights):
    """The scene's `[[spot_light]]`s in the lit pass; with `shadows` on, perspective shadow maps."""

    name = "spotlights"
    title = "Spot lights"
    summary = f"up to {MAX_SPOT_LIGHTS} spot lights: a point light x a smoothstep cone; the first {MAX_SHADOWED_SPOTS} casters get shadow maps"
    short = "Sl"
    gl_limits = {"GL_MAX_TEXTURE_IMAGE_UNITS": max(SPOT_SHADOW_UNITS) + 1}
    settings = (Setting("spot_shadow_map_size", None, "perspective shadow map size", kind="size", label="spot map size"),)
    scene_key, most = "spot_light", MAX_SPOT_LIGHTS
    lit_files = ("spotlights/spotlights.glsl",)
    hooks = {"light": "spotlights_light"}
    lit_constants = defines()
    lights_define, shadow_maps_define = "SPOT_LIGHTS", "SPOT_SHADOW_MAPS"
    reach_define, shadow_reach_define = "SPOT_LIGHT_REACH", "SPOT_SHADOW_REACH"

    @staticmethod
    def volumes(lights) -> np.ndarray:
        """Position, range, unit direction and the outer cone's half angle (radians):
        spotlights.glsl lights a point only nearer than the range and inside the outer cone."""
        rows = []
        for light in lights:
            direction = glm.normalize(glm.vec3(*light.direction))  # as pack_block sends it
            rows.append((*light.position, light.range, *direction, math.radians(light.outer_deg)))
        return np.array(rows, np.float64).reshape(-1, 8)

    @staticmethod
    def volumes_reach(volumes: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
        in_range = spheres_meet_boxes(volumes[:, :3], volumes[:, 3], lows, highs)
        return in_range & cones_meet_boxes(volumes[:, :3], volumes[:, 4:7], volumes[:, 7], volumes[:, 3], lows, highs)

    def make_lights(self, gpu):
        return SpotLights(gpu.glcontext, gpu.programs, gpu.scene)


TECHNIQUE = SpotLightsTechnique
