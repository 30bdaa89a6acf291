"""Orders the passes of a frame: depth maps, main (lit or a debug view), overlay.

The renderer knows techniques only through the contract (passes/technique.py) and the registry
(passes/registry.py), and names none: each technique taking part in the frame renders its
depth maps first (shadow maps), binds what the lit pass reads, may take over the lit pass'
targets and finish the image (ambient occlusion), and draws its overlay (the text HUD); the
shown view says whether the lit pass is drawn and who draws over it or instead of it.

Every pass draws through `gpu_scene.draw_scene`, sets the GL state it needs itself, and runs
inside its own KHR_debug group so a captured frame reads as its passes. The renderer compiles
the programs a settings change needs as soon as the settings are set, so the first timed frame
never pays for a compile.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass, field, replace
from pathlib import Path

from tessera.errors import TesseraError
from tessera.gl.debug import pass_group
from tessera.gl.programs import ProgramLibrary
from tessera.gpu_materials import TEXTURE_FILTERS, chosen_texture_filter
from tessera.gpu_scene import GpuScene, compile_pieces, draw_scene
from tessera.passes import ao, lighting, lod_choice, registry
from tessera.passes.debug_views import DebugViews
from tessera.passes.displacement import NORMAL_PATHS, LodPolicy, parse_lod
from tessera.passes.frame import CameraView, Frame
from tessera.passes.technique import GpuContext
from tessera.passes.user import blame
from tessera.scene.material import linear_from_srgb
from tessera.scene.scene import Scene

log = logging.getLogger("tessera.techniques")

BACKGROUND = (0.55, 0.68, 0.85)  # a pale sky, so unlit silhouettes read against it
GL_FRAMEBUFFER_SRGB = 0x8DB9
ENCODED_VIEWS = ("lit", "wireframe", "tbn")  # the lit image (lines over it): encoded in the linear pipeline


@dataclass(frozen=True)
class RenderSettings:
    techniques: frozenset = field(default_factory=lambda: frozenset(registry.names()))
    view: str = "lit"
    # Displacement per pixel by default (benchmarks/README.md, llvmpipe, against the sub-pixel
    # truth): at 640x360 `parallax` gave 35.3 dB PSNR at 28 ms a frame where the thesis'
    # tessellation rule (`seed`) gave 35.1 dB at 370 ms; at 1280x720 34.9 dB at 76 ms against
    # 30.3 dB at 458 ms. `screen[:PX]`, `seed` and `fixed:N` tessellate, as the thesis does.
    lod: str = "auto"  # the setting measured best for the device class: passes/lod_choice.py
    # The shadow pass' own LOD, in shadow-map texels per edge; None: tessellate as the camera
    # sees. Measured (benchmarks/README.md): same PSNR as None, a quarter of the shadow pass.
    shadow_lod: str | None = "screen:16"
    # Under the marching LODs (parallax, contour), what casts displaced surfaces' shadows:
    # "shell" (the parallax shells, the receiver lifted onto them) or "displaced" (the surface
    # tessellated at `shadow_lod` in the shadow pass, as a tessellated LOD's shadows are).
    # Shells stay the default: displaced casters measured +0.01..0.07 dB and over-shadow narrow
    # grooves (benchmarks/README.md, "Shadows from displaced geometry").
    shadow_casters: str = "shell"
    # Under the marching LODs, the sun's shadows of the relief on itself (passes/shadow.py
    # relief_defines): a short ray from the march's hit towards the sun through the height map,
    # beside the shells' cached map. "auto" casts it only where its shadow can show, "on" from
    # every lit pixel (the reference), "off" never. Off by default: on llvmpipe any of it compiled
    # in costs 6-7 % of the four's frame even where no ray takes a sample, and on the default
    # orbit it changes 1 pixel (benchmarks/README.md, "Relief shadows").
    relief_shadows: str = "off"
    # The thesis' geometry-shader face normals: at 2 px per edge they measured 0.5 dB better
    # than height-derivative normals at no more cost; height normals win by 0.9-1.5 dB at
    # coarser targets (3 px and more) but cost up to 1.9x in the lit pass on llvmpipe, so the
    # choice stays the thesis' (benchmarks/README.md).
    normals: str = "gs"
    msaa: int = 4
    # Material maps minified from two mip levels (trilinear) or the nearer one (bilinear); auto:
    # bilinear on software renderers, trilinear on hardware (gpu_materials.TEXTURE_FILTERS says why).
    texture_filter: str = "auto"
    # How the lit pass switches techniques and views (passes/lighting.py): "variants" compiles a
    # program per set; "subroutines" (the thesis' way) one program choosing by subroutine
    # uniforms. Variants stay the default: measured faster per frame (benchmarks/README.md).
    dispatch: str = "variants"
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
    # Users' techniques' settings (Technique.settings that are not fields above): sorted
    # (name, value) pairs, so settings stay hashable and compare equal when equal.
    options: tuple = ()

    def __post_init__(self):
        known = registry.names()
        unknown = set(self.techniques) - set(known)
        if unknown:
            raise TesseraError("--techniques", f"unknown technique {sorted(unknown)[0]!r}; known: {', '.join(known)}")
        if registry.find_view(self.view) is None:
            raise TesseraError("--view", f"unknown view {self.view!r}; known: {', '.join(registry.view_names())}")
        if self.normals not in NORMAL_PATHS:
            raise TesseraError("--normals", f"unknown normals path {self.normals!r}; known: {', '.join(NORMAL_PATHS)}")
        for _, setting in registry.settings():
            setting.validate(self.value(setting.name))
        if self.texture_filter not in TEXTURE_FILTERS:
            raise TesseraError("--texture-filter", f"unknown filter {self.texture_filter!r}; known: {', '.join(TEXTURE_FILTERS)}")
        if self.lod != lod_choice.AUTO:
            parse_lod(self.lod)
        if self.shadow_lod is not None:
            parse_lod(self.shadow_lod, "--shadow-lod")

    def lod_policy(self, renderer: str = "", software: bool = False) -> LodPolicy:
        """The LOD policy, `auto` resolved for this GL renderer (passes/lod_choice.py)."""
        if self.lod != lod_choice.AUTO:
            return parse_lod(self.lod)
        choice = lod_choice.choose(renderer, software)
        return replace(parse_lod(choice.lod), chosen_by=choice.describe())

    @property
    def shadow_lod_policy(self) -> LodPolicy | None:
        return parse_lod(self.shadow_lod, "--shadow-lod") if self.shadow_lod else None

    @classmethod
    def from_values(cls, **values) -> "RenderSettings":
        """Settings from field and technique-setting values alike (the latter go to `options`)."""
        return cls().with_changes(**values)

    def with_changes(self, **changes) -> "RenderSettings":
        fields = {name for name in self.__dataclass_fields__}
        options = dict(changes.pop("options", self.options))
        options.update((name, value) for name, value in changes.items() if name not in fields)
        changes = {name: value for name, value in changes.items() if name in fields}
        return replace(self, **changes, options=tuple(sorted(options.items())))

    def value(self, name: str):
        """A setting's value by name (a technique's `Setting.name`): a field, an option, or the
        declaring technique's default."""
        if name in self.__dataclass_fields__:
            return getattr(self, name)
        for option, value in self.options:
            if option == name:
                return value
        setting = registry.find_setting(name)
        assert setting is not None, f"no technique declares a setting {name!r}"
        return setting.default


def parse_techniques(text: str) -> frozenset:
    """`all`, `none`, or a comma/plus separated list of technique names."""
    known = registry.names()
    text = text.strip().lower()
    if text == "all":
        return frozenset(known)
    if text in ("none", ""):
        return frozenset()
    names = [n.strip() for n in text.replace("+", ",").split(",") if n.strip()]
    unknown = [n for n in names if n not in known]
    if unknown:
        raise TesseraError("--techniques", f"unknown technique {unknown[0]!r}; known: {', '.join(known)}, all, none")
    return frozenset(names)


def shader_search_path() -> list[Path]:
    """TESSERA_SHADER_DIR (os.pathsep-separated folders laid out like shaders/) is searched
    before the packaged shaders, so a user can override a technique's shaders, and tests can
    hot-reload edited copies."""
    value = os.environ.get("TESSERA_SHADER_DIR", "")
    folders = [Path(p) for p in value.split(os.pathsep) if p]
    # Each folder mirrors shaders/: its common/ must shadow the packaged common/ for includes.
    return [path for folder in folders for path in (folder, folder / "common")]


@dataclass(frozen=True)
class Present:
    """What follows the 3D passes in a window: `run` resolves (and scales) the image into `fbo`,
    `size` pixels, where the overlays then draw. Inside the timed frame, so a resolve or an
    upscale blit is counted as the GPU work it is, not as `host`."""

    run: Callable[[], None]
    fbo: object
    size: tuple[int, int]


class Renderer:
    def __init__(self, glcontext, scene: Scene, settings: RenderSettings | None = None, *, mesh_subdivision: int = 0):
        self.glcontext = glcontext
        self.ctx = glcontext.ctx
        self.scene = scene
        self.programs = ProgramLibrary(self.ctx, shader_search_path())
        for technique in registry.techniques():
            technique.check_scene(scene)
        started = time.perf_counter()
        self.gpu_scene = GpuScene(glcontext, scene, mesh_subdivision)
        # Where a cold start goes (`tessera render --startup`): wall clock, milliseconds.
        self.startup_ms = {"asset load + upload": (time.perf_counter() - started) * 1000.0}
        self.debug_views = DebugViews(self.ctx, self.programs, scene, self.gpu_scene)
        self._settings = None
        initial = settings or RenderSettings()
        self.gpu = GpuContext(glcontext, self.programs, scene, self.gpu_scene, initial)
        self.gl_info = dict(self.ctx.info, GL_MAX_TESS_GEN_LEVEL=glcontext.caps.max_tess_gen_level)
        self.techniques = {}  # name -> the technique's instance, in registry order
        self.overlay_extent = None  # what the last frame's overlays (the HUD) covered: (x, y, w, h)
        self.reloaded = False  # whether the last reload_shaders() changed anything
        self.unavailable = {}  # name -> why it cannot run here (GL limits)
        self.technique_errors = {}  # name -> why its edited version did not load (the last good one draws)
        self._on_probation = {}  # name -> (class, source, instance) it replaced, until a frame draws
        for technique in registry.techniques():
            self._add_technique(technique)
        started = time.perf_counter()
        self.settings = initial  # compiles every program these settings draw with
        self.startup_ms["shader compile"] = (time.perf_counter() - started) * 1000.0

    def _add_technique(self, technique) -> None:
        reason = technique.supported(self.gl_info)
        if reason is not None:
            self.unavailable[technique.name] = reason
            return
        with blame(technique):
            self.techniques[technique.name] = technique(self.gpu)

    def _each(self, frame, step: str, *args) -> list:
        """Call `step` of every technique taking part, in order (a user's bug named by its line)."""
        results = []
        for technique in frame.parts:
            with blame(technique):
                results.append(getattr(technique, step)(*args))
        return results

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
        """Compile every program these settings draw with (cached after the first time), and
        set the material maps' filter."""
        self.gpu_scene.set_texture_filter(chosen_texture_filter(settings.texture_filter, self.glcontext.caps.software))
        frame = self._frame(settings, (16, 16), 0.0, None)
        variant = frame.view.lit_variant
        lighting.programs_for(self.programs, frame, variant)
        if variant == "lit":  # a program pair per material variant the scene's parts need
            for material in self.gpu_scene.material_variants(lighting.shading_models(frame)):
                lighting.programs_for(self.programs, frame, variant, material)
            # and each piece's without the local lights that cannot reach it (passes/light_reach.py)
            draw = lighting.draw_pass(self.programs, frame, variant)
            if draw.light_reach is not None:
                compile_pieces(self.gpu_scene, draw)
        self._each(frame, "prepare", frame)

    def off_reason(self, name: str, settings: RenderSettings | None = None) -> str | None:
        """Why technique `name` is off although asked for (None: it is on, or not asked for)."""
        settings = settings or self._settings
        if name not in settings.techniques:
            return None
        if name in self.unavailable:
            return self.unavailable[name]
        technique = registry.get(name)
        missing = [needed for needed in technique.requires if self.off_reason(needed, settings) or needed not in settings.techniques]
        if missing:
            return f"needs {', '.join(missing)} on"
        return technique.scene_needs(self.scene)

    def on_techniques(self, settings: RenderSettings) -> frozenset:
        """The techniques asked for that can run: supported here, with what they require on and
        what they need in the scene."""
        return frozenset(name for name in settings.techniques if name in self.techniques and self.off_reason(name, settings) is None)

    def camera_at(self, t: float, size: tuple[int, int]) -> CameraView:
        camera = self.scene.camera
        eye, target = camera.at(t)
        return CameraView.look_at(eye, target, camera.fov_deg, size[0] / max(size[1], 1), camera.near, camera.far)

    def _frame(self, settings, size, t, camera: CameraView | None) -> Frame:
        caps = self.glcontext.caps
        view, _ = registry.find_view(settings.view)
        frame = Frame(camera=camera or self.camera_at(t, size), size=size, settings=settings,
                      lod=settings.lod_policy(caps.renderer, caps.software), shadow_lod=settings.shadow_lod_policy,
                      gl_max_level=caps.max_tess_gen_level, software=caps.software,
                      on=self.on_techniques(settings), view=view,
                      own_map_uvs=self.gpu_scene.own_map_uvs)
        parts = []
        for technique in self.techniques.values():
            with blame(technique):
                if technique.takes_part(frame):
                    parts.append(technique)
        return replace(frame, parts=tuple(parts), available=tuple(self.techniques.values()))

    def _gpu_barrier(self, timer):
        """Frame.gpu_barrier: the timer's (it counts the wait as GPU time), else a glFinish on a
        software rasterizer (which would wait inside the next reading call anyway), else nothing."""
        if timer is not None:
            return timer.barrier
        return self.ctx.finish if self.glcontext.caps.software else (lambda: None)

    def _view_owner(self, frame):
        _, owner = registry.find_view(frame.view.name)
        return self.debug_views if owner is None else self.techniques[owner]

    def render(self, fbo, size: tuple[int, int], t: float = 0.0, *, camera: CameraView | None = None,
               timer=None, hud: dict | None = None, present: Present | None = None) -> Frame:
        """Draw one frame into `fbo` (size in pixels) at time `t` along the camera orbit.
        `present` (the viewer): where the image goes after the 3D passes -- resolved and scaled
        inside the frame's timed "present" section, the overlays drawn there at its size."""
        self.glcontext.debug.note_error_flag(self.ctx.error)  # left by code between frames (a UI)
        try:
            frame = self._draw(fbo, size, t, camera, timer, hud, present)
        except TesseraError as exc:
            if self._on_probation:  # a technique swapped in since the last frame broke it: back to the old one
                self._revert_reloads(exc.one_line())
            raise
        self._end_probation()
        # A GL error leaves glGetError's flag set, and moderngl raises it from the next call it
        # checks (in any later frame, even another pass): read it at both ends of a frame, so
        # an error is reported (KHR_debug counts it) instead of crashing the viewer or the bench.
        self.glcontext.debug.note_error_flag(self.ctx.error)
        return frame

    def _draw(self, fbo, size, t, camera, timer, hud, present) -> Frame:
        frame = replace(self._frame(self._settings, size, t, camera), gpu_barrier=self._gpu_barrier(timer))
        section = timer.section if timer is not None else (lambda name: nullcontext())
        if timer is not None:
            timer.begin_frame()
        with section("shadow"):
            self._each(frame, "render_maps", frame)
        with section("main"), pass_group(self.ctx, "main"):
            self._main_pass(fbo, frame)
        overlay_fbo, overlay_frame = fbo, frame
        if present is not None:
            with section("present"), pass_group(self.ctx, "present"):
                present.run()
            overlay_fbo, overlay_frame = present.fbo, replace(frame, size=present.size)
        with section("overlay"):
            covered = self._each(overlay_frame, "overlay", overlay_fbo, overlay_frame, hud or {})
        # A user's overlay that answers something else than a rectangle covers nothing we know of.
        self.overlay_extent = _union([r for r in covered if isinstance(r, tuple) and len(r) == 4])
        if timer is not None:
            timer.end_frame()
        return frame

    @property
    def output_srgb(self) -> bool:
        """Whether the lit image is encoded to sRGB on output (the scene's linear colour
        pipeline): the target it draws into must then be an sRGB one (OffscreenTarget(srgb=))."""
        return self.scene.color_pipeline == "linear"

    def _main_pass(self, fbo, frame: Frame) -> None:
        view = frame.view
        if view.main != "own":
            # Techniques' own passes whose results the lit pass reads (AO's) draw into their own
            # targets first; the frame's target is bound and cleared after them.
            self._each(frame, "before_lit", frame)
        fbo.use()
        self.ctx.viewport = (0, 0, *frame.size)
        background = view.background or BACKGROUND
        fbo.clear(*background, 1.0, depth=1.0)  # the sky as stored in either pipeline
        # Linear pipeline: GL encodes each lit fragment (and blends) into the sRGB target;
        # debug views show data (normals, levels, depths), written as they are.
        encode = self.output_srgb and view.name in ENCODED_VIEWS
        if encode:
            self.glcontext.GL.glEnable(GL_FRAMEBUFFER_SRGB)
        try:
            # A technique compositing its own sky (AO) writes it in linear light, encoded back to this one.
            self._draw_main(fbo, frame, srgb_to_linear(background) if encode else background)
        finally:
            if encode:
                self.glcontext.GL.glDisable(GL_FRAMEBUFFER_SRGB)

    def _draw_main(self, fbo, frame: Frame, background: tuple) -> None:
        ctx = self.ctx
        view = frame.view
        if view.main == "own":
            self._view_owner(frame).draw_view(fbo, frame, view)
            return
        # A technique that post-processes the lit image (AO) has the lit pass draw into its targets.
        finishing = [t for t, took in zip(frame.parts, self._each(frame, "begin_lit", frame, background)) if took]
        ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
        ctx.depth_func = "<"
        ctx.cull_face = "back"
        ctx.patch_vertices = 3
        if view.main == "overlay-only":
            self._view_owner(frame).draw_view(fbo, frame, view)
            return
        uniforms = {}
        for bound in self._each(frame, "bind", frame):
            uniforms.update(bound)
        with pass_group(ctx, "lit"):
            if view.offset_lit:
                ctx.polygon_offset = (1.0, 1.0)  # push the fill back so the lines win the depth test
            draw_scene(self.gpu_scene, lighting.draw_pass(self.programs, frame, view.lit_variant, uniforms))
            ctx.polygon_offset = (0.0, 0.0)
        if finishing:
            for technique in finishing:
                with blame(technique):
                    technique.finish_lit(fbo, frame)
            return
        if view.overlay:
            self._view_owner(frame).draw_view(fbo, frame, view)

    def reload_shaders(self, force: bool = False) -> list[str]:
        """Re-import users' techniques whose module changed, rebuild programs whose files
        changed; returns the current errors, one line each (the last good versions are kept).
        `reloaded` says afterwards whether anything was swapped in or rebuilt (or failed to)."""
        swapped = self.reload_techniques()
        touched = self.programs.reload_changed(force)
        self.reloaded = bool(swapped or touched)
        return self.programs.errors() + list(self.technique_errors.values())

    def reload_techniques(self) -> list[str]:
        """Swap in the new version of each user technique whose module file changed; a version
        that fails to import, declare or compile leaves the last good one drawing and its one
        line in `technique_errors` until an edit loads. Returns the names swapped in."""
        from tessera.passes import user

        swapped = []
        for name in user.changed():
            # The version drawing now, kept until a frame draws with the new one.
            self._on_probation[name] = (registry.get(name), registry.source(name), self.techniques.get(name))
            try:
                new_class = user.reload(name)
                self.unavailable.pop(name, None)
                self._add_technique(new_class)
                self.prepare(self._settings)  # compiles what the new version draws with
            except TesseraError as exc:
                self._revert(name, exc.one_line())
                continue
            self.technique_errors.pop(name, None)
            swapped.append(name)
            log.info("reloaded technique %s", name)
        return swapped

    def _revert(self, name: str, error: str) -> None:
        """Put technique `name`'s last good version back (class, source and instance)."""
        old_class, old_source, old = self._on_probation.pop(name)
        new = self.techniques.get(name)
        if new is not None and new is not old:
            new.release()
        registry.replace(old_class, old_source)
        if old is not None:
            self.techniques[name] = old
        else:
            self.techniques.pop(name, None)
        self.technique_errors[name] = error
        log.error("technique %s: %s; the last good version keeps drawing", name, error)

    def _revert_reloads(self, error: str) -> None:
        for name in list(self._on_probation):
            self._revert(name, error)
        self.prepare(self._settings)

    def _end_probation(self) -> None:
        """A frame drew with the reloaded versions: the old ones can go."""
        for name, (_, _, old) in self._on_probation.items():
            if old is not None and old is not self.techniques.get(name):
                old.release()
        self._on_probation.clear()

    def release(self) -> None:
        for technique in reversed(list(self.techniques.values())):
            technique.release()
        self.techniques.clear()
        self.debug_views.release()
        self.gpu_scene.release()
        self.programs.release()


def srgb_to_linear(color: tuple) -> tuple:
    """A colour's channels decoded from sRGB (scene.material.linear_from_srgb), as a tuple."""
    return tuple(float(c) for c in linear_from_srgb(color))


def _union(rects: list[tuple[int, int, int, int]]) -> tuple[int, int, int, int] | None:
    """The smallest (x, y, w, h) holding every rectangle, or None for none."""
    if not rects:
        return None
    x0, y0 = min(r[0] for r in rects), min(r[1] for r in rects)
    x1, y1 = max(r[0] + r[2] for r in rects), max(r[1] + r[3] for r in rects)
    return x0, y0, x1 - x0, y1 - y0
