"""Viewer GL tier: the HUD, the panel and the help card laid out from the window's size
(issue 13), checked in real windows on Xvfb at the sizes where they collided.

Per size, one scripted run (every technique on: the longest HUD) takes four screenshots — panel
and HUD, HUD alone (F1), neither (5: text off), the help card alone (F2) — and --log-frames
prints each frame's layout: the HUD's rectangle (from the glyphs the text pass drew), the
panel's and the card's (from imgui) and every control imgui drew past its window's edge.
The rectangles are then checked against the pixels: toggling the panel changes pixels only
inside the panel's (and the HUD's) rectangle, toggling the text only inside the HUD's, the card
only inside its own. With the rectangles shown true, the checks that matter can fail: the
panel's and the HUD's do not intersect, both lie inside the window, nothing is clipped, and
from 800x450 up the card shows every key without scrolling.

The Xvfb screen is larger than any window so its pointer (at the screen's centre) is outside
the window: no tooltip in the shots. The screenshots stay in pytest's tmp folder; each test
prints their paths.
"""

from __future__ import annotations

import json
import sys
import subprocess

import numpy as np
import pytest

from test_viewer_window import load, private_xvfb, screenshot_paths

SIZES = [(320, 180), (640, 360), (800, 450), (960, 540), (1280, 720)]
# The default LOD (parallax): its panel section has the "texels per step" slider that was clipped.
FAST = ["--shadow-map-size", "512", "--msaa", "0", "--paused", "--time", "3.0"]
# (keys pressed before the frame, screenshot taken after it); the help card is an auto-sized
# imgui window, which imgui keeps hidden for the frame it first appears in and whose scroll
# range follows its content a frame late: its shot is two frames after F2.
STEPS = [([], None), ([], "panel"), (["F1"], "hud"), (["5"], "bare"), (["F2"], None), ([], None), ([], "help")]


@pytest.fixture(scope="module")
def big_screen():
    with private_xvfb("3000x1700x24") as env:
        yield env


def script_text() -> str:
    lines = []
    for frame, (keys, name) in enumerate(STEPS, start=1):
        lines += [f"{frame} {key}" for key in keys]
        if name:
            lines.append(f"{frame} F12")
    return "\n".join(lines) + "\n"


@pytest.fixture(scope="module", params=SIZES, ids=lambda size: f"{size[0]}x{size[1]}")
def run(request, big_screen, tmp_path_factory):
    width, height = request.param
    folder = tmp_path_factory.mktemp(f"layout-{width}x{height}")
    script = folder / "steps.txt"
    script.write_text(script_text())
    result = subprocess.run([sys.executable, "-m", "tessera", "view", "--size", f"{width}x{height}", *FAST,
                             "--frames", str(len(STEPS)), "--script", str(script), "--screenshot-dir", str(folder),
                             "--log-frames"], env=big_screen, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]
    names = [name for _, name in STEPS if name]
    paths = screenshot_paths(result.stdout)
    assert len(paths) == len(names), result.stdout
    frames = [frame for frame, (_, name) in enumerate(STEPS, start=1) if name]
    layouts = {entry["frame"]: entry for entry in map(json.loads, (line.split(" ", 2)[2] for line in
               result.stderr.splitlines() if line.startswith("tessera: layout ")))}
    shots = {name: load(path) for name, path in zip(names, paths)}
    return {"size": (width, height), "shots": shots, "paths": dict(zip(names, paths)),
            "layout": {name: layouts[frame] for name, frame in zip(names, frames)}}


def rect_mask(shape, *rects) -> np.ndarray:
    """True inside any of the rectangles [x, y, w, h] (pixels, y down), rounded outwards."""
    mask = np.zeros(shape[:2], dtype=bool)
    for rect in rects:
        if rect is None:
            continue
        x, y, w, h = rect
        mask[max(0, int(np.floor(y))):int(np.ceil(y + h)), max(0, int(np.floor(x))):int(np.ceil(x + w))] = True
    return mask


def changed(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.abs(a - b).max(axis=2) > 0


def intersects(a, b) -> bool:
    return a[0] < b[0] + b[2] and b[0] < a[0] + a[2] and a[1] < b[1] + b[3] and b[1] < a[1] + a[3]


def inside(rect, size, slack=0.5) -> bool:
    x, y, w, h = rect
    return x >= -slack and y >= -slack and x + w <= size[0] + slack and y + h <= size[1] + slack


def test_the_hud_rectangle_is_where_its_text_is_and_inside_the_window(run):
    print("screenshots:", *run["paths"].values())
    shots, hud = run["shots"], run["layout"]["hud"]["hud"]
    text = changed(shots["hud"], shots["bare"])
    assert text.any(), "turning the text off changed nothing: no HUD was drawn"
    assert not (text & ~rect_mask(text.shape, hud)).any(), f"HUD pixels outside its rectangle {hud}"
    assert inside(hud, run["size"]), f"the HUD {hud} runs out of the {run['size']} window"
    assert inside(run["layout"]["panel"]["hud"], run["size"])


def test_the_panel_rectangle_is_where_the_panel_is(run):
    shots, layout = run["shots"], run["layout"]
    panel = layout["panel"]["panel"]
    difference = changed(shots["panel"], shots["hud"])
    # The HUD wraps differently beside the panel and its FPS figures move on: both HUDs may differ.
    allowed = rect_mask(difference.shape, panel, layout["panel"]["hud"], layout["hud"]["hud"])
    assert not (difference & ~allowed).any(), f"pixels changed outside the panel's rectangle {panel}"
    inner = rect_mask(difference.shape, panel) & ~rect_mask(difference.shape, layout["panel"]["hud"])
    assert difference[inner].mean() > 0.5, "the panel's rectangle is mostly not the panel"


def test_the_panel_does_not_cover_the_hud_and_fits_the_window(run):
    layout = run["layout"]["panel"]
    assert layout["hud"] is not None and layout["panel"] is not None
    assert not intersects(layout["hud"], layout["panel"]), (layout["hud"], layout["panel"])
    assert inside(layout["panel"], run["size"]), layout["panel"]


def test_no_label_is_clipped(run):
    """imgui's own rectangle of every control, label and text ends inside its window."""
    for name in ("panel", "hud", "help"):
        assert run["layout"][name]["clipped"] == [], (name, run["layout"][name]["clipped"])


def test_the_help_card_lies_inside_the_window_and_shows_every_key(run):
    shots, layout = run["shots"], run["layout"]["help"]
    card = layout["help"]
    assert card is not None and inside(card, run["size"]), card
    difference = changed(shots["help"], shots["bare"])
    assert difference.any() and not (difference & ~rect_mask(difference.shape, card)).any()
    width, height = run["size"]
    if width >= 800 and height >= 450:
        assert layout["help_scroll"] == 0, f"{layout['help_pairs']} column pair(s) still scroll {layout['help_scroll']} px"
