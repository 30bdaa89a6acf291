"""The lit pass: ambient + Lambert diffuse over the scene's sun (shaders/lighting/).

`I = k_a * I_a + k_d * I_l * max(N.L, 0)`, times the albedo; with shadows the diffuse term is
scaled by the shadow factor. The future-work techniques are variants of this one pass too:
`specular` (Blinn-Phong on every light), `pointlights` and `spotlights` (their light and
shadows), and `ao`, which makes it write direct light, ambient term and normal/depth to three
targets (passes/ao.py) instead of one colour. The same pass, with other `#define`s, draws the normals and
tessellation-level debug views and the flat-colour wireframe lines, so every view sees exactly
the geometry the lit image is made of.
"""

from __future__ import annotations

from pyglm import glm

from tessera.gpu_scene import DrawPass
from tessera.passes import ao, displacement, normalmap, pointlights, specular, spotlights


def variant_defines(frame, view: str) -> dict:
    defines: dict[str, object] = {}
    if frame.technique("lighting"):
        defines["LIGHTING"] = True
    if frame.technique("shadows"):
        defines["SHADOWS"] = True
    defines.update(normalmap.defines(frame.technique("normalmap")))
    defines.update(specular.defines(frame.technique("specular")))
    if frame.technique("pointlights"):
        defines.update(pointlights.defines())
    if frame.technique("spotlights"):
        defines.update(spotlights.defines())
    if view == "lit" and ao.wanted(frame):
        defines.update(ao.defines())
    if view == "normals":
        defines["VIEW_NORMALS"] = True
    elif view == "tesslevel":
        defines["VIEW_TESSLEVEL"] = True
    elif view == "flat":
        defines = {"VIEW_FLAT": True}
    return defines


def programs_for(programs, frame, view: str):
    """(plain, tessellated) programs of the lit pass for this frame's techniques and view."""
    defines = variant_defines(frame, view)
    frag = programs.stage_files("lighting", "lit", stages=("frag",))
    plain_files = programs.stage_files("lighting", "mesh", stages=("vert",)) | frag
    plain = programs.get("lighting/mesh", plain_files, defines)
    tessellated = None
    if frame.technique("displacement") and not frame.lod.tessellates:
        tessellated = programs.get("lighting/parallax", plain_files, defines | {"PARALLAX": True})
    elif frame.technique("displacement"):
        files, geometry_defines = displacement.geometry_stage_files(programs, frame.settings.normals)
        files |= frag
        tess_defines = defines | geometry_defines
        if frame.settings.normals == "height" and view != "flat":
            tess_defines["HEIGHT_NORMALS"] = True
        tessellated = programs.get("lighting/displaced", files, tess_defines)
    return plain, tessellated


def light_uniforms(scene, frame) -> dict:
    ambient = scene.ambient
    sun = scene.sun
    radiance = glm.vec3(*sun.color) * sun.intensity if sun else glm.vec3(0.0)
    direction = glm.normalize(glm.vec3(*sun.direction)) if sun else glm.vec3(0, -1, 0)
    return {
        "u_ambient": glm.vec3(*ambient.color) * ambient.intensity,
        "u_sun_direction": direction,
        "u_sun_radiance": radiance,
        "u_view_max_level": frame.lod.max_level(frame.gl_max_level),
    }


def draw_pass(programs, scene, frame, view: str = "lit", extra_uniforms: dict | None = None) -> DrawPass:
    plain, tessellated = programs_for(programs, frame, view)
    camera = frame.camera
    uniforms = {"u_view_proj": camera.view_proj, "u_eye": camera.eye, "u_view": camera.view}
    uniforms.update(light_uniforms(scene, frame))
    uniforms.update(displacement.lod_uniforms(frame.lod, frame.lod_view, frame.gl_max_level))
    uniforms.update(displacement.cull_uniforms(camera.view_proj, camera.eye, True, 0.0))
    uniforms.update(extra_uniforms or {})
    return DrawPass("main", plain, tessellated, uniforms, patches=frame.lod.tessellates,
                    patches_per_draw=displacement.patches_per_draw(frame.lod, frame.gl_max_level, frame.software),
                    displacement_scale=frame.settings.displacement_scale)
