"""Viewer tier 1: frame statistics and screenshot naming (no GL)."""

from datetime import datetime

import numpy as np
import pytest

from tessera.errors import TesseraError
from tessera.viewer.screenshot import check_output_png, timestamped_path
from tessera.viewer.stats import FrameStats


def test_percentiles_and_fps_over_the_ring():
    stats = FrameStats(history=100)
    for value in range(1, 201):  # only the last 100 (101..200) are kept
        stats.add_frame(float(value))
    values = np.arange(101, 201, dtype=float)
    p = stats.percentiles()
    assert p["p50"] == pytest.approx(np.percentile(values, 50))
    assert p["p99"] == pytest.approx(np.percentile(values, 99))
    assert stats.fps() == pytest.approx(1000.0 / values.mean())
    assert stats.frames == 200 and stats.latest_ms() == 200.0


def test_empty_stats_say_nothing():
    stats = FrameStats()
    assert stats.percentiles() is None and stats.fps() is None and stats.pass_means() == {}


def test_pass_means_and_method():
    stats = FrameStats()
    stats.add_passes({"shadow": 2.0, "main": 10.0}, "cpu-finish")
    stats.add_passes({"shadow": 4.0, "main": 12.0}, "cpu-finish")
    assert stats.pass_means() == {"shadow": 3.0, "main": 11.0}
    assert stats.pass_method == "cpu-finish"


def test_timestamped_path_never_reuses_a_name(tmp_path):
    now = datetime(2026, 1, 15, 14, 30, 2, 123456)
    first = timestamped_path(tmp_path, now)
    assert first.name == "tessera-20260115-143002-123.png"
    first.write_bytes(b"x")
    second = timestamped_path(tmp_path, now)
    assert second.name == "tessera-20260115-143002-123-1.png"


def test_screenshot_path_checks(tmp_path):
    assert check_output_png(tmp_path / "a.png") == tmp_path / "a.png"
    with pytest.raises(TesseraError, match="must be a .png"):
        check_output_png(tmp_path / "a.jpg")
    with pytest.raises(TesseraError, match="does not exist"):
        check_output_png(tmp_path / "nope" / "a.png")
