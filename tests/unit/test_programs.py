"""Shader pipeline without GL: include expansion, line maps, defines, driver-log mapping."""

import pytest

from tessera.errors import TesseraError
from tessera.gl.programs import SHADER_ROOT, display_path, expand, format_defines, map_driver_log


def write(folder, name, text):
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def test_include_expansion_keeps_a_line_map_to_the_real_files(tmp_path):
    write(tmp_path, "common/light.glsl", "// light\nfloat lit() { return 1.0; }\n")
    stage = write(tmp_path, "t/t.frag", '#version 430 core\n#include "light.glsl"\nvoid main() {}\n')
    source = expand(stage, [tmp_path / "common"], {"SHADOWS": True, "TAPS": 3, "OFF": False})
    lines = source.text.splitlines()
    assert lines[0] == "#version 430 core"
    assert "#define SHADOWS" in lines and "#define TAPS 3" in lines and not any("OFF" in line for line in lines)
    index = lines.index("float lit() { return 1.0; }")
    assert source.locate(index + 1) == ((tmp_path / "common/light.glsl").resolve(), 2)
    assert source.locate(lines.index("void main() {}") + 1) == (stage.resolve(), 3)
    assert (tmp_path / "common/light.glsl").resolve() in source.dependencies


def test_include_relative_to_the_including_file_wins(tmp_path):
    write(tmp_path, "t/x.glsl", "float near_one;\n")
    write(tmp_path, "common/x.glsl", "float far_one;\n")
    stage = write(tmp_path, "t/t.vert", '#version 430 core\n#include "x.glsl"\n')
    assert "near_one" in expand(stage, [tmp_path / "common"]).text


def test_each_file_is_included_once(tmp_path):
    write(tmp_path, "a.glsl", "float a;\n")
    write(tmp_path, "b.glsl", '#include "a.glsl"\nfloat b;\n')
    stage = write(tmp_path, "t.vert", '#version 430 core\n#include "a.glsl"\n#include "b.glsl"\n')
    assert expand(stage, []).text.count("float a;") == 1


def test_include_cycle_is_an_error_naming_the_chain(tmp_path):
    write(tmp_path, "a.glsl", '#include "b.glsl"\n')
    write(tmp_path, "b.glsl", '#include "a.glsl"\n')
    stage = write(tmp_path, "t.vert", '#version 430 core\n#include "a.glsl"\n')
    with pytest.raises(TesseraError, match="cycle"):
        expand(stage, [])


def test_missing_include_names_the_including_file(tmp_path):
    stage = write(tmp_path, "t.vert", '#version 430 core\n#include "nope.glsl"\n')
    with pytest.raises(TesseraError, match=r't.vert: #include "nope.glsl": not found'):
        expand(stage, [])


def test_stage_without_version_is_refused(tmp_path):
    with pytest.raises(TesseraError, match="must start with #version"):
        expand(write(tmp_path, "t.vert", "void main() {}\n"), [])


@pytest.mark.parametrize("driver_line", [
    "0:{n}(14): error: `foo' undeclared",      # Mesa
    "ERROR: 0:{n}: 'foo' : undeclared identifier",  # glslang, AMD, Intel
    "0({n}) : error C1008: undefined variable \"foo\"",  # NVIDIA
])
def test_driver_messages_are_mapped_to_file_and_line(tmp_path, driver_line):
    write(tmp_path, "common/lighting.glsl", "float a;\nfloat b = foo;\n")
    stage = write(tmp_path, "t/t.frag", '#version 430 core\n#include "lighting.glsl"\nvoid main() {}\n')
    source = expand(stage, [tmp_path / "common"], {"X": 1})
    n = source.text.splitlines().index("float b = foo;") + 1
    log = f"GLSL Compiler failed\n\nfragment_shader\n===============\n{driver_line.format(n=n)}\n"
    [message] = map_driver_log(log, {"fragment_shader": source})
    assert message.startswith(f"{(tmp_path / 'common/lighting.glsl').resolve()}:2: ")
    assert "foo" in message


def test_package_shaders_are_shown_relative_to_the_package():
    assert display_path(SHADER_ROOT / "common" / "lighting.glsl") == "shaders/common/lighting.glsl"


def test_false_defines_are_left_out():
    assert format_defines({"A": True, "B": 2, "C": False, "D": None}) == ["#define A", "#define B 2"]


def test_generated_includes_point_errors_at_the_hook_definitions(tmp_path):
    from tessera.gl.programs import GeneratedLine

    hooks = write(tmp_path, "tech/hooks.glsl", "// a technique\n\nvec3 tint(vec3 c) {\n    return c;\n}\n")
    stage = write(tmp_path, "t/t.frag", "#version 430 core\n#include <techniques>\nvoid main() {}\n")
    generated = {"techniques": (GeneratedLine(f'#include "{hooks}"', (hooks, 1)),
                                GeneratedLine("vec3 call_tint() { return tint(vec3(1.0)); }", ("function", "tint", str(hooks))),
                                GeneratedLine("vec3 call_gone() { return gone(); }", ("function", "gone", str(hooks))))}
    source = expand(stage, [], None, generated)
    lines = source.text.splitlines()
    assert source.locate(lines.index("vec3 tint(vec3 c) {") + 1) == (hooks.resolve(), 3)
    assert source.locate(lines.index("vec3 call_tint() { return tint(vec3(1.0)); }") + 1) == (hooks.resolve(), 3)
    assert source.locate(lines.index("vec3 call_gone() { return gone(); }") + 1) == (hooks, 1)  # not defined: the file
    assert hooks.resolve() in source.dependencies


def test_a_generated_include_nobody_generated_names_the_stage_line(tmp_path):
    stage = write(tmp_path, "t/t.frag", "#version 430 core\n\n#include <techniques>\n")
    with pytest.raises(TesseraError, match=r"t.frag:3: #include <techniques>: nothing was generated"):
        expand(stage, [])


def test_function_definitions_skip_prototypes_and_calls():
    from tessera.gl.programs import function_definitions

    text = "void f(inout Surface s);\nvec3 g(Surface s) {\n    return h(s);\n}\nvoid f(inout Surface s) {\n}\n"
    assert function_definitions(text) == {"g": 2, "f": 5}
