"""--relief-shadows reaches the settings and the lit pass' defines only where the lit pass
marches (no GL: tests/gl/test_relief_shadows.py renders it)."""

import argparse
from types import SimpleNamespace

from tessera.commands.args import add_render_arguments, settings_from_args
from tessera.passes.displacement import parse_lod
from tessera.passes.shadow import relief_defines


def test_the_flag_turns_relief_shadows_on_and_they_are_off_by_default():
    parser = argparse.ArgumentParser()
    add_render_arguments(parser)
    assert settings_from_args(parser.parse_args([])).relief_shadows is False
    assert settings_from_args(parser.parse_args(["--relief-shadows"])).relief_shadows is True


def test_relief_shadows_compile_in_only_under_the_marching_lods():
    def frame(lod, on):
        return SimpleNamespace(lod=parse_lod(lod), settings=SimpleNamespace(relief_shadows=on))

    assert relief_defines(frame("parallax", True)) == {"RELIEF_SHADOWS": True}
    assert relief_defines(frame("contour", True)) == {"RELIEF_SHADOWS": True}
    assert relief_defines(frame("screen:2", True)) == {}  # tessellated casters are the displaced surface itself
    assert relief_defines(frame("parallax", False)) == {}
