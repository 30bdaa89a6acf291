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


def programs_for(programs, frame, variant: str, material: MaterialVariant = MaterialVariant(),
                 fragment: tuple[str, str] = LIT_FRAGMENT):
    """(plain, displaced, displaced path) programs of the lit pass for this frame, variant and
    material variant (debug views and wireframe lines draw every material alike). `fragment`
    (technique folder, role) replaces lit.frag by another fragment stage over the same geometry
    and composition (AO's depth pre-pass: ao/depth.frag)."""
    if variant != "lit":
        material = MaterialVariant()
    defines = variant_defines(frame, variant, material)
    generated = {"techniques": _composition_for(programs, frame, variant, material.shading)}
    frag = programs.stage_files(*fragment, stages=("frag",))
    plain_files = programs.stage_files("lighting", "mesh", stages=("vert",)) | frag
    prefix = "lighting" if fragment == LIT_FRAGMENT else "/".join(fragment)
    plain = programs.get(f"{prefix}/mesh", plain_files, defines, generated)
    path = frame.displaced_path(FLAT if variant == FLAT else "lit")
    displaced = None
    if path is not None:
        files = plain_files if path.stages is None else path.stages | frag
        displaced = programs.get(f"{prefix}/{path.label}", files, defines | path.defines, generated)
    return plain, displaced, path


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
    return DrawPass("main", plain, displaced, values, patches=path.patches if path else True,
                    patches_per_draw=path.patches_per_draw if path else None,
                    displacement_scale=frame.settings.displacement_scale, object_binders=binders,
                    cull_displaced=frame.lod.kind != "seed",
                    programs_for=(lambda material: programs_for(programs, frame, variant, material, fragment)[:2])
                    if lit else None,
                    shadings=shading_models(frame) if lit else frozenset(), blended="blend" if lit else "solid",
                    eye=camera.eye)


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
