"""Shader pipeline on a real context: file:line errors through includes, hot reload, KHR_debug."""

import shutil

import pytest

from tessera.errors import TesseraError
from tessera.gl.programs import SHADER_ROOT, ProgramLibrary

VERT = "#version 430 core\nvoid main() { gl_Position = vec4(0.0); }\n"


def test_syntax_error_in_an_included_file_names_that_file_and_line(gl, tmp_path):
    (tmp_path / "common").mkdir()
    (tmp_path / "common" / "lighting.glsl").write_text("// helpers\n\nvec3 shade() { return foo; }\n")
    (tmp_path / "t").mkdir()
    (tmp_path / "t" / "t.vert").write_text(VERT)
    (tmp_path / "t" / "t.frag").write_text('#version 430 core\n#include "lighting.glsl"\nout vec4 c;\nvoid main() { c = vec4(shade(), 1.0); }\n')
    library = ProgramLibrary(gl.ctx, [tmp_path, tmp_path / "common"])
    with pytest.raises(TesseraError) as error:
        library.technique("t")
    assert error.value.one_line().startswith(f"{tmp_path / 'common' / 'lighting.glsl'}:3: ")
    assert "foo" in error.value.one_line()
    assert "\n" not in error.value.one_line()


def test_link_errors_are_reported_too(gl, tmp_path):
    (tmp_path / "t").mkdir()
    (tmp_path / "t" / "t.vert").write_text("#version 430 core\nout vec3 x;\nvoid main() { x = vec3(0); gl_Position = vec4(0); }\n")
    (tmp_path / "t" / "t.frag").write_text("#version 430 core\nin vec4 x;\nout vec4 c;\nvoid main() { c = x; }\n")
    with pytest.raises(TesseraError, match="link"):
        ProgramLibrary(gl.ctx, [tmp_path]).technique("t")


def test_hot_reload_keeps_the_last_good_program_and_picks_up_the_fix(gl, tmp_path):
    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, shaders)
    library = ProgramLibrary(gl.ctx, [shaders, shaders / "common"])
    shader = library.technique("text")
    good = shader.program
    lighting = shaders / "text" / "text.frag"
    original = lighting.read_text()

    lighting.write_text(original.replace("out_color = vec4(", "out_color = vec4(undeclared_symbol + "))
    library.reload_changed()
    assert shader.program is good and shader.generation == 0
    assert shader.error and "text.frag:" in shader.error and "undeclared_symbol" in shader.error
    assert library.errors() == [shader.error]

    lighting.write_text(original.replace("u_color.a * coverage", "u_color.a * coverage * 1.0"))
    library.reload_changed()
    assert shader.error is None and shader.generation == 1 and shader.program is not good
    assert library.reload_changed() == []  # nothing changed since


def test_included_file_changes_trigger_a_reload(gl, tmp_path):
    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, shaders)
    from tessera.passes import lighting, registry

    library = ProgramLibrary(gl.ctx, [shaders, shaders / "common"])
    generated = {"techniques": lighting.composition(library, [registry.get("lighting")])}  # as the lit pass composes it
    shader = library.get("lighting/mesh", library.stage_files("lighting", "mesh", ("vert",)) | library.stage_files("lighting", "lit", ("frag",)),
                         {"LIGHTING": True, "LIGHT_SOURCES": True}, generated)
    common = shaders / "common" / "lighting.glsl"
    common.write_text(common.read_text() + "\n// touched\n")
    assert shader in library.reload_changed()
    assert shader.generation == 1


def test_debug_output_counts_errors(gl):
    before = gl.debug.errors
    gl.GL.glBindTexture(0x1234, 0)  # GL_INVALID_ENUM on purpose
    assert gl.debug.errors == before + 1
    assert "GL_INVALID_ENUM" in gl.debug.recent[-1][1]
    gl.ctx.error  # clear glGetError's flag too


def test_a_hook_file_of_a_technique_triggers_a_reload(gl, tmp_path):
    """The lit pass' composed files (a technique's hook file) are dependencies like any include."""
    from tessera.passes import lighting, registry

    shaders = tmp_path / "shaders"
    shutil.copytree(SHADER_ROOT, shaders)
    library = ProgramLibrary(gl.ctx, [shaders, shaders / "common"])
    generated = {"techniques": lighting.composition(library, [registry.get("lighting"), registry.get("specular")])}
    shader = library.get("lighting/mesh", library.stage_files("lighting", "mesh", ("vert",)) | library.stage_files("lighting", "lit", ("frag",)),
                         {"LIGHTING": True, "LIGHT_SOURCES": True}, generated)
    hook_file = shaders / "specular" / "specular.glsl"
    assert hook_file.resolve() in shader.dependencies
    hook_file.write_text(hook_file.read_text().replace("return blinn_phong(", "return 2.0 * blinn_phong("))
    assert shader in library.reload_changed() and shader.generation == 1 and shader.error is None
