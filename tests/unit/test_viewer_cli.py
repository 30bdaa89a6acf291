"""Viewer tier 1: the command line without a display (no GL, no Xvfb)."""

import os
import subprocess
import sys

from tessera.viewer import keys


def run_tessera(*argv, env_remove=("DISPLAY", "WAYLAND_DISPLAY")):
    env = {k: v for k, v in os.environ.items() if k not in env_remove}
    return subprocess.run([sys.executable, "-m", "tessera", *argv], env=env, capture_output=True, text=True, timeout=60)


def test_view_without_a_display_exits_2_with_one_line_pointing_to_render():
    result = run_tessera("view", "--frames", "3")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "no display" in lines[0] and "tessera render" in lines[0]
    assert result.stdout == ""


def test_view_help_lists_the_key_map():
    result = run_tessera("view", "--help")
    assert result.returncode == 0
    for binding in keys.BINDINGS:
        assert binding.help in " ".join(result.stdout.split()), binding.key
    assert "--script" in result.stdout and "--screenshot" in result.stdout


def test_bad_frames_value_is_refused_by_argparse():
    result = run_tessera("view", "--frames", "0")
    assert result.returncode == 2
    assert "--frames" in result.stderr
