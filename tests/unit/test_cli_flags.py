"""Bad flags, as users type them: exactly one line `tessera: --flag: …` on stderr and exit 2,
for every sub-command, before any scene is baked or any GL context made. Issue 13's cases are
listed one by one; the generic tests below them walk every flag of every command, so a flag
added later is covered without a new line here."""

from __future__ import annotations

import argparse
import re

import pytest
from test_failure_modes import no_gl  # noqa: F401  (a fixture)

from tessera.cli import build_parser, main, verbosity

BOX_SCENE = 'format = "tessera.scene/1"\n[[object]]\nprimitive = "box"\n'


@pytest.fixture
def no_work(no_gl, monkeypatch):
    """Refusals must come before a GL context (no_gl) or a bake of the default scene."""
    import tessera.assets.bake as bake  # where the commands look it up, at the call

    monkeypatch.setattr(bake, "default_scene_path", lambda *_, **__: pytest.fail("reached the bake"))


def refused(argv, capsys) -> str:
    """Run the command; it must exit 2 with one line on stderr and nothing on stdout. The line."""
    code = main(argv)
    captured = capsys.readouterr()
    lines = captured.err.splitlines()
    assert code == 2 and len(lines) == 1, (argv, code, captured.err)
    assert captured.out == "" and "Traceback" not in captured.err and "usage:" not in captured.err
    return lines[0]


ISSUE_CASES = [
    (["render", "--time", "inf"], "--time", "finite"),
    (["render", "--time", "nan"], "--time", "finite"),
    (["view", "--time", "inf"], "--time", "finite"),
    (["demo", "--time", "-inf"], "--time", "finite"),
    (["render", "--size", "0x0"], "--size", "outside 1..16384"),
    (["render", "--size", "99999x99999"], "--size", "outside 1..16384"),
    (["render", "--size", "-5x10"], "--size", "must look like 640x360"),
    (["render", "--msaa", "3"], "--msaa", "0, 2, 4, 8, 16"),
    (["render", "--view", "foo"], "--view", "unknown value 'foo'"),
    (["render", "--normals", "x"], "--normals", "unknown value 'x'; choose from gs, height"),
    (["render", "--shadow-lod", "screen:0"], "--shadow-lod", "outside 0.5..1000"),
    (["render", "--lod", "fixed:0"], "--lod", "outside 1..64"),
    (["render", "--shadow-map-size", "16"], "--shadow-map-size", "power of two from 64 to 16384"),
    (["render", "--shadow-map-size", "100"], "--shadow-map-size", "power of two from 64 to 16384"),
    (["bench", "--shadow-map-size", "100"], "--shadow-map-size", "power of two"),
    (["bench", "--lods", "screen:0", "--quality"], "--lods", "outside 0.5..1000"),
    (["render", "--bogus"], "--bogus", "unknown flag (`tessera render --help`"),
    (["report", "r.json", "-o"], "--output", "expected one argument"),
    (["nonsense"], "unknown command 'nonsense'", "choose from info, render"),
]


@pytest.mark.parametrize("argv,flag,reason", ISSUE_CASES, ids=[" ".join(c[0]) for c in ISSUE_CASES])
def test_each_bad_flag_is_one_line_naming_it(argv, flag, reason, capsys, no_work, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    line = refused(argv, capsys)
    assert line.startswith(f"tessera: {flag}"), line
    assert reason in line, line


def test_msaa_error_and_help_list_the_same_values():
    from tessera.gl import MSAA_LEVELS

    listed = ", ".join(map(str, MSAA_LEVELS))
    render = subcommands()["render"]
    msaa = next(a for a in render._actions if "--msaa" in a.option_strings)
    assert listed in msaa.help
    with pytest.raises(argparse.ArgumentTypeError, match=re.escape(listed)):
        msaa.type("3")


def test_verbose_is_accepted_before_and_after_the_command():
    parser = build_parser()
    assert verbosity(parser.parse_args(["render"])) == 0
    assert verbosity(parser.parse_args(["render", "-v"])) == 1
    assert verbosity(parser.parse_args(["-v", "render"])) == 1
    assert verbosity(parser.parse_args(["-v", "render", "-vv"])) == 3
    assert verbosity(parser.parse_args(["bench", "--verbose"])) == 1


def test_a_value_starting_with_a_dash_reaches_the_flags_own_check(capsys, no_work):
    assert main(["render", "--time", "-5", "--size", "-5x10"]) == 2
    assert capsys.readouterr().err.strip() == "tessera: --size: must look like 640x360 (width x height in pixels), not '-5x10'"


# --------------------------------------------------------------------------------------------
# Every flag of every command, generically


def subcommands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


def required_positionals(parser) -> list[str]:
    """Stand-ins for a command's positional arguments, so the flag is what fails."""
    return ["x.json" for a in parser._actions if not a.option_strings and a.required]


def value_flags():
    for name, parser in subcommands().items():
        for action in parser._actions:
            if action.option_strings and action.nargs is None:
                yield name, parser, action


CHOICE_FLAGS = [(name, a.option_strings[-1], tuple(a.choices)) for name, _, a in value_flags() if a.choices]
TYPED_FLAGS = [(name, a.option_strings[-1]) for name, _, a in value_flags() if a.type is not None and not a.choices]
VALUE_FLAGS = [(name, a.option_strings[-1]) for name, _, a in value_flags()]


@pytest.mark.parametrize("command,flag,choices", CHOICE_FLAGS, ids=[f"{c} {f}" for c, f, _ in CHOICE_FLAGS])
def test_every_flag_with_choices_refuses_another_in_one_line(command, flag, choices, capsys, no_work):
    line = refused([command, *required_positionals(subcommands()[command]), flag, "not-a-choice"], capsys)
    assert line == f"tessera: {flag}: unknown value 'not-a-choice'; choose from {', '.join(choices)}"


@pytest.mark.parametrize("command,flag", TYPED_FLAGS, ids=[f"{c} {f}" for c, f in TYPED_FLAGS])
def test_every_typed_flag_refuses_nonsense_in_one_line(command, flag, capsys, no_work):
    line = refused([command, *required_positionals(subcommands()[command]), flag, "nonsense!"], capsys)
    assert line.startswith(f"tessera: {flag}: ") and "nonsense!" in line, line


@pytest.mark.parametrize("command,flag", VALUE_FLAGS, ids=[f"{c} {f}" for c, f in VALUE_FLAGS])
def test_every_flag_without_its_value_is_one_line(command, flag, capsys, no_work):
    line = refused([command, *required_positionals(subcommands()[command]), flag], capsys)
    assert line == f"tessera: {flag}: expected one argument", line


@pytest.mark.parametrize("command", sorted(subcommands()))
def test_every_command_refuses_an_unknown_flag_in_one_line(command, capsys, no_work):
    line = refused([command, *required_positionals(subcommands()[command]), "--no-such-flag"], capsys)
    assert line == f"tessera: --no-such-flag: unknown flag (`tessera {command} --help` lists the flags)"


@pytest.mark.parametrize("command", [name for name, parser in subcommands().items() if required_positionals(parser)])
def test_a_missing_argument_is_one_line(command, capsys, no_work):
    line = refused([command], capsys)
    assert line.startswith("tessera: the following arguments are required: ")


def test_the_generic_tests_found_the_flags():
    """Guards the walk itself: it must see the flags the issue named."""
    assert {(command, flag) for command, flag, _ in CHOICE_FLAGS} >= {("render", "--view"), ("render", "--normals")}
    assert {("render", "--size"), ("render", "--msaa"), ("render", "--time"), ("view", "--time"),
            ("bench", "--frames"), ("render", "--shadow-map-size")} <= set(TYPED_FLAGS)
    assert ("report", "--output") in VALUE_FLAGS


# --------------------------------------------------------------------------------------------
# Output paths checked before any work, and scenes render would refuse


@pytest.mark.parametrize("argv", [
    ["render", "--out", "/proc/tessera-out.png"],
    ["demo", "--headless", "--out", "/proc/tessera-out.png"],
    ["bench", "--frames", "1", "--out", "/proc/tessera-out.json"],
    ["bench", "--frames", "1", "--csv", "/proc/tessera-out.csv"],
    ["bench", "--quality", "--out", "/proc/tessera-out.json"],
    ["bench", "--soak", "1", "--out", "/proc/tessera-out.json"],
], ids=lambda argv: " ".join(argv[:2]))
def test_an_output_nobody_can_create_is_refused_before_any_work(argv, capsys, no_work, tmp_path):
    """/proc lets no one create files, though its mode bits (and root) say it is writable:
    only trying tells, and the try must come before the scene, the context and the frame."""
    scene = tmp_path / "box.toml"
    scene.write_text(BOX_SCENE)
    line = refused([*argv, "--scene", str(scene)], capsys)
    assert line.startswith(f"tessera: {argv[-1]}: cannot write"), line


def test_report_checks_its_outputs_before_drawing(capsys, tmp_path, monkeypatch):
    from test_failure_modes import results_file
    import tessera.report.charts as charts

    monkeypatch.setattr(charts, "all_charts", lambda *_: pytest.fail("drew charts before checking the output"))
    results = str(results_file(tmp_path))
    assert refused(["report", results, "-o", "/proc/report.html"], capsys).startswith("tessera: /proc/report.html: cannot write")
    assert refused(["report", results, "--png", "/proc/charts"], capsys).startswith("tessera: /proc/charts")


def test_the_screenshot_path_is_tried_before_the_window_opens():
    from tessera.errors import TesseraError
    from tessera.viewer.screenshot import check_output_png

    with pytest.raises(TesseraError, match="cannot write"):
        check_output_png("/proc/tessera-shot.png")


def nine_point_lights(tmp_path):
    scene = tmp_path / "nine.toml"
    scene.write_text(BOX_SCENE + "[[point_light]]\nposition = [0, 1, 0]\n" * 9)
    return scene


@pytest.mark.parametrize("command", [["inspect"], ["render", "--scene"], ["bench", "--frames", "1", "--scene"]],
                         ids=lambda c: c[0])
def test_inspect_refuses_what_render_refuses(command, tmp_path, capsys, no_work):
    scene = nine_point_lights(tmp_path)
    line = refused([*command, str(scene)], capsys)
    assert line == f"tessera: {scene}: point_light[8]: 9 [[point_light]] tables; tessera draws at most 8"


def test_inspect_notes_the_lights_that_get_no_shadow_map(tmp_path, capsys):
    import json

    scene = tmp_path / "three.toml"
    scene.write_text(BOX_SCENE + "[[spot_light]]\ncasts_shadows = true\n" * 3)
    assert main(["inspect", "--json", str(scene)]) == 0
    notes = json.loads(capsys.readouterr().out)["notes"]
    assert notes == ["3 [[spot_light]] tables cast shadows; tessera gives the first 2 a shadow map, "
                     "so spot_light[2] casts none"]


def test_a_size_past_the_renderers_limits_names_the_limit():
    from types import SimpleNamespace

    from tessera.errors import TesseraError
    from tessera.gl.targets import check_target_size

    ctx = SimpleNamespace(info={"GL_MAX_RENDERBUFFER_SIZE": 16384, "GL_MAX_TEXTURE_SIZE": 8192,
                                "GL_MAX_VIEWPORT_DIMS": (16384, 16384)})
    check_target_size(ctx, (8192, 100))
    with pytest.raises(TesseraError) as caught:
        check_target_size(ctx, (100, 8193))
    assert caught.value.one_line() == "--size: 100x8193 is larger than this renderer allows (GL_MAX_TEXTURE_SIZE is 8192)"
