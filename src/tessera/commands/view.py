"""`tessera view`: the renderer live in a window (keys, panel, hot reload, automation)."""

from __future__ import annotations

import argparse

from tessera.viewer import keys

HELP = "open the scene in a window: live toggles, free camera, panel, hot reload"

DESCRIPTION = f"""\
Open the scene in a window with the same renderer and flags as `tessera render`, live.
Without a display it stops with one line pointing to `tessera render`.

keys:
{keys.help_text()}

automation:
  --frames N --screenshot FILE.png draws N frames (fixed 1/60 s steps), saves the window's image
  and exits 0. --script FILE replays key presses at given frames, one `frame key [tap|down|up]`
  per line (`#` comments; key names as above, or action names such as toggle-pause); see
  docs/viewer.md.
"""


def add_arguments(parser) -> None:
    from tessera.commands.args import add_render_arguments, add_target_fps_argument, finite_seconds

    add_render_arguments(parser, positional_file=True)
    group = parser.add_argument_group("viewer")
    group.add_argument("--time", type=finite_seconds, default=0.0, metavar="T",
                       help="start this many seconds along the camera orbit (default 0; R returns here)")
    group.add_argument("--frames", type=_positive_int, metavar="N",
                       help="draw N frames with a fixed time step, then exit (for tests and captures)")
    group.add_argument("--screenshot", metavar="FILE.png", help="save the last frame's window image here on exit")
    group.add_argument("--script", metavar="FILE", help="replay key presses at given frames (`frame key [tap|down|up]`)")
    group.add_argument("--screenshot-dir", metavar="DIR", default=".", help="where F12 puts timestamped PNGs (default: .)")
    group.add_argument("--paused", action="store_true", help="start with the orbit paused (Space toggles)")
    group.add_argument("--no-vsync", action="store_true", help="start with vsync off (F7 toggles)")
    group.add_argument("--no-panel", action="store_true", help="start with the panel hidden (F1 toggles)")
    add_target_fps_argument(group)
    group.add_argument("--log-frames", action="store_true", help="print one line per frame to stderr (for scripted runs)")


def run(args) -> int:
    from tessera.viewer.app import run_viewer

    return run_viewer(args)


def _positive_int(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number from 1, not {text!r}")
    return int(text)
