"""The technique contract: start reading here.

A technique is one module (`passes/<name>.py`, or a user's `<folder>/<name>.py`) holding one
subclass of `Technique`, plus one shader folder (`shaders/<name>/`, or the user's folder). The
renderer, the lit-pass builder (passes/lighting.py), the viewer's panel and key map, `bench
--configs` and `report` know techniques only through this class and the registry
(passes/registry.py): none of them names one. Adding a technique is writing one subclass.

What a technique declares (class attributes, read without a GL context: `--help`, the key map
and the benchmark matrix use them before any window exists):

- `name`, `summary`, `short` (the report's axis label), `key` (a preferred viewer key; the
  key map otherwise gives it the next free one).
- what it needs: `requires` (techniques it builds on: it is off while they are off),
  `gl_limits` (minimum `ctx.info` values; `supported` reports the first one missing), and
  `scene_needs(scene)` (e.g. point lights need `[[point_light]]`s: without them the technique
  is off and the panel says why). `check_scene(scene)` refuses a scene it can never draw.
- `bench`: THESIS (in the thesis' 16-subset matrix), ADDED (measured on top of the thesis'
  four, alone and all together: `--configs future`), or NEVER (an overlay: never on while timing).
- the lit pass (shaders/lighting/lit.frag, a skeleton that names no technique): the GLSL files
  it adds (`lit_files`), its hook functions by stage (`hooks`: surface, normal, material, light,
  response, ambient, output; common/lit_hooks.glsl gives each its signature) and its
  `#define`s (`lit_defines`, while it takes part; `lit_constants`, the ones its files need to
  compile at all, such as array sizes and bindings). Files and hooks count while it is on.
- how the lit pass switches (`--dispatch`, passes/lighting.py): by default a program per set of
  techniques and view (`#define` variants: an off technique costs nothing per fragment); with
  `--dispatch subroutines` one program holds every technique's hooks and every lit view, and
  GLSL subroutine uniforms choose per draw which run (the thesis' way; no compile on a switch).
  Hooks need nothing extra for either: tessera writes the subroutine wrappers around them.
- a shading model (`shading_model`, e.g. pbr's "metallic_roughness"): the technique shades only
  the materials whose `SurfaceMaterial.shading` names it. The lit pass is then composed once more
  for those parts, with the technique's hooks, and its `brdf` hook replaces Lambert and every
  response hook there; every other material is drawn without them. Its alpha mode, vertex
  colours and maps are the material's in every variant.
- `settings`: its values, each a `Setting` with its CLI flag and panel control; `panel()` may
  draw its own controls instead.
- `views`: its debug views (`View`), with a key each.

What it does per frame (methods; each has a do-nothing default, so a technique writes only
what it needs). The renderer calls them, in registry order, for every technique that takes
part in the frame (`takes_part`: by default, when it is on; a technique whose debug view is
shown may take part while off, e.g. the shadow-map view draws the sun's map):

    displaced_path(frame, role)   how displaced objects are drawn (displacement's alone)
    prepare(frame)          compile the programs it will draw with (the first timed frame never
                            compiles: glmark2's `setup`)
    render_maps(frame)      depth maps before the main pass (shadow maps of every light)
    before_lit(frame)       its own passes whose results the lit pass reads (AO's depth pre-pass,
                            occlusion and blur at a lower resolution), before the frame's target
                            is bound and cleared; leave any framebuffer bound
    begin_lit(frame, bg)    take over the lit pass' targets (a post-process); True if it did
    bind(frame) -> dict     bind its uniform blocks and textures; return the lit pass' uniforms
    bind_object(obj, part) -> dict   the same per material drawn (its maps and values)
    light_reach(frame) -> Reach      where its lights can reach (point and spot lights), so each
                            draw's program holds only the lights that may reach its geometry
                            (passes/light_reach.py); None: everywhere
    finish_lit(fbo, frame)  after the lit pass, into the frame's target (the post-process' composite)
    draw_view(fbo, frame, view)   its debug view's own drawing (replacing or over the lit pass)
    overlay(fbo, frame, hud)      after everything (the text HUD); returns the rectangle it drew
                            into, (x, y, w, h) from the top left, so the viewer's panel avoids it
    release()               free every GL object it made (glmark2's `teardown`)

`__init__(gpu)` creates what does not depend on the settings (glmark2's `load`). Techniques
refer to each other by name (`frame.technique("shadows")`): a point light casts shadows when
the `shadows` technique is on, and that knowledge lives in passes/pointlights.py, nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, ClassVar, Mapping

from tessera.errors import TesseraError

HOOK_STAGES = ("surface", "normal", "material", "light", "response", "brdf", "ambient", "output")  # common/lit_hooks.glsl
THESIS = "thesis"  # one of the thesis' four benchmarked techniques: the 16-subset matrix
ADDED = "added"  # benchmarked on top of the thesis' four (`--configs future`)
NEVER = "never"  # an overlay: always off while timing
BENCH_KINDS = (THESIS, ADDED, NEVER)


@dataclass(frozen=True)
class Setting:
    """One value a technique lets the user change: a RenderSettings field for the built-ins
    (`ao_radius`), an entry of `RenderSettings.options` for everyone else (`fog_density`).
    A field's `default` may be None: the field's own default is the one source.

    `flag` is its CLI flag on render/view/bench/demo (None: panel only); `low`..`high` the
    values accepted (a TesseraError naming the flag otherwise); `panel_low`..`panel_high` the
    slider's range when it differs. `kind`: float, int, bool, choice, size (a texture size,
    picked from powers of two) or color (an RGB triple, written `R,G,B` on the command line)."""

    name: str
    default: Any
    help: str
    flag: str | None = None
    kind: str = "float"
    low: float | None = None
    high: float | None = None
    low_open: bool = False  # the range excludes `low` itself: (low, high]
    unit: str = ""  # appended to range errors ("world units")
    panel_low: float | None = None
    panel_high: float | None = None
    label: str | None = None  # the panel's label; default: the name with spaces
    fmt: str = "%.3f"  # the panel slider's number format
    choices: tuple = ()
    metavar: str | None = None

    def validate(self, value) -> None:
        """Raise TesseraError (naming the flag) when `value` is outside what the setting allows."""
        where = self.flag or self.name
        if self.kind == "choice":
            if value not in self.choices:
                raise TesseraError(where, f"{value!r} is not one of {', '.join(map(str, self.choices))}")
            return
        if self.kind == "color":
            if len(value) != 3 or not all(0.0 <= float(c) <= 1.0 for c in value):
                raise TesseraError(where, f"{value!r} is not an R,G,B colour with channels in 0..1")
            return
        if self.kind == "bool" or (self.low is None and self.high is None):
            return
        low_ok = self.low is None or (value > self.low if self.low_open else value >= self.low)
        high_ok = self.high is None or value <= self.high
        if not (low_ok and high_ok):  # NaN fails both
            span = f"({self.low:g}, {self.high:g}]" if self.low_open else f"{self.low:g}..{self.high:g}"
            raise TesseraError(where, f"{value:g} is outside {span}" + (f" {self.unit}" if self.unit else ""))

    @property
    def dest(self) -> str:
        """The argparse attribute of its flag (`--no-pcf` -> no_pcf)."""
        return self.flag.lstrip("-").replace("-", "_")

    def add_argument(self, parser, default) -> None:
        """Its flag on `parser`; argparse's default is None, so a flag left out is not a value.
        A bool flag sets the opposite of the default (`--no-pcf`)."""
        shown = _shown(default)
        if self.kind == "bool":
            parser.add_argument(self.flag, action="store_const", const=not default, default=None,
                                help=f"{self.help} (default: {'on' if default else 'off'})")
            return
        parsers = {"float": float, "int": int, "size": int, "color": _parse_color, "choice": str}
        parser.add_argument(self.flag, type=parsers[self.kind], default=None, metavar=self.metavar or self.kind.upper(),
                            choices=self.choices or None, help=f"{self.help} (default {shown})")

    @property
    def panel_range(self) -> tuple[float, float]:
        low = self.panel_low if self.panel_low is not None else (self.low if self.low is not None else 0.0)
        high = self.panel_high if self.panel_high is not None else (self.high if self.high is not None else 1.0)
        return float(low), float(high)

    @property
    def panel_label(self) -> str:
        return self.label or self.name.replace("_", " ")


def _parse_color(text: str) -> tuple[float, float, float]:
    import argparse

    try:
        channels = tuple(float(c) for c in text.split(","))
    except ValueError:
        channels = ()
    if len(channels) != 3:
        raise argparse.ArgumentTypeError(f"a colour is three numbers R,G,B in 0..1, not {text!r}")
    return channels


def _shown(value) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, tuple):
        return ",".join(_shown(v) for v in value)
    return str(value)


@dataclass(frozen=True)
class View:
    """A debug view: what `--view NAME` and its key show.

    `main` says how the main pass draws it: "lit" (the lit pass, then the owner's `draw_view`
    over it when `overlay`), "overlay-only" (the owner's `draw_view` alone, on `background`), or
    "own" (the owner's `draw_view` replaces the whole main pass). A view that is a colour of the
    lit pass names its GLSL function `vec3 f(Surface s)` (`lit_hook`, after the normal stage)
    and the file defining it (`lit_file`, in the owner's shader folder), plus the uniforms it
    reads (`lit_uniforms(frame)`); `legend(frame)` the HUD's line reading its colours."""

    name: str
    help: str
    key: str | None = None
    main: str = "lit"
    overlay: bool = False
    lit_hook: str | None = None
    lit_file: str | None = None
    background: tuple[float, float, float] | None = None  # None: the sky
    offset_lit: bool = False  # push the lit pass' depth back so overlay lines win (wireframe)
    lit_uniforms: Callable[[Any], dict] | None = None
    legend: Callable[[Any], str] | None = None  # a HUD line saying what the view's colours mean (frame -> text)

    @property
    def lit_variant(self) -> str:
        """The lit pass' variant this view draws: "view" (its colour) or "lit" (the light)."""
        return "view" if self.lit_hook else "lit"


@dataclass
class GpuContext:
    """What a technique is given to create and draw with: the context, the shader library,
    the scene (plain data, read live: the viewer edits lights in place), its GPU copy, and the
    settings the renderer started with (for sizes of what it allocates up front)."""

    glcontext: Any
    programs: Any  # tessera.gl.programs.ProgramLibrary
    scene: Any  # tessera.scene.scene.Scene
    gpu_scene: Any  # tessera.gpu_scene.GpuScene
    settings: Any  # tessera.renderer.RenderSettings

    @property
    def ctx(self):
        return self.glcontext.ctx


class Technique:
    """Base class of every technique; see the module docstring for the contract."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    title: ClassVar[str] = ""  # the panel section's heading (default: the name)
    short: ClassVar[str] = ""
    key: ClassVar[str | None] = None
    requires: ClassVar[tuple[str, ...]] = ()
    gl_limits: ClassVar[Mapping[str, int]] = {}
    bench: ClassVar[str] = ADDED
    # The lit pass: GLSL files included into lit.frag while the technique is on, relative to
    # `shader_dir` (None: the package's shaders/ folder, where TESSERA_SHADER_DIR can override
    # them), and its hook functions by stage (common/lit_hooks.glsl: one name, or a tuple).
    shader_dir: ClassVar[Path | None] = None
    lit_files: ClassVar[tuple[str, ...]] = ()
    # `#define`s its lit files need to compile at all (array sizes, bindings), whether it is on
    # or not: under `--dispatch subroutines` every technique's files are in the program.
    lit_constants: ClassVar[Mapping[str, object]] = {}
    shading_model: ClassVar[str | None] = None  # the SurfaceMaterial.shading it shades, alone (see above)
    hooks: ClassVar[Mapping[str, str | tuple[str, ...]]] = {}
    settings: ClassVar[tuple[Setting, ...]] = ()
    views: ClassVar[tuple[View, ...]] = ()

    def __init__(self, gpu: GpuContext):
        self.gpu = gpu

    @classmethod
    def hook_names(cls, stage: str) -> tuple[str, ...]:
        names = cls.hooks.get(stage, ())
        return (names,) if isinstance(names, str) else tuple(names)

    @classmethod
    def shader_file(cls, programs, relative: str) -> Path:
        """One of its GLSL files (a lit file or a view's), as an absolute path."""
        if cls.shader_dir is None:
            return programs.find_file(relative)
        path = (Path(cls.shader_dir) / relative).resolve()
        if not path.is_file():
            raise TesseraError(str(path), f"no such file (technique {cls.name!r} lists it)")
        return path

    # --- what it needs ---------------------------------------------------------------------

    @classmethod
    def supported(cls, info: Mapping[str, object]) -> str | None:
        """None, or why this GL implementation cannot run the technique (the first limit short)."""
        for limit, least in cls.gl_limits.items():
            have = info.get(limit)
            if isinstance(have, (tuple, list)):
                have = min(have)
            if have is None or have < least:
                return f"needs {limit} >= {least}, this renderer has {have}"
        return None

    @classmethod
    def scene_needs(cls, scene) -> str | None:
        """None, or what the scene lacks for this technique to show anything."""
        return None

    @classmethod
    def check_scene(cls, scene) -> None:
        """Raise TesseraError for a scene this technique can never draw (too many lights)."""

    # --- the command line ------------------------------------------------------------------

    @classmethod
    def add_arguments(cls, parser, defaults) -> None:
        """Its flags on render/view/demo/bench (an argparse group of its own): by default one
        per declared setting with a `flag`. `defaults` is RenderSettings() (built-ins' defaults)."""
        for setting in cls.settings:
            if setting.flag:
                setting.add_argument(parser, defaults.value(setting.name))

    @classmethod
    def settings_from_args(cls, args, scene) -> dict:
        """The setting values its flags give (name -> value, validated); a flag left out is
        left out, so the default (or the scene file's value) stands."""
        values = {}
        for setting in cls.settings:
            value = getattr(args, setting.dest, None) if setting.flag else None
            if value is not None:
                setting.validate(value)
                values[setting.name] = value
        return values

    # --- the viewer's panel ----------------------------------------------------------------

    @classmethod
    def has_panel(cls) -> bool:
        return bool(cls.settings) or cls.panel.__func__ is not Technique.panel.__func__

    @classmethod
    def panel(cls, ui, state) -> None:
        """This technique's section of the viewer's panel: by default one control per declared
        setting. `ui` is tessera.viewer.panel.PanelUI; `state` the ViewerState (its `settings`
        and its live `scene`)."""
        for setting in cls.settings:
            ui.setting(state, setting)

    # --- per frame -------------------------------------------------------------------------

    def takes_part(self, frame) -> bool:
        return frame.technique(self.name)

    def lit_defines(self, frame, variant: str) -> dict:
        """The lit pass' `#define`s for this frame; `variant` is "lit" (light), "view" (a lit
        debug view's colour), "frame" (the tbn view's capture of the shaded point's frame) or
        "flat" (wireframe lines, which take no technique)."""
        return {}

    def displaced_path(self, frame, role: str):
        """How displaced objects are drawn in a pass of `role` ("lit", "flat", "depth"):
        a passes.displacement.DisplacedPath, or None to leave them to another technique (the
        first one that answers draws them; with none, displaced objects are drawn plain)."""
        return None

    def prepare(self, frame) -> None:
        pass

    def render_maps(self, frame) -> None:
        pass

    def before_lit(self, frame) -> None:
        pass

    def begin_lit(self, frame, background) -> bool:
        return False

    def bind(self, frame) -> dict:
        return {}

    def bind_object(self, obj, part) -> dict:
        """Per material the lit pass draws (a gpu_scene.GpuObject and one of its GpuParts, whose
        `material` is a gpu_materials.GpuMaterial: the SurfaceMaterial as `surface`, every map
        uploaded in `textures`, `bind_map(key, unit)`): bind the maps this technique reads and
        return its uniforms. Parts sharing a mesh and a material are one instanced draw, asked
        once with one of their objects: depend on `part.material` only. Only techniques that
        override it are asked."""
        return {}

    def light_reach(self, frame):
        """A passes.light_reach.Reach: its lights' volumes and the `#define`s that leave a light
        out of a draw it cannot reach; None (the default) where its light reaches everywhere."""
        return None

    def finish_lit(self, fbo, frame) -> None:
        pass

    def draw_view(self, fbo, frame, view: View) -> None:
        raise AssertionError(f"{self.name} declares view {view.name} but does not draw it")

    def overlay(self, fbo, frame, hud: dict) -> tuple[int, int, int, int] | None:
        """Draw over the finished frame; return the pixels covered (x, y, w, h, y down), or None."""
        return None

    def release(self) -> None:
        pass
