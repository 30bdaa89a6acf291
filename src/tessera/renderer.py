"""Orders the passes of a frame: shadow, main (lit or a debug view), overlay.

The shadow section renders the sun's map and, with `pointlights`/`spotlights` on, the cube and
perspective maps of the local lights that cast; the main pass is one geometry pass, followed by
SSAO, blur and composite when `ao` is on (passes/ao.py).

Every pass draws through `gpu_scene.draw_scene`, sets the GL state it needs itself, and runs
inside its own KHR_debug group so a captured frame reads as its passes. The renderer compiles
the programs a settings change needs as soon as the settings are set, so the first timed frame
never pays for a compile.
"""

from __future__ import annotations

import os
import time
from contextlib import nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path

from pyglm import glm

from tessera.errors import TesseraError
from tessera.gl.debug import pass_group
from tessera.gl.programs import ProgramLibrary
from tessera.gpu_scene import GpuScene, draw_scene
from tessera.passes import NORMAL_PATHS, TECHNIQUES, VIEWS, ao, lighting
from tessera.passes.ao import AoPass
from tessera.passes.debug_views import DebugViews
from tessera.passes.displacement import LodPolicy, parse_lod
from tessera.passes.frame import CameraView, Frame
from tessera.passes.pointlights import MAX_POINT_LIGHTS, PointLights
from tessera.passes.shadow import ShadowPass
from tessera.passes.spotlights import MAX_SPOT_LIGHTS, SpotLights
from tessera.scene.scene import Scene

BACKGROUND = (0.55, 0.68, 0.85)  # a pale sky, so unlit silhouettes read against it


@dataclass(frozen=True)
class RenderSettings:
    techniques: frozenset = field(default_factory=lambda: frozenset(TECHNIQUES))
    view: str = "lit"
    # Displacement per pixel by default (benchmarks/README.md, llvmpipe, against the sub-pixel
    # truth): at 640x360 `parallax` gave 35.3 dB PSNR at 28 ms a frame where the thesis'
    # tessellation rule (`seed`) gave 35.1 dB at 370 ms; at 1280x720 34.9 dB at 76 ms against
    # 30.3 dB at 458 ms. `screen[:PX]`, `seed` and `fixed:N` tessellate, as the thesis does.
    lod: str = "parallax"
    # The shadow pass' own LOD, in shadow-map texels per edge; None: tessellate as the camera
    # sees. Measured (benchmarks/README.md): same PSNR as None, a quarter of the shadow pass.
    shadow_lod: str | None = "screen:16"
    # The thesis' geometry-shader face normals: at 2 px per edge they measured 0.5 dB better
    # than height-derivative normals at no more cost; height normals win by 0.9-1.5 dB at
    # coarser targets (3 px and more) but cost up to 1.9x in the lit pass on llvmpipe, so the
    # choice stays the thesis' (benchmarks/README.md).
    normals: str = "gs"
    msaa: int = 4
    shadow_map_size: int = 2048
    shadow_bias: float = 0.0015
    shadow_slope_bias: float = 1.5
    shadow_darkening: float = 0.25
    pcf: bool = True
    # Shadow maps are redrawn only when what they show changes (light, casters, LOD, settings,
    # shaders): a static scene's maps are drawn once. False redraws every map every frame, as
    # the thesis measured its shadow technique (`--no-shadow-cache`).
    shadow_cache: bool = True
    displacement_scale: float = 1.0
    spot_shadow_map_size: int = 1024
    point_shadow_map_size: int = 512  # per cube face
    ao_radius: float = ao.DEFAULT_RADIUS  # world units
    ao_intensity: float = ao.DEFAULT_INTENSITY

    def __post_init__(self):
        unknown = set(self.techniques) - set(TECHNIQUES)
        if unknown:
            raise TesseraError("--techniques", f"unknown technique {sorted(unknown)[0]!r}; known: {', '.join(TECHNIQUES)}")
        if self.view not in VIEWS:
            raise TesseraError("--view", f"unknown view {self.view!r}; known: {', '.join(VIEWS)}")
        if self.normals not in NORMAL_PATHS:
            raise TesseraError("--normals", f"unknown normals path {self.normals!r}; known: {', '.join(NORMAL_PATHS)}")
        if not (self.ao_radius > 0.0 and self.ao_radius <= 100.0):
            raise TesseraError("--ao-radius", f"{self.ao_radius:g} is outside (0, 100] world units")
        if not (0.0 <= self.ao_intensity <= 10.0):
            raise TesseraError("--ao-intensity", f"{self.ao_intensity:g} is outside 0..10")
        parse_lod(self.lod)
        if self.shadow_lod is not None:
            parse_lod(self.shadow_lod)

    @property
    def lod_policy(self) -> LodPolicy:
        return parse_lod(self.lod)

    @property
    def shadow_lod_policy(self) -> LodPolicy | None:
        return parse_lod(self.shadow_lod) if self.shadow_lod else None

    def with_changes(self, **changes) -> "RenderSettings":
        return replace(self, **changes)


def parse_techniques(text: str) -> frozenset:
    """`all`, `none`, or a comma/plus separated list of technique names."""
    text = text.strip().lower()
    if text == "all":
        return frozenset(TECHNIQUES)
    if text in ("none", ""):
        return frozenset()
    names = [n.strip() for n in text.replace("+", ",").split(",") if n.strip()]
    unknown = [n for n in names if n not in TECHNIQUES]
    if unknown:
        raise TesseraError("--techniques", f"unknown technique {unknown[0]!r}; known: {', '.join(TECHNIQUES)}, all, none")
    return frozenset(names)


def shader_search_path() -> list[Path]:
    """TESSERA_SHADER_DIR (os.pathsep-separated folders laid out like shaders/) is searched
    before the packaged shaders, so a user can override a technique's shaders, and tests can
    hot-reload edited copies."""
    value = os.environ.get("TESSERA_SHADER_DIR", "")
    folders = [Path(p) for p in value.split(os.pathsep) if p]
    # Each folder mirrors shaders/: its common/ must shadow the packaged common/ for includes.
    return [path for folder in folders for path in (folder, folder / "common")]


class Renderer:
    def __init__(self, glcontext, scene: Scene, settings: RenderSettings | None = None, *, mesh_subdivision: int = 0):
        self.glcontext = glcontext
        self.ctx = glcontext.ctx
        self.scene = scene
        self.programs = ProgramLibrary(self.ctx, shader_search_path())
        started = time.perf_counter()
        self.gpu_scene = GpuScene(glcontext, scene, mesh_subdivision)
        # Where a cold start goes (`tessera render --startup`): wall clock, milliseconds.
        self.startup_ms = {"asset load + upload": (time.perf_counter() - started) * 1000.0}
        self.debug_views = DebugViews(self.ctx, self.programs)
        self._settings = None
        initial = settings or RenderSettings()
        self.shadow = ShadowPass(self.ctx, self.programs, initial.shadow_map_size)
        check_light_counts(scene)
        self.point_lights = PointLights(glcontext, self.programs, scene)
        self.spot_lights = SpotLights(glcontext, self.programs, scene)
        self.ao = AoPass(self.ctx, self.programs)
        self.text = self._text_pass()
        started = time.perf_counter()
        self.settings = initial  # compiles every program these settings draw with
        self.startup_ms["shader compile"] = (time.perf_counter() - started) * 1000.0

    def _text_pass(self):
        if self.scene.font is None:
            return None
        from tessera.passes.text import TextPass

        return TextPass(self.glcontext, self.programs, self.scene.font, getattr(self.scene, "font_metrics", None))

    @property
    def settings(self) -> RenderSettings:
        return self._settings

    @settings.setter
    def settings(self, value: RenderSettings) -> None:
        self._settings = value
        self.prepare(value)

    def update(self, **changes) -> RenderSettings:
        self.settings = self._settings.with_changes(**changes)
        return self._settings

    def prepare(self, settings: RenderSettings) -> None:
        """Compile every program these settings draw with (cached after the first time)."""
        frame = self._frame(settings, (16, 16), 0.0, None)
        lighting.programs_for(self.programs, frame, _lit_variant(settings.view))
        if "shadows" in settings.techniques or settings.view == "shadowmap":
            self.shadow.fit(self.gpu_scene, self._sun_direction())
            self.shadow.draw_pass(frame, self.gpu_scene)
        if "shadows" in settings.techniques:
            for lights, name in ((self.point_lights, "pointlights"), (self.spot_lights, "spotlights")):
                if name in settings.techniques:
                    lights.compile(frame, self.gpu_scene)
        if ao.wanted(frame):
            self.ao.compile()

    def _sun_direction(self) -> glm.vec3:
        sun = self.scene.sun
        return glm.normalize(glm.vec3(*(sun.direction if sun else (0, -1, 0))))

    def camera_at(self, t: float, size: tuple[int, int]) -> CameraView:
        camera = self.scene.camera
        eye, target = camera.at(t)
        return CameraView.look_at(eye, target, camera.fov_deg, size[0] / max(size[1], 1), camera.near, camera.far)

    def _frame(self, settings, size, t, camera: CameraView | None) -> Frame:
        caps = self.glcontext.caps
        return Frame(camera=camera or self.camera_at(t, size), size=size, settings=settings,
                     lod=settings.lod_policy, shadow_lod=settings.shadow_lod_policy,
                     gl_max_level=caps.max_tess_gen_level, software=caps.software)

    def render(self, fbo, size: tuple[int, int], t: float = 0.0, *, camera: CameraView | None = None,
               timer=None, hud: dict | None = None) -> Frame:
        """Draw one frame into `fbo` (size in pixels) at time `t` along the camera orbit."""
        settings = self._settings
        self.glcontext.debug.note_error_flag(self.ctx.error)  # left by code between frames (a UI)
        frame = self._frame(settings, size, t, camera)
        section = timer.section if timer is not None else (lambda name: nullcontext())
        if timer is not None:
            timer.begin_frame()
        wants_shadow_map = (frame.technique("shadows") and self.scene.sun is not None) or settings.view == "shadowmap"
        with section("shadow"):
            if wants_shadow_map:
                self.shadow.render(frame, self.gpu_scene, self._sun_direction())
            if frame.technique("shadows") and settings.view != "shadowmap":
                for lights, name in ((self.point_lights, "pointlights"), (self.spot_lights, "spotlights")):
                    if frame.technique(name):
                        lights.render_shadows(frame, self.gpu_scene)
        with section("main"), pass_group(self.ctx, "main"):
            self._main_pass(fbo, frame)
        with section("overlay"):
            if self.text is not None and frame.technique("text"):
                self.text.render(fbo, frame, hud or {}, self.glcontext.caps.renderer)
        if timer is not None:
            timer.end_frame()
        # A GL error leaves glGetError's flag set, and moderngl raises it from the next call it
        # checks (in any later frame, even another pass): read it at both ends of a frame, so
        # an error is reported (KHR_debug counts it) instead of crashing the viewer or the bench.
        self.glcontext.debug.note_error_flag(self.ctx.error)
        return frame

    def _main_pass(self, fbo, frame: Frame) -> None:
        ctx = self.ctx
        view = frame.settings.view
        fbo.use()
        ctx.viewport = (0, 0, *frame.size)
        background = (0.0, 0.0, 0.0) if view in ("wireframe-only", "shadowmap") else BACKGROUND
        fbo.clear(*background, 1.0, depth=1.0)
        if view == "shadowmap":
            self.debug_views.shadow_map(self.shadow)
            return
        with_ao = ao.wanted(frame)
        if with_ao:
            self.ao.begin(frame, background)  # the lit pass draws into AO's three targets
        ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
        ctx.depth_func = "<"
        ctx.cull_face = "back"
        ctx.patch_vertices = 3
        if view == "wireframe-only":
            self.debug_views.wireframe(self.scene, self.gpu_scene, frame)
            return
        if frame.technique("shadows") and self.scene.sun is not None:
            self.shadow.bind(frame.settings.pcf)
        extra = self.shadow.lookup_uniforms(frame, self._sun_direction())
        local_shadows = frame.technique("shadows")
        if frame.technique("pointlights"):
            extra.update(self.point_lights.bind(frame, local_shadows))
        if frame.technique("spotlights"):
            extra.update(self.spot_lights.bind(frame, local_shadows))
        with pass_group(ctx, "lit"):
            if view == "wireframe":
                ctx.polygon_offset = (1.0, 1.0)  # push the fill back so the lines win the depth test
            draw_scene(self.gpu_scene, lighting.draw_pass(self.programs, self.scene, frame, _lit_variant(view), extra))
            ctx.polygon_offset = (0.0, 0.0)
        if with_ao:
            self.ao.finish(fbo, frame)
            return
        if view == "wireframe":
            self.debug_views.wireframe(self.scene, self.gpu_scene, frame)
        elif view == "tbn":
            self.debug_views.tbn(self.gpu_scene, frame)

    def reload_shaders(self, force: bool = False) -> list[str]:
        """Rebuild programs whose files changed; returns the current errors (last good kept)."""
        self.programs.reload_changed(force)
        return self.programs.errors()

    def release(self) -> None:
        if self.text is not None:
            self.text.release()
        self.debug_views.release()
        self.ao.release()
        self.spot_lights.release()
        self.point_lights.release()
        self.shadow.release()
        self.gpu_scene.release()
        self.programs.release()


def check_light_counts(scene: Scene) -> None:
    """The lit pass has room for MAX_POINT_LIGHTS and MAX_SPOT_LIGHTS; more is the file's error."""
    where = str(scene.path) if scene.path else "scene"
    for lights, most, key in ((scene.point_lights, MAX_POINT_LIGHTS, "point_light"), (scene.spot_lights, MAX_SPOT_LIGHTS, "spot_light")):
        if len(lights) > most:
            raise TesseraError(where, f"{len(lights)} [[{key}]] tables; tessera draws at most {most}")


def _lit_variant(view: str) -> str:
    return view if view in ("normals", "tesslevel") else "lit"
