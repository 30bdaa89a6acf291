"""The font atlas: every printable ASCII glyph, exact rects, deterministic, metrics validated."""

from __future__ import annotations

import json

import numpy as np
import pytest

from tessera.assets.bake.font import FIRST_CHAR, LAST_CHAR, PADDING, build_font_atlas, load_font_metrics, write_font
from tessera.errors import TesseraError


@pytest.fixture(scope="module")
def atlas():
    return build_font_atlas()


def test_every_printable_ascii_glyph_is_there(atlas):
    assert sorted(atlas.glyphs) == list(range(FIRST_CHAR, LAST_CHAR + 1))
    assert all(g.advance > 0 for g in atlas.glyphs.values())
    assert atlas.glyphs[32].w == 0 and atlas.glyphs[32].advance > 0  # the space: no ink, an advance


def test_rects_hold_all_the_ink_and_never_overlap(atlas):
    covered = np.zeros(atlas.pixels.shape, bool)
    for code, g in atlas.glyphs.items():
        if code == 32:
            continue
        inside = atlas.pixels[g.y:g.y + g.h, g.x:g.x + g.w]
        assert inside.shape == (g.h, g.w) and inside.max() > 0, chr(code)
        padded = covered[max(0, g.y - PADDING + 1):g.y + g.h + PADDING - 1, max(0, g.x - PADDING + 1):g.x + g.w + PADDING - 1]
        assert not padded.any(), f"{chr(code)!r} touches a neighbour"
        covered[g.y:g.y + g.h, g.x:g.x + g.w] = True
    assert atlas.pixels[~covered].max() == 0  # no stray ink outside the rects


def test_bearings_put_glyphs_on_the_baseline(atlas):
    g, x, p = atlas.glyphs[ord("g")], atlas.glyphs[ord("x")], atlas.glyphs[ord("P")]
    assert g.h - g.bearing_y > 0  # a descender goes below the baseline
    assert x.h - x.bearing_y in (0, 1)  # x sits on it (antialiasing may add a row)
    assert p.bearing_y > x.bearing_y  # capitals are taller than x-height
    assert atlas.line_height == atlas.ascent + atlas.descent and atlas.ascent >= p.bearing_y


def test_atlas_is_deterministic_and_power_of_two(atlas):
    again = build_font_atlas()
    assert again.png_bytes() == atlas.png_bytes() and again.glyphs == atlas.glyphs
    height, width = atlas.pixels.shape
    assert width & (width - 1) == 0 and height & (height - 1) == 0


def test_metrics_round_trip_and_validation(atlas, tmp_path):
    png, metrics_path = write_font(tmp_path, atlas)
    metrics = load_font_metrics(metrics_path)
    assert metrics["atlas"] == png.name and len(metrics["glyphs"]) == 95
    assert metrics["glyphs"]["65"]["char"] == "A" and metrics["atlas_size"] == [atlas.pixels.shape[1], atlas.pixels.shape[0]]

    broken = dict(metrics, glyphs={k: v for k, v in metrics["glyphs"].items() if k != "65"})
    metrics_path.write_text(json.dumps(broken))
    with pytest.raises(TesseraError, match="missing or bad entry"):
        load_font_metrics(metrics_path)
    outside = json.loads(json.dumps(metrics))
    outside["glyphs"]["66"]["x"] = 10_000
    metrics_path.write_text(json.dumps(outside))
    with pytest.raises(TesseraError, match="glyph 66 .* outside"):
        load_font_metrics(metrics_path)
    metrics_path.write_text("{")
    with pytest.raises(TesseraError, match="not valid JSON"):
        load_font_metrics(metrics_path)
