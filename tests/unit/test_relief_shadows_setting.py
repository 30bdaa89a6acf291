"""--relief-shadows reaches the settings and the lit pass' defines only where the lit pass
marches, and its rule's threshold reaches the shader (no GL: tests/gl/test_relief_shadows.py
renders it)."""

import argparse
from dataclasses import replace
from types import SimpleNamespace

import pytest

from tessera.commands.args import add_render_arguments, settings_from_args
from tessera.errors import TesseraError
from tessera.passes.displacement import parse_lod
from tessera.passes.shadow import RELIEF_MIN_SHADOW_PIXELS, relief_defines, relief_hud_line, relief_uniforms
from tessera.renderer import RenderSettings


def parsed(argv):
    parser = argparse.ArgumentParser()
    add_render_arguments(parser)
    return settings_from_args(parser.parse_args(argv))


def test_the_flag_picks_auto_on_or_off_and_off_is_the_default():
    assert parsed([]).relief_shadows == "off"
    assert parsed(["--relief-shadows", "auto"]).relief_shadows == "auto"
    assert parsed(["--relief-shadows", "on"]).relief_shadows == "on"
    assert parsed(["--relief-shadows", "off"]).relief_shadows == "off"


def test_a_value_the_flag_does_not_know_is_refused(capsys):
    with pytest.raises(SystemExit) as exit_info:
        parsed(["--relief-shadows", "always"])
    assert exit_info.value.code == 2
    assert "--relief-shadows" in capsys.readouterr().err
    with pytest.raises(TesseraError, match="--relief-shadows"):
        RenderSettings.from_values(relief_shadows=True)


def test_relief_shadows_compile_in_only_under_the_marching_lods():
    def frame(lod, mode):
        return SimpleNamespace(lod=parse_lod(lod), settings=SimpleNamespace(relief_shadows=mode))

    assert relief_defines(frame("parallax", "auto")) == {"RELIEF_SHADOWS": True, "RELIEF_AUTO": True}
    assert relief_defines(frame("contour", "on")) == {"RELIEF_SHADOWS": True}
    assert relief_defines(frame("screen:2", "auto")) == {}  # tessellated casters are the displaced surface itself
    assert relief_defines(frame("parallax", "off")) == {}


def test_auto_skips_shadows_under_its_pixel_threshold_and_on_has_no_rule():
    def frame(mode):
        return SimpleNamespace(settings=SimpleNamespace(relief_shadows=mode))

    assert relief_uniforms(frame("auto")) == {"u_relief_min_pixels": RELIEF_MIN_SHADOW_PIXELS}
    assert 0.0 < RELIEF_MIN_SHADOW_PIXELS <= 1.0  # a shadow shorter than a pixel at most
    assert relief_uniforms(frame("on")) == {}  # the rule is not compiled in: every ray runs


def test_the_hud_names_the_mode_where_relief_shadows_can_be_drawn():
    auto = RenderSettings(relief_shadows="auto")  # every technique on (the default)
    assert relief_hud_line(auto, parse_lod("parallax")) == "relief shadows auto (where they can show)"
    assert relief_hud_line(RenderSettings(), parse_lod("contour:32")) == "relief shadows off"
    assert relief_hud_line(auto, parse_lod("screen:2")) is None  # tessellated: the map holds the relief
    assert relief_hud_line(replace(auto, techniques=frozenset({"displacement", "lighting"})), parse_lod("parallax")) is None


def test_the_tesslevel_legend_says_when_it_counts_the_relief_ray():
    """The view adds the relief ray's lookups to the march's where the ray is compiled in, and
    its HUD line says so; without the ray (or without shadows) it names the march alone."""
    from tessera.passes.displacement import tesslevel_legend

    def frame(lod, mode, shadows=True):
        return SimpleNamespace(lod=parse_lod(lod), settings=SimpleNamespace(relief_shadows=mode),
                               technique=lambda name: shadows and name == "shadows")

    assert tesslevel_legend(frame("parallax", "on")).endswith("(triangles per patch, march and relief-shadow lookups per pixel)")
    assert tesslevel_legend(frame("contour", "auto")).endswith("march and relief-shadow lookups per pixel)")
    for no_ray in (frame("parallax", "off"), frame("screen:2", "on"), frame("parallax", "on", shadows=False), None):
        assert tesslevel_legend(no_ray).endswith("(triangles per patch, march lookups per pixel)")
