"""The lit pass, and the `lighting` technique (shaders/lighting/, shaders/common/lighting.glsl).

The lit pass is one program per variant: shaders/lighting/mesh.vert (or the displaced-object
stages displacement hands it) and lit.frag. This module builds it from the techniques taking
part in the frame, in registry order, and names none of them: each adds its `#define`s
(`Technique.lit_defines`), binds its blocks and textures and returns its uniforms
(`Technique.bind`, collected by the renderer), and the technique that draws displaced objects
says how (`Technique.displaced_path`). The same pass, with other `#define`s, draws the lit
debug views (normals, tessellation level) and the flat-colour wireframe lines, so every view
sees exactly the geometry the lit image is made of.

The `lighting` technique is the thesis' own light: `I = k_a * I_a + k_d * I_l * max(N.L, 0)`,
times the albedo, from the scene's ambient light and sun; with shadows the diffuse term is
scaled by the shadow factor.
"""

from __future__ import annotations

from pyglm import glm

from tessera.gpu_scene import DrawPass
from tessera.passes.technique import THESIS, Technique

FLAT = "flat"  # the wireframe lines' variant: a flat colour, no technique


def variant_defines(frame, variant: str) -> dict:
    if variant == FLAT:
        return {"VIEW_FLAT": True}
    defines: dict[str, object] = {}
    for technique in frame.parts:
        defines.update(technique.lit_defines(frame, variant))
    if frame.view is not None and frame.view.lit_variant == variant:
        defines.update(frame.view.lit_defines)
    return defines


def programs_for(programs, frame, variant: str):
    """(plain, displaced, displaced path) programs of the lit pass for this frame and variant."""
    defines = variant_defines(frame, variant)
    frag = programs.stage_files("lighting", "lit", stages=("frag",))
    plain_files = programs.stage_files("lighting", "mesh", stages=("vert",)) | frag
    plain = programs.get("lighting/mesh", plain_files, defines)
    path = frame.displaced_path(FLAT if variant == FLAT else "lit")
    displaced = None
    if path is not None:
        files = plain_files if path.stages is None else path.stages | frag
        displaced = programs.get(f"lighting/{path.label}", files, defines | path.defines)
    return plain, displaced, path


def draw_pass(programs, frame, variant: str = "lit", uniforms: dict | None = None) -> DrawPass:
    """The lit pass (or one of its variants) with the camera's uniforms, the displaced path's,
    the shown view's and `uniforms` (what the techniques' `bind` returned)."""
    plain, displaced, path = programs_for(programs, frame, variant)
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
    return DrawPass("main", plain, displaced, values, patches=path.patches if path else True,
                    patches_per_draw=path.patches_per_draw if path else None,
                    displacement_scale=frame.settings.displacement_scale, object_binders=binders)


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
