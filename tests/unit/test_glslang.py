"""Every shader file, in every variant tessera compiles, passes glslangValidator (Debian's
glslang-tools) — a typo fails here before any GL context exists."""

import itertools
import shutil
import subprocess

import pytest

from tessera.gl.programs import SHADER_ROOT, STAGES, expand

LIT_FEATURES = ["LIGHTING", "SHADOWS", "NORMALMAP", "HEIGHT_NORMALS"]
VARIANTS = {
    "lighting/lit.frag": [dict.fromkeys(c, True) for r in range(5) for c in itertools.combinations(LIT_FEATURES, r)]
    + [{"VIEW_NORMALS": True, "NORMALMAP": True}, {"VIEW_TESSLEVEL": True}, {"VIEW_FLAT": True}],
    "displacement/displacement.tese": [{}, {"SHADOW_PASS": True}, {"GS_NORMALS": True}],
    "lighting/mesh.vert": [{}, {"PARALLAX": True}],
    "shadow/depth.vert": [{}, {"PARALLAX": True}],
}
# Parallax (displacement per pixel) on top of every lit combination, and its debug views.
VARIANTS["lighting/lit.frag"] += [v | {"PARALLAX": True} for v in VARIANTS["lighting/lit.frag"] if "HEIGHT_NORMALS" not in v]


def _future_variants():
    """The future-work techniques' lit-pass variants (issue 8) and the AO passes' sample count."""
    from tessera.passes import ao, pointlights, spotlights

    lights = pointlights.defines() | spotlights.defines()
    VARIANTS["lighting/lit.frag"] += [
        {"SPECULAR": True, "LIGHTING": True}, pointlights.defines(), spotlights.defines(),
        lights | {"SHADOWS": True}, pointlights.defines() | {"SHADOWS": True, "SPECULAR": True},
        spotlights.defines() | {"SHADOWS": True, "SPECULAR": True, "NORMALMAP": True},
        lights | {"LIGHTING": True, "SHADOWS": True, "SPECULAR": True, "NORMALMAP": True, "HEIGHT_NORMALS": True} | ao.defines(),
    ]
    for name in ("ssao", "blur", "composite"):
        VARIANTS[f"ao/{name}.frag"] = [{"AO_SAMPLES": ao.AO_SAMPLES}]


_future_variants()
STAGE_FILES = sorted(p for p in SHADER_ROOT.rglob("*") if p.suffix in STAGES)


def test_every_technique_has_stage_files():
    assert {p.parent.name for p in STAGE_FILES} >= {"displacement", "lighting", "shadow", "text", "debug"}


@pytest.mark.parametrize("stage_file", STAGE_FILES, ids=lambda p: str(p.relative_to(SHADER_ROOT)))
def test_glslang_accepts(stage_file, tmp_path):
    validator = shutil.which("glslangValidator")
    assert validator, "glslangValidator missing: make test installs Debian's glslang-tools"
    relative = str(stage_file.relative_to(SHADER_ROOT))
    for number, defines in enumerate(VARIANTS.get(relative, [{}])):
        source = expand(stage_file, [SHADER_ROOT, SHADER_ROOT / "common"], defines)
        out = tmp_path / f"variant{number}{stage_file.suffix}"
        out.write_text(source.text)
        result = subprocess.run([validator, str(out)], capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, f"{relative} with {defines}: {result.stdout}{result.stderr}"


def test_glslang_rejects_a_broken_shader(tmp_path):
    broken = tmp_path / "broken.frag"
    broken.write_text("#version 430 core\nvoid main() { undeclared_thing; }\n")
    result = subprocess.run([shutil.which("glslangValidator"), str(broken)], capture_output=True, text=True)
    assert result.returncode != 0
