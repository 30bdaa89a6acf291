"""Point lights ("like a bulb", the `pointlights` technique) and their omnidirectional shadows
(shaders/pointlights/).

Each light is a position, a colour x intensity and a range at which its light reaches exactly
zero; `attenuation` is the falloff (the same formula as attenuation.glsl). Up to
MAX_POINT_LIGHTS per scene go to the lit pass in a std140 uniform block; the first
MAX_SHADOWED_POINTS lights with `casts_shadows` get a cube shadow map when shadows are on.

Cube shadows: the six faces of every shadowed light are the layers of one depth 2D-array
texture (PointShadowMaps: layer slot x 6 + face), each rendered as an ordinary depth pass
through the shared `shadow.render_depth`, culled to its face's frustum, rather than by a layered
geometry shader that would multiply every tessellated triangle by six. The lit pass picks the
face the light-to-fragment vector hits as GL would for a cube map and reads that layer
(sampler2DArrayShadow, hardware compare): one sampler for every light, where a cube map per
light made each lookup choose between maps (llvmpipe pays for both sides), and no face selection
inside each of the 3x3 kernel's four gathers (+ pointlights 0.88x, benchmarks/README.md).
moderngl has neither depth array textures nor layer attachments: both are raw GL here.
"""

from __future__ import annotations

import math

from pyglm import glm
import numpy as np

from tessera.gl.debug import label
from tessera.gl.targets import unbind_framebuffers
from tessera.gl.uniforms import UniformBlock
from tessera.passes.displacement import LodView
from tessera.passes.light_reach import spheres_meet_boxes
from tessera.passes.shadow import LightView, compile_depth, render_depth, shadow_slots
from tessera.passes.local_lights import LocalLights
from tessera.passes.technique import Setting
from tessera.scene.scene import MAX_POINT_LIGHTS, MAX_SHADOWED_POINT_LIGHTS as MAX_SHADOWED_POINTS  # the scene format's limits

POINT_LIGHT_BINDING = 1  # uniform block binding of PointLightBlock
POINT_SHADOW_UNIT = 6  # every shadowed light's faces, one 2D-array texture
SHADOW_NEAR = 0.05  # near plane of every face, in world units
MIN_MAP_SIZE = 16  # smaller requests are raised to this
GL_TEXTURE_2D_ARRAY = 0x8C1A
GL_FRAMEBUFFER = 0x8D40
GL_DEPTH_ATTACHMENT = 0x8D00
# OpenGL's cube-face order (+X, -X, +Y, -Y, +Z, -Z) and the up vector that lines a face's
# render up with the face's own (s, t) axes.
CUBE_FACES = (((1, 0, 0), (0, -1, 0)), ((-1, 0, 0), (0, -1, 0)), ((0, 1, 0), (0, 0, 1)),
              ((0, -1, 0), (0, 0, -1)), ((0, 0, 1), (0, -1, 0)), ((0, 0, -1), (0, -1, 0)))


def attenuation(distance: float, light_range: float) -> float:
    """I / (1 + d^2) times the window (1 - (d/range)^4)^2: smooth, and 0 from `range` on."""
    x = distance / max(light_range, 1e-6)
    window = min(max(1.0 - x ** 4, 0.0), 1.0)
    return window * window / (1.0 + distance * distance)


def defines() -> dict:
    return {"MAX_POINT_LIGHTS": MAX_POINT_LIGHTS,
            "MAX_SHADOWED_POINTS": MAX_SHADOWED_POINTS, "POINT_LIGHT_BINDING": POINT_LIGHT_BINDING,
            "POINT_SHADOW_UNIT": POINT_SHADOW_UNIT}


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


class PointShadowMaps:
    """The shadowed lights' cube faces as the layers of one depth 2D-array texture (layer =
    slot x 6 + face, in GL's face order), a framebuffer per layer. The lit pass picks the face
    itself (pointlights.glsl cube_face) and reads the layer with sampler2DArrayShadow: one
    sampler whatever the light, where a cube map per slot made every lookup choose between
    two (llvmpipe runs both), and no cube face selection inside each of the kernel's gathers.
    moderngl has no depth array textures: the texture is raw GL, owned and released here."""

    def __init__(self, glcontext, size: int, count: int):
        GL = glcontext.GL
        ctx = glcontext.ctx
        self.GL, self.ctx, self.size = GL, ctx, size
        self.texture = int(GL.glGenTextures(1))
        GL.glBindTexture(GL_TEXTURE_2D_ARRAY, self.texture)
        GL.glTexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL.GL_DEPTH_COMPONENT24, size, size, 6 * count, 0,
                        GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT, None)
        for name, value in ((GL.GL_TEXTURE_COMPARE_MODE, GL.GL_COMPARE_REF_TO_TEXTURE),
                            (GL.GL_TEXTURE_COMPARE_FUNC, GL.GL_LEQUAL),
                            (GL.GL_TEXTURE_WRAP_S, GL.GL_CLAMP_TO_EDGE), (GL.GL_TEXTURE_WRAP_T, GL.GL_CLAMP_TO_EDGE)):
            GL.glTexParameteri(GL_TEXTURE_2D_ARRAY, name, value)
        GL.glBindTexture(GL_TEXTURE_2D_ARRAY, 0)
        placeholder = ctx.depth_texture((size, size))  # moderngl needs an attachment to make one
        self.faces: list[list] = []  # per slot, its six faces' framebuffers
        for slot in range(count):
            faces = []
            for face in range(6):
                fbo = ctx.framebuffer(depth_attachment=placeholder)
                fbo.use()
                GL.glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, self.texture, 0, slot * 6 + face)
                label(fbo, f"point light {slot} shadow face {face}")
                faces.append(fbo)
            self.faces.append(faces)
        unbind_framebuffers(ctx)
        placeholder.release()

    def use(self, unit: int, pcf: bool) -> None:
        """Bind on `unit`, filtered as every shadow map is (shadow.set_depth_filter's rule)."""
        GL = self.GL
        GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
        GL.glBindTexture(GL_TEXTURE_2D_ARRAY, self.texture)
        filtering = GL.GL_LINEAR if pcf else GL.GL_NEAREST
        GL.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL.GL_TEXTURE_MIN_FILTER, filtering)
        GL.glTexParameteri(GL_TEXTURE_2D_ARRAY, GL.GL_TEXTURE_MAG_FILTER, filtering)

    def release(self) -> None:
        unbind_framebuffers(self.ctx)
        for faces in self.faces:
            for fbo in faces:
                fbo.release()
        self.GL.glDeleteTextures([self.texture])


class PointLights:
    """The lit pass' point-light block and the cube shadow maps of the lights that cast."""

    def __init__(self, glcontext, programs, scene):
        self.glcontext = glcontext
        self.ctx = glcontext.ctx
        self.programs = programs
        self.scene = scene  # lights are read live, so an edit (the viewer's panel) shows next frame
        self.block = UniformBlock(self.ctx, len(pack_block([], [], 1)), POINT_LIGHT_BINDING, "point lights")
        self.maps: PointShadowMaps | None = None
        self.map_count = 0
        self.map_size = 0

    @property
    def lights(self) -> list:
        return self.scene.point_lights

    @property
    def slots(self) -> list[int]:
        return shadow_slots(self.lights, MAX_SHADOWED_POINTS)

    def _ensure_maps(self, size: int) -> None:
        wanted = sum(1 for s in self.slots if s >= 0)
        if size == self.map_size and self.map_count == wanted:
            return
        self._release_maps()
        self.map_size, self.map_count = size, wanted
        self.maps = PointShadowMaps(self.glcontext, size, wanted) if wanted else None

    def render_shadows(self, frame, gpu_scene) -> None:
        """Six depth renders per shadowed light (only when shadows are on)."""
        size = int(min(max(frame.settings.point_shadow_map_size, MIN_MAP_SIZE), self.ctx.info["GL_MAX_CUBE_MAP_TEXTURE_SIZE"]))
        self._ensure_maps(size)
        for light, slot in zip(self.lights, self.slots):
            if slot < 0:
                continue
            for fbo, view in zip(self.maps.faces[slot], face_views(light.position, light.range, size)):
                render_depth(self.ctx, self.programs, frame, gpu_scene, fbo, size, view)

    def compile(self, frame, gpu_scene) -> None:
        """Build the depth programs the shadow faces use (the renderer's prepare step)."""
        if any(s >= 0 for s in self.slots):
            compile_depth(self.programs, frame, gpu_scene, face_views((0, 0, 0), 1.0, 16)[0])

    def bind(self, frame, with_shadows: bool) -> dict:
        """Upload the block, bind it and the cube maps; returns the lit pass' uniforms."""
        data = pack_block(self.lights, self.slots if with_shadows else [-1] * len(self.lights), self.map_size or 1)
        self.block.upload_and_bind(data)
        if with_shadows and self.maps is not None:
            self.maps.use(POINT_SHADOW_UNIT, frame.settings.pcf)
        return {}  # the samplers carry their units (layout binding)

    def _release_maps(self) -> None:
        if self.maps is not None:
            self.maps.release()
        self.maps = None
        self.map_size = self.map_count = 0

    def release(self) -> None:
        self._release_maps()
        self.block.release()


class PointLightsTechnique(LocalLights):
    """The scene's `[[point_light]]`s in the lit pass; with `shadows` on, cube shadow maps."""

    name = "pointlights"
    title = "Point lights"
    summary = f"up to {MAX_POINT_LIGHTS} point lights, I/(1+d^2) to their range; the first {MAX_SHADOWED_POINTS} casters get cube shadow maps"
    short = "Pt"
    gl_limits = {"GL_MAX_TEXTURE_IMAGE_UNITS": POINT_SHADOW_UNIT + 1}
    settings = (Setting("point_shadow_map_size", None, "cube shadow map size per face", kind="size",
                        label="point map / face"),)
    scene_key, most = "point_light", MAX_POINT_LIGHTS
    lit_files = ("pointlights/pointlights.glsl",)
    hooks = {"light": "pointlights_light"}
    lit_constants = defines()
    lights_define, shadow_maps_define, pcf_define = "POINT_LIGHTS", "POINT_SHADOW_MAPS", "POINT_SHADOW_PCF"
    reach_define, shadow_reach_define = "POINT_LIGHT_REACH", "POINT_SHADOW_REACH"

    @staticmethod
    def volumes(lights) -> np.ndarray:
        """Position and range: pointlights.glsl lights a point only nearer than its range."""
        return np.array([(*light.position, light.range) for light in lights], np.float64).reshape(-1, 4)

    @staticmethod
    def volumes_reach(volumes: np.ndarray, lows: np.ndarray, highs: np.ndarray) -> np.ndarray:
        return spheres_meet_boxes(volumes[:, :3], volumes[:, 3], lows, highs)

    def make_lights(self, gpu):
        return PointLights(gpu.glcontext, gpu.programs, gpu.scene)


TECHNIQUE = PointLightsTechnique
