"""Displacement mapping: the `displacement` technique, its LOD policies, their uniforms, and
draw chunking.

Two methods: per pixel (`parallax`, the default: shaders/displacement/parallax.glsl and
passes/parallax.py) and the thesis' tessellation (`screen`, `seed`, `fixed`). The technique
changes how displaced objects are drawn in every pass that draws the scene (`displaced_path`):
the lit pass, the shadow passes and the debug views ask it for their displaced-object stages.

The control shader picks per-edge levels (shaders/displacement/tess_lod.glsl); this module
parses the policy the user chose, feeds the shader its uniforms, and works out how many
patches one draw may hold on Mesa's llvmpipe: its draw module indexes tessellated output with
16 bits, so a draw whose evaluation shader emits more than 65,535 vertices renders garbage (and
10-20x slower). The worst case per patch is known from the policy's maximum level, so draws are
split into chunks that cannot exceed it.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from pyglm import glm

from tessera.errors import TesseraError
from tessera.passes.technique import THESIS, Setting, Technique, View

LLVMPIPE_MAX_VERTICES_PER_DRAW = 65_535
SEED_MAX_LEVEL = 50  # the seed rule's highest level (its Code 1)
# The default target: at 1280x720 (the benchmark's size) the cheapest measured setting whose
# PSNR against a sub-pixel ground truth reaches the thesis' rule's: 31.0 vs 30.7 dB at 0.78x
# its frame time (benchmarks/README.md, "LOD quality against cost"). 2 px gives ~37 dB at any
# size, at about twice the seed rule's cost at 1280x720.
DEFAULT_SCREEN_PIXELS = 5.0
# matches LOD_* in tess_lod.glsl; `silhouette` draws every patch at level 1 (LOD_FIXED)
LOD_POLICY_IDS = {"fixed": 0, "seed": 1, "screen": 2, "contour": 3, "silhouette": 0}
# `parallax`: no tessellation; each pixel ray-marches the height field (shaders/displacement/
# parallax.glsl). Its value is the march's step in height texels at the pixel's mip.
DEFAULT_PARALLAX_TEXELS_PER_STEP = 1.0
PARALLAX_MAX_STEPS = 32
# `contour`: both methods in one draw (tess_lod.glsl contour_weight): surfaces the camera sees
# at a grazing angle -- silhouettes, the far floor against the sky, the ends and tops of walls --
# tessellated at PX pixels per edge and displaced; the rest drawn flat at the parallax shell;
# every pixel marches from wherever its rasterized point lies in the slab.
DEFAULT_CONTOUR_PIXELS = 2.0
# |cos| of the view angle: fully displaced below the first (84 degrees from the normal), flat
# above the second (66 degrees). Measured (640x360, 2 views, against the sub-pixel truth, over
# parallax): 0.06..0.18 +0.0 dB, 0.10..0.20 +0.03 dB, 0.12..0.30 +0.5 dB, 0.15..0.40 +0.7 dB,
# each wider band at more tessellation; then (8 views, contour:64, benchmarks/lod_sweep.py)
# 0.10..0.40 +0.05 dB (640x360) and +0.08 dB (1280x720) over 0.15..0.40 at the same process
# CPU time, 0.05..0.40 no better, 0.20..0.50 and 0.15..0.55 worse (benchmarks/README.md).
CONTOUR_GRAZING = (0.10, 0.40)
# `silhouette`: the march of `parallax`, from a hull at the height field's highest point instead
# of the mean shell (one triangle per base triangle; at the part's open UV borders the patch's
# slab closed by walls: 7 triangles, displacement.tese), clipped per pixel: a ray that leaves
# the slab (or the part's UV domain at an open border) without meeting the field is discarded,
# and each hit writes its own depth. Its silhouettes are the march's, per pixel, with no
# subdivision; its value is the march's step in height texels, as parallax's.
MARCH_STEP_KINDS = ("parallax", "silhouette")  # the kinds whose value is the march's step
# `contour`'s patches seen edge-on at a corner (|cos| of the view angle below this) are drawn as
# `silhouette` draws every patch, in the same draw: their outline is then the march's, not their
# coarse geometry's (tess_lod.glsl contour_hull_patch).
CONTOUR_HULL = 0.10
NORMAL_PATHS = ("gs", "height")  # the thesis' geometry-shader face normals, or height-map derivatives
LOD_KINDS = ("auto", "parallax", "silhouette", "contour", "screen", "seed", "fixed")  # the order the viewer's L key cycles through
SHADOW_CASTERS = ("shell", "displaced")  # RenderSettings.shadow_casters
CASTER_SHADOW_LOD = "screen:16"  # displaced casters' shadow LOD where --shadow-lod is `camera`
SHADOW_LODS = ("seed", "fixed:1", "fixed:4", "fixed:16")  # the panel's shadow-pass tessellations, to measure


@dataclass(frozen=True)
class LodPolicy:
    kind: str  # "fixed" | "seed" | "screen" | "parallax" | "contour" | "silhouette"
    value: float = 0.0  # the level (fixed), the pixels per edge (screen, contour), texels per step (parallax)
    chosen_by: str = field(default="", compare=False)  # `--lod auto`: how it was chosen (lod_choice.LodChoice.describe)

    @property
    def label(self) -> str:
        """The policy as the HUD and the `wrote` line show it: `auto` says what it chose."""
        return f"{self} ({self.chosen_by})" if self.chosen_by else str(self)

    @property
    def tessellates(self) -> bool:
        return self.kind != "parallax"

    @property
    def marches(self) -> bool:
        """Whether the lit pass ray-marches the height field (parallax, contour, silhouette)."""
        return self.kind in ("parallax", "contour", "silhouette")

    def __str__(self) -> str:
        if self.kind == "seed":
            return "seed"
        return f"{self.kind}:{self.value:g}"

    def max_level(self, gl_max_level: int) -> float:
        if self.kind == "parallax":
            return 1.0
        if self.kind == "silhouette":
            return 3.0  # a patch with walls: inner level 3 (displacement.tese)
        if self.kind == "fixed":
            return float(min(self.value, gl_max_level))
        if self.kind == "seed":
            return float(min(SEED_MAX_LEVEL, gl_max_level))
        return float(gl_max_level)


def lod_kind(lod: str) -> str:
    """The policy's kind from its text (`screen:12` -> `screen`), without validating it."""
    return lod.split(":", 1)[0]


def parse_lod(text: str, flag: str = "--lod") -> LodPolicy:
    """`screen`, `screen:PX`, `seed`, `fixed:N`, `parallax`, `parallax:T` -> LodPolicy
    (TesseraError naming `flag` on anything else)."""
    match = re.fullmatch(r"\s*(screen|seed|fixed|parallax|contour|silhouette)(?::([0-9]*\.?[0-9]+))?\s*", text or "")
    if not match:
        raise TesseraError(flag, f"{text!r} is not one of screen[:PX], seed, fixed:N, parallax[:T], silhouette[:T], "
                                 "contour[:PX]")
    kind, value = match.group(1), match.group(2)
    if kind in MARCH_STEP_KINDS:
        step = DEFAULT_PARALLAX_TEXELS_PER_STEP if value is None else float(value)
        if not 0.125 <= step <= 16.0:
            raise TesseraError(flag, f"{kind} step {step:g} texels is outside 0.125..16")
        return LodPolicy(kind, step)
    if kind == "seed":
        if value is not None:
            raise TesseraError(flag, "seed takes no value")
        return LodPolicy("seed")
    if kind == "fixed":
        if value is None:
            raise TesseraError(flag, "fixed needs a level, e.g. fixed:16")
        level = float(value)
        if not 1.0 <= level <= 64.0:
            raise TesseraError(flag, f"fixed level {level:g} is outside 1..64")
        return LodPolicy("fixed", level)
    default = DEFAULT_CONTOUR_PIXELS if kind == "contour" else DEFAULT_SCREEN_PIXELS
    pixels = default if value is None else float(value)
    if not 0.5 <= pixels <= 1000.0:
        raise TesseraError(flag, f"screen target {pixels:g} pixels per edge is outside 0.5..1000")
    return LodPolicy(kind, pixels)


def lod_argument(flag: str, also: tuple[str, ...] = ()):
    """An argparse type checking a policy while the command line is parsed (before a scene is
    baked or loaded), its errors naming `flag`; `also`: words accepted as they are."""
    import argparse

    def check(text: str) -> str:
        if text.strip() in also:
            return text.strip()
        try:
            parse_lod(text, flag)
        except TesseraError as exc:
            raise argparse.ArgumentTypeError(exc.reason) from None
        return text.strip()

    return check


def vertices_per_patch(level: float) -> int:
    """Vertices the tessellator emits for one triangle patch with all levels = `level`
    (equal spacing): rings of 3k points for k = n, n-2, ... plus the centre when n is even."""
    n = max(1, math.ceil(level))
    rings = sum(3 * k for k in range(n, 0, -2))
    return rings + (1 if n % 2 == 0 else 0)


def triangles_per_patch(level: float) -> int:
    """Triangles of one triangle patch with all levels = `level` (equal spacing): between
    concentric rings of a and a-2 segments per side lie 3(2a-2) triangles; the innermost ring
    closes with 6 triangles around a centre point (a = 2) or is one triangle (a = 1)."""
    n = max(1, math.ceil(level))
    total = 0
    while n > 2:
        total += 3 * (n + n - 2)
        n -= 2
    return total + (6 if n == 2 else 1)


def patches_per_draw(policy: LodPolicy, gl_max_level: int, software: bool) -> int | None:
    """The most patches one draw may hold, or None (no limit) on hardware."""
    if not software or not policy.tessellates:
        return None
    worst = vertices_per_patch(policy.max_level(gl_max_level))
    return max(1, LLVMPIPE_MAX_VERTICES_PER_DRAW // worst)


def frustum_planes(view_proj: glm.mat4) -> list[glm.vec4]:
    """The six planes (inward normals, normalised) of a view-projection matrix (Gribb-Hartmann)."""
    rows = [glm.vec4(view_proj[0][i], view_proj[1][i], view_proj[2][i], view_proj[3][i]) for i in range(4)]
    planes = [rows[3] + rows[0], rows[3] - rows[0], rows[3] + rows[1], rows[3] - rows[1], rows[3] + rows[2], rows[3] - rows[2]]
    return [p / glm.length(glm.vec3(p)) for p in planes]


@dataclass(frozen=True)
class LodView:
    """Whose eye sets the tessellation: a position and how many pixels one unit covers."""

    eye: glm.vec3
    pixels_per_unit: float  # at distance 1 for perspective, absolute for orthographic
    orthographic: bool = False

    @staticmethod
    def perspective(eye: glm.vec3, projection: glm.mat4, viewport_height: int) -> "LodView":
        return LodView(eye, projection[1][1] * viewport_height * 0.5)

    @staticmethod
    def orthographic_view(eye: glm.vec3, projection: glm.mat4, map_size: int) -> "LodView":
        return LodView(eye, projection[1][1] * map_size * 0.5, True)


def lod_uniforms(policy: LodPolicy, lod_view: LodView, gl_max_level: int) -> dict:
    """The control shader's LOD inputs (and the march's). Patch culling belongs to the screen
    and contour policies: `seed` reproduces the thesis' rule as it was (no culling), `fixed`
    draws everything for tests."""
    uniforms = {}
    if policy.marches:
        uniforms.update({"u_parallax_texels_per_step": float(policy.value) if policy.kind in MARCH_STEP_KINDS
                         else DEFAULT_PARALLAX_TEXELS_PER_STEP,
                         "u_parallax_max_steps": PARALLAX_MAX_STEPS,
                         "u_parallax_pixels_per_unit": float(lod_view.pixels_per_unit)})
    if not policy.tessellates:
        return uniforms
    pixels = policy.kind in ("screen", "contour")
    uniforms.update({
        "u_cull_patches": pixels or policy.kind == "silhouette",
        "u_lod_policy": LOD_POLICY_IDS[policy.kind],
        "u_lod_fixed": float(policy.value) if policy.kind == "fixed" else 1.0,
        "u_lod_pixels": float(policy.value) if pixels else DEFAULT_SCREEN_PIXELS,
        "u_lod_max": policy.max_level(gl_max_level),
        "u_lod_eye": glm.vec3(lod_view.eye),
        "u_lod_proj_scale": float(lod_view.pixels_per_unit),
        "u_lod_ortho": lod_view.orthographic,
        "u_contour_grazing": glm.vec2(*CONTOUR_GRAZING),
        "u_contour_hull": CONTOUR_HULL,
    })
    return uniforms


def cull_uniforms(view_proj: glm.mat4, eye: glm.vec3, cull_backfaces: bool, max_displacement: float) -> dict:
    import numpy as np

    planes = np.array([tuple(p) for p in frustum_planes(view_proj)], dtype=np.float32)
    return {
        "u_cull_planes": planes,
        "u_cull_backfaces": cull_backfaces,
        "u_cull_eye": glm.vec3(eye),
        "u_cull_margin": float(max_displacement),
    }


def geometry_stage_files(programs, normals: str, *, shadow: bool = False) -> tuple[dict, dict]:
    """Stage files and defines for tessellated geometry in a pass.

    The lit pass adds lit.frag; the shadow pass depth.frag.
    """
    files = programs.stage_files("displacement", stages=("vert", "tesc", "tese"))
    defines: dict[str, object] = {}
    if shadow:
        defines["SHADOW_PASS"] = True
    elif normals == "gs":
        defines["GS_NORMALS"] = True
        files.update(programs.stage_files("displacement", stages=("geom",)))
    return files, defines


@dataclass(frozen=True)
class DisplacedPath:
    """How a pass draws displaced objects: the stage files before its fragment stage (None: the
    pass' own vertex stage, as parallax shells are), the defines, whether as patches, whether
    its fragments march (the parallax maps bound), and the uniforms these stages read (the lit
    and flat roles: the camera's LOD and culling)."""

    label: str  # names the programs: lighting/<label>, shadow/<label>
    stages: dict | None
    defines: dict
    patches: bool
    patches_per_draw: int | None
    uniforms: dict
    marched: bool = False
    two_sided: bool = False  # drawn unculled: `silhouette`'s hulls are entered from inside the slab too


def caster_lod(frame) -> LodPolicy:
    """The shadow passes' LOD for displaced casters under a marching LOD: the shadow LOD, or
    its default where it says `camera` (a marching camera has no tessellation to share)."""
    return frame.shadow_lod or parse_lod(CASTER_SHADOW_LOD, "--shadow-lod")


def displaced_casters(frame) -> bool:
    """Whether a marching LOD's shadow passes tessellate the displaced surface (at the shadow
    LOD) instead of drawing the parallax shells."""
    return frame.lod.marches and frame.settings.shadow_casters == "displaced"


def displaced_path(programs, frame, role: str) -> DisplacedPath:
    """`role`: "lit" (the lit pass and its variants), "flat" (its wireframe lines) or "depth"
    (shadow maps)."""
    lod = frame.lod
    marched = lod.marches and role != "depth"
    if role == "depth" and displaced_casters(frame):
        lod = caster_lod(frame)
    patches = lod.tessellates
    if not lod.tessellates or (lod.kind in ("contour", "silhouette") and role == "depth"):
        # Contour's and silhouette's shadows are parallax's: cast by the shells, the receiver
        # lifted onto them.
        label, stages, defines, patches = "parallax", None, {"PARALLAX": True}, False
    elif lod.kind == "silhouette":
        # The hull, unculled: an eye inside a face's slab (a box's top seen edge-on) sees the
        # field through the hull's back, where its ray leaves the slab (parallax.glsl).
        label, stages, defines = "silhouette", programs.stage_files("displacement", stages=("vert", "tesc", "tese")), \
            {"PARALLAX": True, "SILHOUETTE": True}
    elif lod.kind == "contour":
        # One draw, both methods: no geometry shader (the march gives every pixel its normal).
        label, stages, defines = "contour", programs.stage_files("displacement", stages=("vert", "tesc", "tese")), \
            {"PARALLAX": True, "CONTOUR": True}
    else:
        label = "displaced"
        stages, defines = geometry_stage_files(programs, frame.settings.normals, shadow=role == "depth")
        if role == "lit" and frame.settings.normals == "height":
            defines["HEIGHT_NORMALS"] = True
    uniforms = {}
    if role in ("lit", "flat"):
        camera = frame.camera
        uniforms.update(lod_uniforms(lod, frame.lod_view, frame.gl_max_level))
        uniforms.update(cull_uniforms(camera.view_proj, camera.eye, True, 0.0))
    return DisplacedPath(label, stages, defines, patches,
                         patches_per_draw(lod, frame.gl_max_level, frame.software) if patches else None, uniforms, marched,
                         two_sided=marched and lod.kind in ("silhouette", "contour"))


# The tesslevel view's one scale for both methods' work: triangles per patch (tessellation) and
# height lookups per pixel (the parallax march), log2 from 1 (blue) to this (red): level 64's
# 6,144 triangles and everything above 4,096 read red, the march's 1..33 lookups blue to cyan-green.
TESSLEVEL_SCALE_MAX = 4096
TESSLEVEL_LEGEND_COLORS = ("blue", "cyan", "green", "orange", "red")  # at 0, 1/4, 1/2, 3/4, 1 of the scale


def tesslevel_legend(frame=None) -> str:
    """The HUD's line for the tesslevel view: which count each colour of the heat scale stands for."""
    stops = len(TESSLEVEL_LEGEND_COLORS) - 1
    counts = [round(TESSLEVEL_SCALE_MAX ** (i / stops)) for i in range(stops + 1)]
    scale = ", ".join(f"{colour} {count}" for colour, count in zip(TESSLEVEL_LEGEND_COLORS, counts))
    per_pixel = "march and relief-shadow lookups" if _relief_ray_counted(frame) else "march lookups"
    return f"{scale}+ (triangles per patch, {per_pixel} per pixel)"


def _relief_ray_counted(frame) -> bool:
    """Whether the view's per-pixel count includes the relief-shadow ray's lookups: where the
    shadows technique compiles that ray in (passes/shadow.py relief_defines)."""
    from tessera.passes.shadow import relief_defines  # shadow.py imports this module's policies

    return frame is not None and bool(frame.technique("shadows")) and bool(relief_defines(frame))


def _tesslevel_uniforms(frame) -> dict:
    return {"u_view_max_count": float(TESSLEVEL_SCALE_MAX)}


class Displacement(Technique):
    """Height-mapped surfaces raised along their normals: by a per-pixel ray march (parallax)
    or by tessellation, as the `--lod` policy says."""

    name = "displacement"
    summary = "height maps raise surfaces: per-pixel ray march (parallax) or tessellation (screen, seed, fixed)"
    title = "Displacement"
    short = "D"
    bench = THESIS
    settings = (Setting("displacement_scale", None, "scales every material's displacement", panel_low=0.0, panel_high=3.0,
                        label="displacement"),
                Setting("shadow_casters", None, "under parallax and contour: shadows cast by the parallax shells, the receiver lifted onto "
                        "them (shell), or by the surface tessellated at --shadow-lod, no lift (displaced: measured, "
                        "over-shadows narrow grooves; benchmarks/README.md)",
                        flag="--shadow-casters", kind="choice", choices=SHADOW_CASTERS, label="shadow casters",
                        metavar="shell|displaced"),)
    lit_files = ("displacement/lit.glsl",)
    hooks = {"surface": "displacement_surface"}
    views = (View("tesslevel", "displacement's work as a heat map, one scale for both methods: triangles per patch "
                  f"(tessellation) and height lookups per pixel (parallax), blue 1 .. red {TESSLEVEL_SCALE_MAX}",
                  key="T", lit_hook="displacement_tesslevel_view", lit_file="displacement/tesslevel_view.glsl",
                  lit_uniforms=_tesslevel_uniforms, legend=tesslevel_legend),)

    def displaced_path(self, frame, role: str) -> DisplacedPath:
        return displaced_path(self.gpu.programs, frame, role)

    @classmethod
    def add_arguments(cls, parser, defaults) -> None:
        parser.add_argument("--lod", type=lod_argument("--lod", also=("auto",)), default=defaults.lod, metavar="POLICY",
                            help="displacement detail: auto (default: the setting measured best for this kind of device, "
                                 "passes/lod_table.json), parallax[:T] (per-pixel ray march, T height texels per step), "
                                 "silhouette[:T] (the march from a hull at the field's top, clipped per pixel: "
                                 "exact silhouettes, no tessellation), "
                                 "contour[:PX] (tessellation at PX pixels per edge where the surface is seen at a grazing angle, "
                                 "the march elsewhere), or tessellation: screen[:PX] (PX pixels per triangle edge), "
                                 "seed (the thesis' rule), fixed:N")
        parser.add_argument("--shadow-lod", type=lod_argument("--shadow-lod", also=("camera",)),
                            default=defaults.shadow_lod, metavar="POLICY",
                            help=f"LOD policy of the shadow pass for tessellated --lod policies, screen:PX in shadow-map texels "
                                 f"(default {defaults.shadow_lod}); `camera`: tessellate shadows as the camera sees. "
                                 "With --lod parallax or contour it applies to --shadow-casters displaced")
        super().add_arguments(parser, defaults)
        parser.add_argument("--normals", default=defaults.normals, choices=NORMAL_PATHS,
                            help="normals after displacement: gs (the thesis' geometry-shader face normals) or height "
                                 f"(height-map derivatives, no geometry shader); default {defaults.normals}")

    @classmethod
    def settings_from_args(cls, args, scene) -> dict:
        shadow_lod = None if args.shadow_lod in (None, "camera") else args.shadow_lod
        return {"lod": args.lod, "shadow_lod": shadow_lod, "normals": args.normals,
                **super().settings_from_args(args, scene)}

    @classmethod
    def panel(cls, ui, state) -> None:
        """The LOD policy with its own value, the displacement scale, the normals path and the
        shadow pass' LOD. `state.lods` is what the L key cycles through: a policy edited here
        replaces its kind there."""
        lod = state.settings.lod
        kind = lod_kind(lod)
        changed, index = ui.combo(f"LOD policy ({ui.key('cycle-lod')})", LOD_KINDS.index(kind), list(LOD_KINDS))
        if changed:
            lod = next(l for l in state.lods if lod_kind(l) == LOD_KINDS[index])
            kind = LOD_KINDS[index]
        if kind in ("screen", "contour"):
            moved, pixels = ui.slider("pixels per edge", float(parse_lod(lod).value), 1.0, 64.0, "%.0f")
            lod = f"{kind}:{pixels:.0f}" if moved else lod
        elif kind in MARCH_STEP_KINDS:
            moved, step = ui.slider("texels per step", float(parse_lod(lod).value), 0.25, 8.0, "%.2f")
            lod = f"{kind}:{step:.2f}" if moved else lod
        elif kind == "fixed":
            moved, level = ui.slider_int("fixed level", int(round(parse_lod(lod).value)), 1, 64)
            lod = f"fixed:{level}" if moved else lod
        if lod != state.settings.lod:
            state.update_settings(lod=lod)
            state.lods = [lod if lod_kind(l) == lod_kind(lod) else l for l in state.lods]
        super().panel(ui, state)
        normals = list(NORMAL_PATHS)
        current = normals.index(state.settings.normals) if state.settings.normals in normals else 0
        changed, index = ui.combo(f"normals ({ui.key('toggle-normals')})", current, ["geometry shader", "height derivatives"])
        if changed:
            state.update_settings(normals=normals[index])
        choices = [None, *SHADOW_LODS]
        current = choices.index(state.settings.shadow_lod) if state.settings.shadow_lod in choices else 0
        changed, index = ui.combo("shadow LOD", current, ["as the camera sees", *SHADOW_LODS])
        if changed:
            state.update_settings(shadow_lod=choices[index])


TECHNIQUE = Displacement
