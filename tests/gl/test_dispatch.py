"""`--dispatch subroutines` (issue 14, deliver 4): the lit pass as one program whose hooks and
debug views GLSL subroutine uniforms choose per draw. It draws the golden images within their
tolerances (on llvmpipe every golden case was measured identical to the variants, bit for bit),
a users' technique and the pbr shading model exactly as the variants do, and a change of view
or of a hook's technique compiles no lit-pass program (under variants the same changes do)."""

import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from scenes import render
from test_golden import CASES, scene  # noqa: F401  (the courtyard fixture)
from test_pbr import PBR_LIT, pbr_material, plane_scene, sun_towards
from tessera.gl import subroutines
from tessera.gl.targets import OffscreenTarget
from tessera.passes import lighting, registry, user
from tessera.passes.displacement import parse_lod
from tessera.renderer import Renderer, RenderSettings
from tessera.scene.scene import Material, PointLight, SceneObject, Transform

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "techniques" / "fog"
GOLDEN_CASES = ("none", "future-all", "view-normals-parallax", "view-tesslevel-seed", "pointlights-shadows", "view-ao")
FOUR = frozenset({"displacement", "lighting", "shadows", "normalmap"})


@pytest.fixture
def counted_draws(monkeypatch):
    """How many draws went through the subroutine path (gl/subroutines.draw_indirect)."""
    count = [0]
    original = subroutines.draw_indirect

    def counting(*args):
        count[0] += 1
        return original(*args)

    monkeypatch.setattr(subroutines, "draw_indirect", counting)
    return count


@pytest.mark.parametrize("case", GOLDEN_CASES)
def test_subroutines_draw_the_golden_images(gl, no_gl_errors, golden, scene, counted_draws, case):  # noqa: F811
    image = render(gl, scene, replace(CASES[case], dispatch="subroutines"))
    assert counted_draws[0] > 0, "the lit pass did not dispatch by subroutines"
    golden(case, image)


def test_the_choices_reach_the_program(gl, scene, monkeypatch):  # noqa: F811
    """Every hook chosen off draws another image: the uniforms are what decides, not a variant."""
    settings = replace(CASES["future-all"], dispatch="subroutines")
    chosen = render(gl, scene, settings)
    choices = lighting.subroutine_choices
    monkeypatch.setattr(lighting, "subroutine_choices",
                        lambda *a: tuple((u, f.replace("_on", "_off")) for u, f in choices(*a)))
    assert np.abs(render(gl, scene, settings).astype(int) - chosen.astype(int)).max() > 64


def lit_programs(renderer) -> int:
    return sum(1 for p in renderer.programs.programs() if p.name.startswith("lighting/"))


SWITCHES = ({"view": "normals"}, {"view": "tesslevel"}, {"techniques": FOUR | {"specular"}},
            {"techniques": FOUR - {"normalmap"}}, {"techniques": FOUR | {"pointlights", "spotlights"}},
            {"techniques": FOUR | {"ao"}}, {"techniques": FOUR - {"displacement"}})


def compiled_by_switching(gl, scene, dispatch: str) -> int:  # noqa: F811
    """Lit-pass programs compiled by SWITCHES after the first frame (programs_for's cache)."""
    start = RenderSettings(techniques=FOUR, dispatch=dispatch, msaa=0, lod="fixed:2", shadow_map_size=256)
    renderer = Renderer(gl, scene, start)
    target = OffscreenTarget(gl.ctx, (96, 54), 0, srgb=renderer.output_srgb)
    try:
        renderer.render(target.fbo, target.size, 0.0)
        before = lit_programs(renderer)
        for change in SWITCHES:
            renderer.settings = start.with_changes(**change)
            renderer.render(target.fbo, target.size, 0.0)
        return lit_programs(renderer) - before
    finally:
        target.release()
        renderer.release()


def test_switching_views_and_techniques_compiles_no_lit_program(gl, no_gl_errors, scene):  # noqa: F811
    assert compiled_by_switching(gl, scene, "subroutines") == 0
    assert compiled_by_switching(gl, scene, "variants") >= len(SWITCHES) - 1  # what subroutines save


def test_a_users_technique_draws_the_same_under_both(gl, no_gl_errors, scene, tmp_path, counted_draws):  # noqa: F811
    shutil.copytree(EXAMPLE, tmp_path / "fog")
    with registry.preserved():
        assert user.load([str(tmp_path)], entry_points=False) == ["fog"]
        settings = RenderSettings(techniques=FOUR | {"fog", "ao"}, msaa=0, lod="fixed:2", shadow_map_size=256)
        variants = render(gl, scene, settings)
        by_subroutines = render(gl, scene, replace(settings, dispatch="subroutines"))
        without_fog = render(gl, scene, replace(settings, dispatch="subroutines", techniques=FOUR | {"ao"}))
    assert counted_draws[0] > 0
    assert np.array_equal(by_subroutines, variants)
    assert not np.array_equal(by_subroutines, without_fog)  # the fog hook ran


def test_pbr_and_classic_materials_draw_the_same_under_both(gl, no_gl_errors, counted_draws):
    scene = plane_scene(pbr_material((0.9, 0.6, 0.2), 1.0, 0.4), sun=sun_towards((0.3, 1.0, 0.4)), ambient=0.2,
                        points=[PointLight(position=(0.5, 1.0, 0.5), intensity=2.0, range=4.0, casts_shadows=False)])
    scene.objects.append(SceneObject("box", primitive="box", primitive_args={"size": (0.8, 0.8, 0.8)},
                                     transform=Transform(translation=(-0.8, 0.4, 0.0)),
                                     material=Material(albedo_color=(0.3, 0.5, 0.8))))
    for techniques in (PBR_LIT.techniques, PBR_LIT.techniques - {"pbr"}, PBR_LIT.techniques | {"specular"}):
        settings = replace(PBR_LIT, techniques=techniques)
        assert np.array_equal(render(gl, scene, replace(settings, dispatch="subroutines")), render(gl, scene, settings))
    assert counted_draws[0] > 0


def test_every_subroutine_program_compiles(gl):
    """The subroutine lit pass per material variant (shading model, alpha mode, vertex extras)
    and geometry, with every technique taking part (glslang cannot check subroutines:
    tests/unit/test_glslang.py). Errors are TesseraErrors naming file:line."""
    from tessera.gl.programs import ProgramLibrary
    from tessera.gpu_scene import CLASSIC, MaterialVariant

    class EverythingOn:  # what the builder reads of a frame: every technique on and taking part
        on = frozenset(registry.names())
        parts = available = [registry.get(name).__new__(registry.get(name)) for name in registry.names()]
        settings = RenderSettings(dispatch="subroutines", relief_shadows="on")  # the shadows' relief ray compiled in too
        lod = parse_lod("parallax")
        shadow_lod = None  # the shadow lookups' defines read it (passes/shadow.py lookup_defines)

        def technique(self, name):
            return name in self.on

    geometry_defines = ({}, {"PARALLAX": True}, {"HEIGHT_NORMALS": True})  # displacement's, for displaced objects
    programs = ProgramLibrary(gl.ctx, label_objects=False)
    frame = EverythingOn()
    views = lighting.lit_views()
    files = programs.stage_files("lighting", "mesh", stages=("vert",)) | programs.stage_files("lighting", "lit", stages=("frag",))
    variants = [MaterialVariant(shading, alpha, extras) for shading in (CLASSIC, "metallic_roughness")
                for alpha in ("opaque", "mask", "blend") for extras in (False, True)]
    try:
        for material in variants:
            candidates = lighting.subroutine_candidates(frame, material.shading)
            generated = {"techniques": lighting.subroutine_composition(programs, candidates, views)}
            for geometry in geometry_defines if material == MaterialVariant() else geometry_defines[:1]:
                shader = programs.get("lighting/mesh", files, lighting.subroutine_defines(frame, material) | geometry,
                                      generated)
                assert shader.program is not None
    finally:
        programs.release()
