"""Point lights ("like a bulb", the `pointlights` technique) and their omnidirectional shadows
(shaders/pointlights/).

Each light is a position, a colour x intensity and a range at which its light reaches exactly
zero; `attenuation` is the falloff (the same formula as attenuation.glsl). Up to
MAX_POINT_LIGHTS per scene go to the lit pass in a std140 uniform block; the first
MAX_SHADOWED_POINTS lights with `casts_shadows` get a cube shadow map when shadows are on.

Cube shadows: moderngl cannot attach one face of a cube texture to a framebuffer (its
`framebuffer()` accepts only whole 2D textures and renderbuffers: "invalid depth attachment"),
so each face's framebuffer is made with a placeholder depth texture and then pointed at its
cube face with one raw `glFramebufferTexture2D` call. That keeps a real depth cube map with
hardware compare (samplerCubeShadow, 2x2 PCF by linear filtering), and six ordinary depth
renders through the shared `shadow.render_depth`, each culled to its face's frustum, rather
than a layered geometry shader that would multiply every tessellated triangle by six.
"""

from __future__ import annotations

import math

from pyglm import glm
import numpy as np

from tessera.gl.debug import label
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.uniforms import UniformBlock
from tessera.passes.displacement import LodView
from tessera.passes.shadow import LightView, compile_depth, render_depth, set_depth_filter, shadow_slots
from tessera.passes.local_lights import LocalLights
from tessera.passes.technique import Setting
from tessera.scene.scene import MAX_POINT_LIGHTS, MAX_SHADOWED_POINT_LIGHTS as MAX_SHADOWED_POINTS  # the scene format's limits

POINT_LIGHT_BINDING = 1  # uniform block binding of PointLightBlock
POINT_SHADOW_UNITS = (6, 7)
SHADOW_NEAR = 0.05  # near plane of every face, in world units
MIN_MAP_SIZE = 16  # smaller requests are raised to this
GL_TEXTURE_CUBE_MAP_POSITIVE_X = 0x8515
GL_FRAMEBUFFER = 0x8D40
GL_DEPTH_ATTACHMENT = 0x8D00
# OpenGL's cube-face order (+X, -X, +Y, -Y, +Z, -Z) and the up vector that lines a face's
# render up with the face's own (s, t) axes.
CUBE_FACES = (((1, 0, 0), (0, -1, 0)), ((-1, 0, 0), (0, -1, 0)), ((0, 1, 0), (0, 0, 1)),
              ((0, -1, 0), (0, 0, -1)), ((0, 0, 1), (0, -1, 0)), ((0, 0, -1), (0, -1, 0)))

assert len(POINT_SHADOW_UNITS) == MAX_SHADOWED_POINTS == 2  # one sampler per slot in the shader


def attenuation(distance: float, light_range: float) -> float:
    """I / (1 + d^2) times the window (1 - (d/range)^4)^2: smooth, and 0 from `range` on."""
    x = distance / max(light_range, 1e-6)
    window = min(max(1.0 - x ** 4, 0.0), 1.0)
    return window * window / (1.0 + distance * distance)


def defines() -> dict:
    return {"MAX_POINT_LIGHTS": MAX_POINT_LIGHTS,
            "MAX_SHADOWED_POINTS": MAX_SHADOWED_POINTS, "POINT_LIGHT_BINDING": POINT_LIGHT_BINDING,
            "POINT_SHADOW_UNIT0": POINT_SHADOW_UNITS[0], "POINT_SHADOW_UNIT1": POINT_SHADOW_UNITS[1]}


def pack_block(lights, slots, map_size: int) -> bytes:
    """PointLightBlock in std140: ivec4 count, then per light 3 vec4s (see pointlights.glsl)."""
    data = np.zeros((MAX_POINT_LIGHTS, 12), dtype=np.float32)
    for i, (light, slot) in enumerate(zip(lights[:MAX_POINT_LIGHTS], slots)):
        radiance = np.asarray(light.color, dtype=np.float32) * light.intensity
        data[i] = (*light.position, light.range, *radiance, 0.0, slot, SHADOW_NEAR, light.range, map_size)
    header = np.array([min(len(lights), MAX_POINT_LIGHTS), 0, 0, 0], dtype=np.int32)
    return header.tobytes() + data.tobytes()


def face_views(position, light_range: float, map_size: int) -> list[LightView]:
    eye = glm.vec3(*position)
    projection = glm.perspective(math.radians(90.0), 1.0, SHADOW_NEAR, max(light_range, SHADOW_NEAR * 2))
    lod_view = LodView.perspective(eye, projection, map_size)
    return [LightView(f"point shadow face {i}", projection * glm.lookAt(eye, eye + glm.vec3(*axis), glm.vec3(*up)), eye, lod_view)
            for i, (axis, up) in enumerate(CUBE_FACES)]


class CubeShadowMap:
    """One depth cube map and a framebuffer per face (see the module docstring for why)."""

    def __init__(self, glcontext, size: int, name: str):
        ctx = glcontext.ctx
        self.ctx = ctx
        self.size = size
        self.cube = ctx.depth_texture_cube((size, size))
        self.cube.compare_func = "<="
        label(self.cube, f"{name} {size}^2 x6")
        placeholder = ctx.depth_texture((size, size))
        self.faces = []
        for face in range(6):
            fbo = ctx.framebuffer(depth_attachment=placeholder)
            fbo.use()
            glcontext.GL.glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_CUBE_MAP_POSITIVE_X + face,
                                                self.cube.glo, 0)
            label(fbo, f"{name} face {face}")
            self.faces.append(fbo)
        unbind_framebuffers(ctx)
        placeholder.release()

    def release(self) -> None:
        unbind_framebuffers(self.ctx)
        for fbo in self.faces:
            fbo.release()
        self.cube.release()


class PointLights:
    """The lit pass' point-light block and the cube shadow maps of the lights that cast."""

    def __init__(self, glcontext, programs, scene):
        self.glcontext = glcontext
        self.ctx = glcontext.ctx
        self.programs = programs
        self.scene = scene  # lights are read live, so an edit (the viewer's panel) shows next frame
        self.block = UniformBlock(self.ctx, len(pack_block([], [], 1)), POINT_LIGHT_BINDING, "point lights")
        self.maps: list[CubeShadowMap] = []
        self.map_size = 0

    @property
    def lights(self) -> list:
        return self.scene.point_lights

    @property
    def slots(self) -> list[int]:
        return shadow_slots(self.lights, MAX_SHADOWED_POINTS)

    def _ensure_maps(self, size: int) -> None:
        wanted = sum(1 for s in self.slots if s >= 0)
        if size == self.map_size and len(self.maps) == wanted:
            return
        self._release_maps()
        self.map_size = size
        self.maps = [CubeShadowMap(self.glcontext, size, f"point light {i} shadow") for i in range(wanted)]

    def render_shadows(self, frame, gpu_scene) -> None:
        """Six depth renders per shadowed light (only when shadows are on)."""
        size = int(min(max(frame.settings.point_shadow_map_size, MIN_MAP_SIZE), self.ctx.info["GL_MAX_CUBE_MAP_TEXTURE_SIZE"]))
        self._ensure_maps(size)
        for light, slot in zip(self.lights, self.slots):
            if slot < 0:
                continue
            for fbo, view in zip(self.maps[slot].faces, face_views(light.position, light.range, size)):
                render_depth(self.ctx, self.programs, frame, gpu_scene, fbo, size, view)

    def compile(self, frame, gpu_scene) -> None:
        """Build the depth programs the shadow faces use (the renderer's prepare step)."""
        if any(s >= 0 for s in self.slots):
            compile_depth(self.programs, frame, gpu_scene, face_views((0, 0, 0), 1.0, 16)[0])

    def bind(self, frame, with_shadows: bool) -> dict:
        """Upload the block, bind it and the cube maps; returns the lit pass' uniforms."""
        data = pack_block(self.lights, self.slots if with_shadows else [-1] * len(self.lights), self.map_size or 1)
        self.block.upload_and_bind(data)
        if with_shadows:
            for cube_map, unit in zip(self.maps, POINT_SHADOW_UNITS):
                set_depth_filter(cube_map.cube, frame.settings.pcf)
                cube_map.cube.use(unit)
        return {}  # the samplers carry their units (layout binding)

    def _release_maps(self) -> None:
        for cube_map in self.maps:
            cube_map.release()
        self.maps = []
        self.map_size = 0

    def release(self) -> None:
        self._release_maps()
        self.block.release()


class PointLightsTechnique(LocalLights):
    """The scene's `[[point_light]]`s in the lit pass; with `shadows` on, cube shadow maps."""

    name = "pointlights"
    title = "Point lights"
    summary = f"up to {MAX_POINT_LIGHTS} point lights, I/(1+d^2) to their range; the first {MAX_SHADOWED_POINTS} casters get cube shadow maps"
    short = "Pt"
    gl_limits = {"GL_MAX_TEXTURE_IMAGE_UNITS": max(POINT_SHADOW_UNITS) + 1}
    settings = (Setting("point_shadow_map_size", None, "cube shadow map size per face", kind="size",
                        label="point map / face"),)
    scene_key, most = "point_light", MAX_POINT_LIGHTS
    lit_files = ("pointlights/pointlights.glsl",)
    hooks = {"light": "pointlights_light"}
    lit_constants = defines()
    shadow_maps_define = "POINT_SHADOW_MAPS"

    def make_lights(self, gpu):
        return PointLights(gpu.glcontext, gpu.programs, gpu.scene)



TECHNIQUE = PointLightsTechnique
