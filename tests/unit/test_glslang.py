"""Every shader file, in every variant tessera compiles, passes glslangValidator (Debian's
glslang-tools) — a typo fails here before any GL context exists. The lit pass under `--dispatch
subroutines` is not among them: glslang has no GLSL subroutines ("feature not yet implemented");
tests/gl/test_dispatch.py compiles each of its variants on the GL driver instead."""

import itertools
import shutil
import subprocess

import pytest

from tessera.gl.programs import SHADER_ROOT, STAGES, expand

VARIANTS = {
    "displacement/displacement.tese": [{}, {"SHADOW_PASS": True}, {"GS_NORMALS": True}, {"VERTEX_EXTRAS": True}],
    "displacement/displacement.geom": [{}, {"VERTEX_EXTRAS": True}],
    "lighting/mesh.vert": [{}, {"PARALLAX": True}, {"VERTEX_EXTRAS": True}],
    "shadow/depth.vert": [{}, {"PARALLAX": True}, {"ALPHA_MASK": True}, {"ALPHA_MASK": True, "VERTEX_EXTRAS": True}],
    "shadow/depth.frag": [{}, {"ALPHA_MASK": True}],
}
GEOMETRY = ({}, {"PARALLAX": True}, {"HEIGHT_NORMALS": True})  # what displacement adds for displaced objects


class StubLights:
    lights = [None, None]  # two lights in use (LocalLights.lit_defines compiles the count in)
    slots = [0, -1]  # one light with a shadow map, one without


class StubFrame:
    """What the lit-pass builder reads of a frame, for a set of techniques (no GL)."""

    def __init__(self, on, view=None, lod="parallax", software=False, **settings):
        from tessera.passes import registry
        from tessera.passes.displacement import parse_lod
        from tessera.renderer import RenderSettings

        self.on = frozenset(on)
        self.parts = [registry.get(name).__new__(registry.get(name)) for name in registry.names() if name in self.on]
        for part in self.parts:  # local lights count their lights and shadow maps (LocalLights.lit_defines)
            part.lights = StubLights()
        self.view = view
        self.settings = RenderSettings(**settings)  # the default dispatch (variants)
        self.lod = parse_lod(lod)
        self.shadow_lod = None
        self.software = software  # the sun's packed PCF (passes/shadow.py packed_pcf) on software renderers

    def technique(self, name):
        return name in self.on

    def displaced_path(self, role):
        """As much of displacement's answer as the shadow lookups' defines read (passes/shadow.py
        lookup_defines): none without it; the tessellating LODs' own vertex stages (not mesh.vert)."""
        from tessera.passes.displacement import DisplacedPath

        if not self.technique("displacement"):
            return None
        return DisplacedPath("stub", {} if self.lod.tessellates else None, {}, self.lod.tessellates, None, {})


def lit_variants():
    """The lit pass as tessera composes it (passes/lighting.py: the techniques' files, hooks and
    defines), for the thesis' 16 subsets, each added technique alone and on the thesis' four,
    all together, each lit debug view and the wireframe lines; on plain, parallax and
    height-normal geometry."""
    import itertools

    from tessera.gl.programs import ProgramLibrary
    from tessera.passes import lighting, registry

    programs = ProgramLibrary(None)
    thesis, added = registry.thesis_techniques(), registry.added_techniques()
    sets = [c for r in range(len(thesis) + 1) for c in itertools.combinations(thesis, r)]
    sets += [(name,) for name in added] + [thesis + (name,) for name in added] + [registry.names()]
    cases = [(StubFrame(on), "lit") for on in sets]
    cases.append((StubFrame(thesis, relief_shadows="on"), "lit"))  # the shadows' relief ray, with and without
    cases.append((StubFrame(thesis, relief_shadows="auto"), "lit"))  # its rule
    cases.append((StubFrame(thesis, lod="contour"), "lit"))  # the sun's map point computed per pixel
    cases.append((StubFrame(thesis, software=True), "lit"))  # the sun's PCF from its packed copy
    everything = frozenset(registry.names())
    for view, owner in registry.views():
        if view.lit_hook:
            cases.append((StubFrame(registry.names(), view), "view"))
    cases.append((StubFrame(registry.names()), lighting.FLAT))
    for frame, variant in cases:
        for material in material_variants(frame, variant):
            techniques = [type(t) for t in lighting.lit_techniques(frame, variant, material.shading)]
            view = frame.view if variant == "view" else None
            owner = registry.get(registry.find_view(view.name)[1]) if view is not None and registry.find_view(view.name)[1] else None
            generated = {"techniques": lighting.composition(programs, techniques, view, owner)}
            for geometry in GEOMETRY if frame.technique("displacement") else GEOMETRY[:1]:  # its defines come with it
                defines = lighting.variant_defines(frame, variant, material) | geometry
                yield defines, generated
                if frame.on == everything and variant == "lit" and not material.defines() and not geometry:
                    # the local lights' other shadow-map counts (the stub's is one)
                    for count in (0, 2):
                        yield defines | {k: count for k in defines if k.endswith("_SHADOW_MAPS")}, generated


def material_variants(frame, variant):
    """Every material variant (shading model, alpha mode, vertex extras) where a shading model's
    technique is on; the classic opaque one elsewhere (the thesis' subsets stay as they were);
    in the lit image also each shading model with every map on the base colour's coordinates."""
    from tessera.gpu_scene import CLASSIC, MaterialVariant
    from tessera.passes import lighting

    shadings = lighting.shading_models(frame)
    if variant != "lit":
        return [MaterialVariant()]
    on_base_uv = [MaterialVariant(shading, own_map_uvs=False) for shading in (CLASSIC, *sorted(shadings))]
    if not shadings:
        return [MaterialVariant()] + on_base_uv
    return [MaterialVariant(shading, alpha, extras) for shading in (CLASSIC, *sorted(shadings))
            for alpha in ("opaque", "mask", "blend") for extras in (False, True)] + on_base_uv


def _future_variants():
    """The AO passes' tap count."""
    from tessera.passes import ao

    VARIANTS["lighting/lit.frag"] = list(lit_variants())
    for name in ("ssao", "blur"):
        VARIANTS[f"ao/{name}.frag"] = [{"AO_TAPS": ao.AO_TAPS}]


_future_variants()
STAGE_FILES = sorted(p for p in SHADER_ROOT.rglob("*") if p.suffix in STAGES)


def test_every_technique_has_stage_files():
    assert {p.parent.name for p in STAGE_FILES} >= {"displacement", "lighting", "shadow", "text", "debug"}


@pytest.mark.parametrize("stage_file", STAGE_FILES, ids=lambda p: str(p.relative_to(SHADER_ROOT)))
def test_glslang_accepts(stage_file, tmp_path):
    validator = shutil.which("glslangValidator")
    assert validator, "glslangValidator missing: make test installs Debian's glslang-tools"
    relative = str(stage_file.relative_to(SHADER_ROOT))
    for number, variant in enumerate(VARIANTS.get(relative, [{}])):
        defines, generated = variant if isinstance(variant, tuple) else (variant, None)
        source = expand(stage_file, [SHADER_ROOT, SHADER_ROOT / "common"], defines, generated)
        out = tmp_path / f"variant{number}{stage_file.suffix}"
        out.write_text(source.text)
        result = subprocess.run([validator, str(out)], capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, f"{relative} with {defines}: {result.stdout}{result.stderr}"


def test_glslang_rejects_a_broken_shader(tmp_path):
    broken = tmp_path / "broken.frag"
    broken.write_text("#version 430 core\nvoid main() { undeclared_thing; }\n")
    result = subprocess.run([shutil.which("glslangValidator"), str(broken)], capture_output=True, text=True)
    assert result.returncode != 0
