"""Viewer tier 1: where the HUD, the panel and the help card go (viewer/layout.py) and how the
HUD fits its width (passes/text.py), without GL or imgui. tests/gl/test_viewer_layout.py checks
the same in real windows, from screenshots."""

import string

import pytest

from tessera.passes.text import FontMetrics, Glyph, HudLine, LayoutCache, fit_hud, layout, text_scale, text_width, wrap
from tessera.viewer.layout import MARGIN, Rect, help_columns, panel_width_for, place_banner, place_panel, plan_overlays

SIZES = [(320, 180), (640, 360), (800, 450), (960, 540), (1280, 720), (1920, 1080)]


def font(advance: float = 14.0, line_height: float = 30.0) -> FontMetrics:
    """Every printable ASCII glyph `advance` wide (about the baked font's mean)."""
    glyphs = {c: Glyph(0, 0, 8, 16, 1.0, 16.0, advance) for c in string.printable if c not in "\t\n\r\x0b\x0c"}
    return FontMetrics(glyphs, line_height, 24.0, (256, 128))


# What the viewer's HUD says with every technique on, plus the free-fly line and one more line
# (issue 16 adds the render scale): the longest HUD there is.
HUD = [HudLine("tessera on llvmpipe (LLVM 15.0.6, 256 bits)", "llvmpipe (LLVM 15.0.6, 256 bits)"),
       HudLine("0.4 FPS  2459.35 ms/frame (wall clock)", "0.4 FPS 2459.4 ms (wall clock)"),
       HudLine("displacement+lighting+shadows+normalmap+specular+pointlights+spotlights+ao", "D+L+S+N+Sp+Pt+Sl+AO"),
       HudLine("view lit  lod parallax:1  normals gs  MSAA 4x (asked 8x)", "lit parallax:1 gs MSAA 4x (asked 8x)"),
       HudLine("free-fly at (-12.30, 4.50, -6.70), 35.50 units/s"),
       HudLine("render scale 0.75 (dynamic, 16.7 ms target)")]


def hud_rect(lines: list[str], metrics: FontMetrics, scale: float) -> Rect:
    width = max(text_width(line, metrics, scale) for line in lines)
    return Rect(MARGIN, MARGIN, width + 1, len(lines) * metrics.line_height * scale + 1)


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("panel_wanted", [None, 370.0, 520.0])
def test_the_panel_never_covers_the_hud_and_both_stay_inside_the_window(size, panel_wanted):
    metrics, scale = font(), text_scale(size[1])
    plan = plan_overlays(size, panel_wanted, scale)
    lines = fit_hud(HUD, metrics, scale, plan.hud_max_width, size[1] * 0.35)
    hud = hud_rect(lines, metrics, scale)
    assert hud.inside(*size), (size, lines)
    assert all(text_width(line, metrics, scale) <= plan.hud_max_width for line in lines)
    if panel_wanted is None:
        assert plan.panel_width == 0
        return
    panel = place_panel(plan, hud)
    assert panel.inside(*size) and panel.w >= min(120, size[0] - 2 * MARGIN)
    assert not panel.intersects(hud), (size, panel, hud)
    assert panel.h >= 60, "the panel keeps a few rows to scroll through"


def test_wide_windows_put_the_panel_beside_the_hud_small_ones_below_it():
    assert plan_overlays((1280, 720), 370.0, 1.0).beside
    assert plan_overlays((640, 360), 370.0, 0.5).beside
    small = plan_overlays((320, 180), 370.0, 0.4)
    assert not small.beside and small.hud_max_width == 320 - 2 * MARGIN
    below = place_panel(small, Rect(8, 8, 300, 60))
    assert below.y == 8 + 60 + MARGIN and below.right == 320 - MARGIN


def test_the_panel_takes_at_most_its_share_of_a_small_window():
    assert panel_width_for(1280, 370) == 370
    assert panel_width_for(320, 370) == pytest.approx(320 * 0.6)
    assert panel_width_for(100, 370) == 100 - 2 * MARGIN


def test_a_hud_filling_the_window_still_leaves_the_panel_some_rows():
    plan = plan_overlays((320, 180), 370.0, 0.4)
    panel = place_panel(plan, Rect(8, 8, 300, 170))
    assert panel.inside(320, 180) and panel.h >= 60


def test_the_error_banner_sits_below_the_hud():
    banner = place_banner((640, 360), Rect(8, 8, 400, 90))
    assert banner.y == 8 + 90 + MARGIN and banner.bottom == 360 - MARGIN and banner.w == 640 - 2 * MARGIN


@pytest.mark.parametrize("width", [304.0, 120.0, 60.0])
def test_wrap_keeps_every_character_and_every_line_fits(width):
    metrics = font()
    text = HUD[2].text + " and a-very-long-word-without-spaces-at-all"
    lines = wrap(text, metrics, 0.5, width)
    assert all(text_width(line, metrics, 0.5) <= width for line in lines), lines
    assert "".join(lines).replace(" ", "") == text.replace(" ", "")
    assert len(lines) >= 2


def test_wrap_breaks_between_techniques():
    lines = wrap(HUD[2].text, font(), 1.0, 600)
    assert all(line.endswith("+") for line in lines[:-1]), lines


def test_the_hud_abbreviates_when_wrapping_would_make_it_too_tall():
    metrics = font()
    roomy = fit_hud(HUD, metrics, 1.0, 1264, 720 * 0.35)
    assert HUD[2].text in "".join(roomy), "room enough: the techniques by name"
    small = fit_hud(HUD, metrics, 0.4, 304, 180 * 0.35)
    assert "D+L+S+N+Sp+Pt+Sl+AO" in small and "lit parallax:1 gs MSAA 4x (asked 8x)" in small
    assert len(small) * 30 * 0.4 <= 180 * 0.5, small


def test_help_columns_split_the_keys_until_they_fit():
    texts = [200.0 + 10 * (i % 7) for i in range(44)]  # 44 rows as the key map has, 200-260 px wide
    one_line = lambda index, width: 1.0 if texts[index] <= width else 2.0
    pairs, text_width_ = help_columns(texts, 40.0, (1900, 1000), 13.0, 4.0, 2.0, one_line)
    assert pairs == 1 and text_width_ == max(texts)
    pairs, text_width_ = help_columns(texts, 40.0, (768, 400), 13.0, 4.0, 2.0, one_line)
    assert pairs == 2 and 2 * (text_width_ + 40 + 16) <= 768
    assert 22 * 17 <= 400
    pairs, _ = help_columns(texts, 40.0, (288, 140), 13.0, 4.0, 2.0, one_line)
    assert pairs == 1, "nothing fits: the fewest rows that scroll, one pair in a narrow window"


def test_the_cached_hud_layout_is_the_uncached_one_frame_after_frame():
    """The viewer's HUD is laid out through a LayoutCache (most lines repeat from frame to frame):
    each frame's glyph quads must be exactly what laying the HUD out afresh gives -- a line that
    moved (the FPS line wrapping onto two, pushing the rest down), a new width, a new scale."""
    metrics = font()
    cache = LayoutCache(metrics)
    frames = [(HUD, 1.0, 800.0), (HUD[:1] + [HudLine("12.5 FPS  80.00 ms/frame (wall clock) " * 3)] + HUD[2:], 1.0, 800.0),
              (HUD, 1.0, 800.0), (HUD, 1.0, 400.0), (HUD, 0.5, 400.0), (HUD, 1.0, 800.0)]
    for entries, scale, width in frames:
        fresh = layout(fit_hud(entries, metrics, scale, width, 720.0), metrics, scale=scale)
        lines = fit_hud(entries, metrics, scale, width, 720.0, cache.wrap)
        cached = layout(lines, metrics, scale=scale, line_quads=cache.line_layout)
        assert cached.shape == fresh.shape and (cached == fresh).all()
