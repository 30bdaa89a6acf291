"""The lit pass, and the `lighting` technique (shaders/lighting/, shaders/common/lighting.glsl).

The lit pass is one program per variant: shaders/lighting/mesh.vert (or the displaced-object
stages displacement hands it) and lit.frag, a skeleton that names no technique. This module
composes it from the techniques taking part in the frame, in registry order, and names none of
them either: each adds its GLSL files and hook functions (`Technique.lit_files`, `.hooks`: the
generated `#include <techniques>`, see `composition`) and its `#define`s (`.lit_defines`),
binds its blocks and textures and returns its uniforms (`.bind`, collected by the renderer;
`.bind_object` per object), and the technique that draws displaced objects says how
(`.displaced_path`).

Each part of the scene is drawn with the variant its material asks for (gpu_scene.MaterialVariant):
its alpha mode (mask: a discard; blend: coverage written as alpha), whether its mesh has vertex
colours or a second UV set, and its shading model -- a technique with a `shading_model` (pbr)
takes part only in the variant of the materials it shades, where its `brdf` hook replaces
Lambert and the response hooks (SHADING_MODEL); every other technique is in every variant. The same pass draws the lit debug views (a view's hook gives the colour)
and the flat-colour wireframe lines, so every view sees exactly the geometry the lit image is
made of.

The `lighting` technique is the thesis' own light: `I = k_a * I_a + k_d * I_l * max(N.L, 0)`,
times the albedo, from the scene's ambient light and sun; with shadows the diffuse term is
scaled by the shadow factor.
"""

from __future__ import annotations

from pyglm import glm

from tessera.errors import TesseraError
from tessera.gl.programs import GeneratedLine, function_definitions
from tessera.gpu_scene import CLASSIC, DrawPass, MaterialVariant
from tessera.passes.technique import HOOK_STAGES, THESIS, Technique

FLAT = "flat"  # the wireframe lines' variant: a flat colour, no technique
VIEW = "view"  # a lit debug view's variant: the view's colour instead of light
FRAME = "frame"  # the tbn view's capture: the shaded point's frame into four targets (VIEW_FRAME)

# Per stage: the generated dispatcher's first line, and how it calls one hook `{f}` (the
# signatures of common/lit_hooks.glsl). Light, response and ambient hooks each add their own
# term, so the sums keep the order (and the rounding) of one `+=` per technique.
DISPATCHERS = {
    "surface": ("void techniques_surface(inout Surface s) {", "    {f}(s);"),
    "normal": ("void techniques_normal(inout Surface s) {", "    {f}(s);"),
    "material": ("void techniques_material(inout Surface s) {", "    {f}(s);"),
    "light": ("void techniques_light(Surface s, inout vec3 direct) {", "    direct += {f}(s);"),
    "response": ("void techniques_response(inout vec3 sum, Surface s, vec3 to_light, vec3 radiance, float visibility) {",
                 "    sum += {f}(s, to_light, radiance) * visibility;"),
    "brdf": ("void techniques_brdf(inout vec3 sum, Surface s, vec3 to_light, vec3 radiance, float shadow, "
             "float visibility) {", "    sum += {f}(s, to_light, radiance, shadow, visibility);"),
    "ambient": ("void techniques_ambient(Surface s, inout vec3 ambient) {", "    ambient += {f}(s);"),
    "output": ("void techniques_output(Surface s, inout vec3 direct, inout vec3 ambient) {", "    {f}(s, direct, ambient);"),
}
assert tuple(DISPATCHERS) == HOOK_STAGES


def lit_techniques(frame, variant: str, shading: str = CLASSIC) -> list:
    """The techniques whose files and hooks the lit pass composes: those on, less the shading
    models other than `shading` (wireframe lines take none)."""
    if variant == FLAT:
        return []
    return [t for t in frame.parts if frame.technique(t.name) and t.shading_model in (None, shading)]


def shading_models(frame) -> frozenset:
    """The shading models of the techniques on in this frame (pbr's "metallic_roughness")."""
    return frozenset(t.shading_model for t in frame.parts if t.shading_model and frame.technique(t.name))


def variant_defines(frame, variant: str, material: MaterialVariant = MaterialVariant()) -> dict:
    if variant == FLAT:
        return {"VIEW_FLAT": True}
    defines: dict[str, object] = {}
    for technique in frame.parts:
        defines.update(technique.lit_constants)
        defines.update(technique.lit_defines(frame, variant))
    if any(t.hook_names("light") or t.hook_names("ambient") for t in lit_techniques(frame, variant)):
        defines["LIGHT_SOURCES"] = True
    if variant in (VIEW, FRAME):
        defines["LIT_VIEW" if variant == VIEW else "VIEW_FRAME"] = True
        return defines
    defines.update(material.defines())
    return defines


def composition(programs, techniques, view=None, view_owner=None) -> tuple[GeneratedLine, ...]:
    """lit.frag's `#include <techniques>`: each technique's files, then one dispatcher per
    stage calling its hooks in order (and, for a lit debug view, `techniques_view`). A call's
    errors point at the hook function's own definition."""
    hooks_file = programs.find_file("common/lit_hooks.glsl")
    lines = [GeneratedLine(f"// <techniques>: {', '.join(t.name for t in techniques) or 'none'}", (hooks_file, 1))]
    files = {t: [t.shader_file(programs, name) for name in t.lit_files] for t in techniques}
    includes = [path for t in techniques for path in files[t]]
    if view is not None:
        view_file = (view_owner or Technique).shader_file(programs, view.lit_file)
        includes.append(view_file)
    lines += [GeneratedLine(f'#include "{path}"', (path, 1)) for path in includes]
    for stage, (header, call) in DISPATCHERS.items():
        lines.append(GeneratedLine(header, (hooks_file, 1)))
        for t in techniques:
            for name in t.hook_names(stage):
                lines.append(GeneratedLine(call.format(f=name), ("function", name, _defining_file(t, stage, name, files[t]))))
        lines.append(GeneratedLine("}", (hooks_file, 1)))
    if view is not None:
        lines += [GeneratedLine("vec3 techniques_view(Surface s) {", (hooks_file, 1)),
                  GeneratedLine(f"    return {view.lit_hook}(s);", ("function", view.lit_hook, str(view_file))),
                  GeneratedLine("}", (hooks_file, 1))]
    return tuple(lines)


# --- `--dispatch subroutines` ------------------------------------------------------------------
#
# The thesis switched its modes with GLSL subroutines; tessera's default compiles a variant per
# set of techniques and view (above). Under subroutines the lit pass is one program per material
# variant (and displaced path) holding every available technique's hooks and every lit debug
# view: each hook is called through a subroutine uniform of its own choosing between the hook
# (the variant's own call line, so the arithmetic is the same) and nothing, the view through one
# choosing the view's colour or none, and the light through one choosing the lights' hooks or the
# unlit texture (LIGHT_SOURCES). What is on is then a per-draw choice (DrawPass.subroutines),
# not a program. A technique's `lit_defines` still pick the program (lighting's LIGHTING and
# shadows' SHADOWS change other techniques' code), so toggling those compiles once.

SUBROUTINES = "subroutines"
VARIANTS = "variants"
DISPATCH_MODES = (VARIANTS, SUBROUTINES)


def defining_techniques() -> tuple[str, ...]:
    """The registered techniques with `lit_defines` of their own: under subroutines, toggling
    one still selects another compiled program."""
    from tessera.passes import registry

    return tuple(t.name for t in registry.techniques() if t.lit_defines is not Technique.lit_defines)


def dispatch_notes(settings) -> list[str]:
    """The one line `render`, `view` and `bench` print under `--dispatch subroutines`: the part
    it does not switch without compiling."""
    if getattr(settings, "dispatch", VARIANTS) != SUBROUTINES:
        return []
    return [f"--dispatch subroutines: hooks and lit views switch by subroutine; the #defines of "
            f"{', '.join(defining_techniques()) or 'no technique'} (lit_defines) still select a compiled program, "
            "so toggling those compiles once"]


def by_subroutines(frame, variant: str, fragment=None) -> bool:
    """Whether this lit pass dispatches by subroutines (lit image and lit views; the wireframe
    lines and AO's pre-pass, other fragment stages, keep their variants)."""
    fragment = fragment or LIT_FRAGMENT
    return (getattr(frame.settings, "dispatch", VARIANTS) == SUBROUTINES and variant in ("lit", VIEW)
            and fragment == LIT_FRAGMENT)


def _parameters(header: str) -> tuple[str, str]:
    """A dispatcher header's parameter list and the names it passes on."""
    inside = header[header.index("(") + 1:header.rindex(")")]
    names = ", ".join(part.split()[-1] for part in inside.split(","))
    return inside, names


def hook_slots(techniques) -> list[tuple]:
    """(technique, stage, hook) for every hook of `techniques`, in dispatch order: slot k is
    subroutine uniform `techniques_hook_k`."""
    return [(t, stage, name) for stage in DISPATCHERS for t in techniques for name in t.hook_names(stage)]


def lit_views() -> list[tuple]:
    """(view, owner class or None) of every registered view with a lit-pass colour hook."""
    from tessera.passes import registry

    return [(view, registry.get(owner) if owner else None) for view, owner in registry.views() if view.lit_hook]


def subroutine_composition(programs, techniques, views) -> tuple[GeneratedLine, ...]:
    """lit.frag's `#include <techniques>` under subroutines: every technique's files and hook
    slots, every view's colour, the dispatchers calling the slots, and the light's choice."""
    hooks_file = programs.find_file("common/lit_hooks.glsl")
    here = (hooks_file, 1)
    lines = [GeneratedLine(f"// <techniques> by subroutine: {', '.join(t.name for t in techniques) or 'none'}", here)]
    files = {t: [t.shader_file(programs, name) for name in t.lit_files] for t in techniques}
    view_files = [(owner or Technique).shader_file(programs, view.lit_file) for view, owner in views]
    includes = [path for t in techniques for path in files[t]] + view_files
    lines += [GeneratedLine(f'#include "{path}"', (path, 1)) for path in dict.fromkeys(includes)]
    slots = hook_slots(techniques)
    calls = {stage: [] for stage in DISPATCHERS}
    for k, (t, stage, name) in enumerate(slots):
        header, call = DISPATCHERS[stage]
        params, names = _parameters(header)
        origin = ("function", name, _defining_file(t, stage, name, files[t]))
        lines += [GeneratedLine(f"subroutine void TechniquesHook{k}({params});", here),
                  GeneratedLine(f"subroutine(TechniquesHook{k}) void techniques_hook_{k}_on({params}) {{", here),
                  GeneratedLine(call.format(f=name), origin),
                  GeneratedLine("}", here),
                  GeneratedLine(f"subroutine(TechniquesHook{k}) void techniques_hook_{k}_off({params}) {{}}", here),
                  GeneratedLine(f"subroutine uniform TechniquesHook{k} techniques_hook_{k};", here)]
        calls[stage].append(f"    techniques_hook_{k}({names});")
    for stage, (header, _) in DISPATCHERS.items():
        lines.append(GeneratedLine(header, here))
        lines += [GeneratedLine(text, here) for text in calls[stage]]
        lines.append(GeneratedLine("}", here))
    lines += [GeneratedLine("subroutine bool TechniquesView(Surface s, out vec3 colour);", here),
              GeneratedLine("subroutine(TechniquesView) bool techniques_view_none(Surface s, out vec3 colour) {", here),
              GeneratedLine("    colour = vec3(0.0);", here),
              GeneratedLine("    return false;", here),
              GeneratedLine("}", here)]
    for j, ((view, _), path) in enumerate(zip(views, view_files)):
        lines += [GeneratedLine(f"subroutine(TechniquesView) bool techniques_view_{j}(Surface s, out vec3 colour) {{", here),
                  GeneratedLine(f"    colour = {view.lit_hook}(s);", ("function", view.lit_hook, str(path))),
                  GeneratedLine("    return true;", here),
                  GeneratedLine("}", here)]
    lines += [GeneratedLine("subroutine uniform TechniquesView techniques_view_choice;", here),
              GeneratedLine("bool techniques_view_shown(Surface s, out vec3 colour) {", here),
              GeneratedLine("    return techniques_view_choice(s, colour);", here),
              GeneratedLine("}", here),
              GeneratedLine("subroutine void TechniquesLighting(Surface s, inout vec3 direct, inout vec3 ambient);", here),
              GeneratedLine("subroutine(TechniquesLighting) void techniques_lit(Surface s, inout vec3 direct, "
                            "inout vec3 ambient) {", here),
              GeneratedLine("    techniques_light(s, direct);", here),
              GeneratedLine("    techniques_ambient(s, ambient);", here),
              GeneratedLine("}", here),
              GeneratedLine("subroutine(TechniquesLighting) void techniques_unlit(Surface s, inout vec3 direct, "
                            "inout vec3 ambient) {", here),
              GeneratedLine("    direct = s.albedo * s.sun_shadow;  // no light at all: as lit.frag's variant", here),
              GeneratedLine("}", here),
              GeneratedLine("subroutine uniform TechniquesLighting techniques_lighting_choice;", here),
              GeneratedLine("void techniques_lighting(Surface s, inout vec3 direct, inout vec3 ambient) {", here),
              GeneratedLine("    techniques_lighting_choice(s, direct, ambient);", here),
              GeneratedLine("}", here)]
    return tuple(lines)


def subroutine_candidates(frame, shading: str = CLASSIC) -> list:
    """The technique classes a subroutine program holds: every one available here (supported by
    the renderer) of this shading model or none, on or off, in registry order."""
    return [type(t) for t in frame.available if t.shading_model in (None, shading)]


def subroutine_choices(frame, variant: str, shading: str = CLASSIC) -> tuple[tuple[str, str], ...]:
    """Which function each subroutine uniform calls in this frame: a hook's when its technique
    is on (lit_techniques, as the variant would compose it), the shown view's colour, and the
    lights or the unlit texture (the variant's LIGHT_SOURCES rule)."""
    on = {type(t) for t in lit_techniques(frame, variant, shading)}
    choices = [(f"techniques_hook_{k}", f"techniques_hook_{k}_{'on' if t in on else 'off'}")
               for k, (t, _, _) in enumerate(hook_slots(subroutine_candidates(frame, shading)))]
    view = "techniques_view_none"
    if variant == VIEW:
        names = [v.name for v, _ in lit_views()]
        view = f"techniques_view_{names.index(frame.view.name)}"
    lit = any(t.hook_names("light") or t.hook_names("ambient") for t in on)
    choices += [("techniques_view_choice", view),
                ("techniques_lighting_choice", "techniques_lit" if lit else "techniques_unlit")]
    return tuple(choices)


def subroutine_defines(frame, material: MaterialVariant) -> dict:
    """The defines of a subroutine program: every candidate's constants, the defines of the
    techniques taking part (asked as for the lit image, so views share its program), the
    material's."""
    defines: dict[str, object] = {"DISPATCH_SUBROUTINES": True}
    for technique in subroutine_candidates(frame, material.shading):
        defines.update(technique.lit_constants)
    for technique in frame.parts:
        defines.update(technique.lit_defines(frame, "lit"))
    defines.update(material.defines())
    return defines


def _defining_file(technique, stage: str, name: str, files: list) -> str:
    """The file of `technique` that defines hook `name`; a TesseraError naming its files if none
    does (a missing hook is the technique's mistake, said before the driver says it worse)."""
    for path in files:
        if name in function_definitions(path.read_text(encoding="utf-8", errors="replace")):
            return str(path)
    shown = ", ".join(str(p) for p in files) or "(it lists no lit_files)"
    raise TesseraError(shown.split(", ")[0], f"technique {technique.name!r}: no function {name}() for its "
                       f"{stage!r} hook in {shown}")


def _composition_for(programs, frame, variant: str, shading: str = CLASSIC) -> tuple[GeneratedLine, ...]:
    """The composition for this frame, made once per set of techniques and view."""
    techniques = lit_techniques(frame, variant, shading)
    view = frame.view if variant == VIEW else None
    owner = None
    if view is not None:
        from tessera.passes import registry

        owner_name = registry.find_view(view.name)[1]
        owner = registry.get(owner_name) if owner_name else None
    key = ("lit composition", tuple(type(t) for t in techniques), view, owner)
    return programs.memo(key, lambda: composition(programs, [type(t) for t in techniques], view, owner))


LIT_FRAGMENT = ("lighting", "lit")  # shaders/lighting/lit.frag


def scene_material(frame) -> MaterialVariant:
    """The material variant of programs that draw every material alike (debug views, wireframe
    lines) and of the lit pass' own pair when no part's is asked (draw_pass, the renderer's
    prepare): per-map coordinates compiled in only where some material reads its own, so the
    default scene compiles nothing it does not draw with and, under subroutines, its views
    share the lit image's program."""
    return MaterialVariant(own_map_uvs=frame.own_map_uvs)


def programs_for(programs, frame, variant: str, material: MaterialVariant | None = None,
                 fragment: tuple[str, str] = LIT_FRAGMENT):
    """(plain, displaced, displaced path) programs of the lit pass for this frame, variant and
    material variant (debug views and wireframe lines draw every material alike). `fragment`
    (technique folder, role) replaces lit.frag by another fragment stage over the same geometry
    and composition (AO's depth pre-pass: ao/depth.frag)."""
    path = frame.displaced_path(FLAT if variant == FLAT else "lit")
    plain = lit_program(programs, frame, variant, material, fragment)
    displaced = lit_program(programs, frame, variant, material, fragment, path) if path is not None else None
    return plain, displaced, path


def lit_program(programs, frame, variant: str, material: MaterialVariant | None = None,
                fragment: tuple[str, str] = LIT_FRAGMENT, path=None, extra: dict | None = None):
    """One program of programs_for: the plain one, or the displaced `path`'s; `extra`: more
    `#define`s (a draw's reach of the local lights, passes/light_reach.py)."""
    if variant != "lit" or material is None:
        material = scene_material(frame)
    if by_subroutines(frame, variant, fragment):
        defines = subroutine_defines(frame, material)
        candidates = subroutine_candidates(frame, material.shading)
        views = lit_views()
        key = ("lit subroutines", tuple(candidates), tuple(v for v, _ in views))
        generated = {"techniques": programs.memo(key, lambda: subroutine_composition(programs, candidates, views))}
    else:
        defines = variant_defines(frame, variant, material)
        generated = {"techniques": _composition_for(programs, frame, variant, material.shading)}
    defines.update(extra or {})
    frag = programs.stage_files(*fragment, stages=("frag",))
    plain_files = programs.stage_files("lighting", "mesh", stages=("vert",)) | frag
    prefix = "lighting" if fragment == LIT_FRAGMENT else "/".join(fragment)
    if path is None:
        return programs.get(f"{prefix}/mesh", plain_files, defines, generated)
    files = plain_files if path.stages is None else path.stages | frag
    return programs.get(f"{prefix}/{path.label}", files, defines | path.defines, generated)


def draw_reach(frame, variant: str, fragment: tuple[str, str] = LIT_FRAGMENT):
    """The local lights' reach the lit image culls each draw by (passes/light_reach.py), or
    None: not for lit views, other fragment stages or `--dispatch subroutines`."""
    if variant != "lit" or fragment != LIT_FRAGMENT or by_subroutines(frame, variant, fragment):
        return None
    from tessera.passes.light_reach import light_reach

    return light_reach(lit_techniques(frame, variant), frame)


def draw_pass(programs, frame, variant: str = "lit", uniforms: dict | None = None,
              fragment: tuple[str, str] = LIT_FRAGMENT) -> DrawPass:
    """The lit pass (or one of its variants) with the camera's uniforms, the displaced path's,
    the shown view's and `uniforms` (what the techniques' `bind` returned). The lit variant
    draws each part with the programs of its material variant."""
    plain, displaced, path = programs_for(programs, frame, variant, fragment=fragment)
    camera = frame.camera
    values = {"u_view_proj": camera.view_proj, "u_eye": camera.eye, "u_view": camera.view}
    if path is not None:
        values.update(path.uniforms)
    view = frame.view
    if view is not None and view.lit_variant == variant and view.lit_uniforms is not None:
        values.update(view.lit_uniforms(frame))
    values.update(uniforms or {})
    binders = () if variant == FLAT else tuple(t.bind_object for t in frame.parts
                                               if type(t).bind_object is not Technique.bind_object)
    lit = variant == "lit"
    subroutines = by_subroutines(frame, variant, fragment)
    return DrawPass("main", plain, displaced, values, patches=path.patches if path else True,
                    marched=path.marched if path else False,
                    displaced_two_sided=path.two_sided if path else False,
                    patches_per_draw=path.patches_per_draw if path else None,
                    displacement_scale=frame.settings.displacement_scale, object_binders=binders,
                    cull_displaced=frame.lod.kind != "seed",
                    programs_for=(lambda material: programs_for(programs, frame, variant, material, fragment)[:2])
                    if lit else None,
                    light_reach=draw_reach(frame, variant, fragment),
                    reach_program=lambda material, displaced, defines: lit_program(
                        programs, frame, variant, material, fragment, path if displaced else None, defines),
                    shadings=shading_models(frame) if lit else frozenset(), blended="blend" if lit else "solid",
                    eye=camera.eye,
                    subroutines={shading: subroutine_choices(frame, variant, shading)
                                 for shading in {CLASSIC, *shading_models(frame)}} if subroutines else {})


def sun_uniforms(scene) -> dict:
    ambient = scene.ambient
    sun = scene.sun
    radiance = glm.vec3(*sun.color) * sun.intensity if sun else glm.vec3(0.0)
    direction = glm.normalize(glm.vec3(*sun.direction)) if sun else glm.vec3(0, -1, 0)
    return {
        "u_ambient": glm.vec3(*ambient.color) * ambient.intensity,
        "u_sun_direction": direction,
        "u_sun_radiance": radiance,
    }


class Lighting(Technique):
    """Ambient + Lambert diffuse light from the scene's sun, the thesis' lighting model."""

    name = "lighting"
    summary = "ambient + Lambert diffuse light from the sun: I = k_a*I_a + k_d*I_l*max(N.L, 0)"
    title = "Light"
    short = "L"
    bench = THESIS
    lit_files = ("lighting/sun.glsl",)
    hooks = {"light": "lighting_sun", "ambient": "lighting_ambient"}

    @classmethod
    def panel(cls, ui, state) -> None:
        """The scene's sun and ambient, edited in place: the renderer reads them every frame."""
        sun = getattr(state.scene, "sun", None)
        if sun is None:
            ui.note("this scene has no sun")
        else:
            changed, direction = ui.vector("direction", sun.direction, -1.0, 1.0)
            if changed and any(abs(v) > 1e-3 for v in direction):  # a zero vector has no direction
                sun.direction = direction
            changed, colour = ui.color("colour", sun.color)
            if changed:
                sun.color = colour
            changed, intensity = ui.slider("intensity", sun.intensity, 0.0, 4.0)
            if changed:
                sun.intensity = intensity
        ambient = getattr(state.scene, "ambient", None)
        if ambient is not None:
            changed, value = ui.slider("ambient I_a", ambient.intensity, 0.0, 1.0)
            if changed:
                ambient.intensity = value

    def lit_defines(self, frame, variant: str) -> dict:
        return {"LIGHTING": True}

    def bind(self, frame) -> dict:
        return sun_uniforms(self.gpu.scene)


TECHNIQUE = Lighting
