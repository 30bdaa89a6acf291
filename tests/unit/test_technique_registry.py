"""The technique contract and registry without GL (issue 14): the built-ins in the thesis'
order, what a newly registered technique gets for free (a key, its flags, its panel settings,
benchmark configurations, a report label), declarations refused with one line, and the rule
that the renderer, the lit-pass builder, the panel, the key map, bench and report name no
technique."""

import argparse
import re
from pathlib import Path

import pytest

from tessera.bench.matrix import future_configs, parse_configs
from tessera.errors import TesseraError
from tessera.passes import registry
from tessera.passes.technique import ADDED, NEVER, THESIS, Setting, Technique, View
from tessera.renderer import RenderSettings, parse_techniques

SRC = Path(__file__).resolve().parents[2] / "src" / "tessera"
BUILTINS = ("displacement", "lighting", "shadows", "normalmap", "text", "specular", "pointlights", "spotlights", "ao",
            "pbr")


class Haze(Technique):
    name = "haze"
    summary = "a test technique"
    short = "Hz"
    settings = (Setting("haze_amount", 0.5, "how much haze", flag="--haze-amount", low=0.0, high=2.0),
                Setting("haze_color", (0.5, 0.6, 0.7), "its colour", flag="--haze-color", kind="color"))
    views = (View("haze", "the haze factor", key="H"),)


@pytest.fixture
def haze():
    with registry.preserved():
        registry.register(Haze)
        yield Haze


def test_builtins_are_registered_in_the_thesis_order():
    assert registry.names() == BUILTINS
    assert registry.thesis_techniques() == ("displacement", "lighting", "shadows", "normalmap")
    assert registry.overlays() == ("text",)
    assert registry.added_techniques() == ("specular", "pointlights", "spotlights", "ao", "pbr")
    shorts = [registry.short_name(n) for n in BUILTINS]
    assert len(set(shorts)) == len(shorts) and all(shorts)
    for technique in registry.techniques():
        assert technique.summary and technique.bench in (THESIS, ADDED, NEVER), technique.name


def test_core_and_technique_views_with_their_owners():
    owners = {view.name: owner for view, owner in registry.views()}
    assert owners == {"lit": None, "wireframe": None, "wireframe-only": None, "normals": None, "tbn": None,
                      "tesslevel": "displacement", "shadowmap": "shadows", "ao": "ao"}


@pytest.mark.parametrize("path", ["renderer.py", "passes/lighting.py", "viewer/panel.py", "viewer/keys.py",
                                  *[str(p.relative_to(SRC)) for p in sorted((SRC / "bench").glob("*.py"))],
                                  *[str(p.relative_to(SRC)) for p in sorted((SRC / "report").glob("*.py"))]])
def test_the_frame_code_names_no_technique(path):
    """Issue 14's rule: these iterate over the registry. A quoted technique name (or one of the
    future-work ones anywhere, comments included) here means a technique leaked into them."""
    text = (SRC / path).read_text()
    own = {"passes/lighting.py": {"lighting"}}.get(path, set())
    quoted = [name for name in BUILTINS if name not in own and re.search(rf"[\"']{name}[\"']", text)]
    assert not quoted, f"{path} names {quoted}"
    if path in ("renderer.py", "passes/lighting.py") or path.startswith(("bench/", "report/")):
        assert not re.search(r"spotlights|pointlights|specular", text), path


def test_a_registered_technique_gets_a_key_flags_configs_and_a_label(haze):
    from tessera.commands.args import add_render_arguments, settings_from_args
    from tessera.viewer import keys

    assert registry.names()[-1] == "haze" and parse_techniques("all") >= {"haze"}
    assert keys.find("F6").action == "toggle-technique:haze"  # the number keys are the built-ins'
    assert keys.find("H").action == "view:haze"
    assert "haze" in RenderSettings().techniques
    assert [c.name for c in parse_configs("lighting+haze")] == ["lighting+haze"]
    assert future_configs()[-2].name == "displacement+lighting+shadows+normalmap+haze"
    assert registry.short_name("haze") == "Hz" and registry.short_name("unknown") == "unknown"
    parser = argparse.ArgumentParser()
    add_render_arguments(parser)
    assert "--haze-amount" in parser.format_help() and "default 0.5" in parser.format_help()
    args = parser.parse_args(["--haze-amount", "1.5", "--haze-color", "1,0,0.5"])
    settings = settings_from_args(args)
    assert settings.value("haze_amount") == 1.5 and settings.value("haze_color") == (1.0, 0.0, 0.5)
    assert settings_from_args(parser.parse_args([])).value("haze_amount") == 0.5  # the declared default
    with pytest.raises(TesseraError, match="--haze-amount: 3 is outside 0..2"):
        settings_from_args(parser.parse_args(["--haze-amount", "3"]))
    with pytest.raises(SystemExit):
        parser.parse_args(["--haze-color", "red"])


def test_settings_route_a_techniques_values_to_options(haze):
    settings = RenderSettings().with_changes(haze_amount=0.25, ao_radius=0.75)
    assert settings.ao_radius == 0.75 and settings.options == (("haze_amount", 0.25),)
    assert settings.with_changes(haze_amount=0.25) == settings and hash(settings) == hash(settings.with_changes())
    assert settings.with_changes(haze_amount=1.0).value("haze_amount") == 1.0
    with pytest.raises(TesseraError, match="--haze-amount"):
        settings.with_changes(haze_amount=-1.0)


def test_the_registry_is_restored_after_a_block():
    with registry.preserved():
        registry.register(Haze)
        assert "haze" in registry.names()
    assert "haze" not in registry.names()


@pytest.mark.parametrize("change, message", [
    ({"name": "Fog"}, "must be lower case"),
    ({"name": "all"}, "reserved"),
    ({"name": "shadows"}, "is taken (a built-in technique)"),
    ({"requires": ("nothing",)}, "requires 'nothing', which is not a registered technique"),
    ({"bench": "sometimes"}, "bench must be one of"),
])
def test_bad_declarations_are_one_line_errors(change, message):
    bad = type("Bad", (Haze,), change)
    with registry.preserved(), pytest.raises(TesseraError, match=re.escape(message)):
        registry.register(bad)


def test_a_configuration_needs_what_its_techniques_require():
    needy = type("Needy", (Haze,), {"name": "needy", "requires": ("lighting",)})
    with registry.preserved():
        registry.register(needy)
        assert parse_configs("lighting+needy")[0].name == "lighting+needy"
        with pytest.raises(TesseraError, match="'needy' in 'needy' needs lighting"):
            parse_configs("needy")


def test_gl_limits_are_reported_with_what_the_renderer_has():
    wants = type("Wants", (Haze,), {"gl_limits": {"GL_MAX_DRAW_BUFFERS": 16}})
    assert wants.supported({"GL_MAX_DRAW_BUFFERS": 8}) == "needs GL_MAX_DRAW_BUFFERS >= 16, this renderer has 8"
    assert wants.supported({"GL_MAX_DRAW_BUFFERS": 16}) is None
