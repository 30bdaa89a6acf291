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


def test_plot_axis_of_a_flat_history_has_distinct_rounded_ticks_around_it():
    """The first frames: one value (603.548 ms) repeated; implot labelled its six ticks alike."""
    stats = FrameStats()
    assert stats.plot_axis() is None
    for _ in range(3):
        stats.add_frame(603.548)
    axis = stats.plot_axis()
    assert len(set(axis.labels)) == len(axis.labels) >= 3
    assert all(label.replace(",", "").isdigit() for label in axis.labels), axis.labels  # 20 ms steps
    assert axis.low < 603.548 < axis.high and axis.high - axis.low >= 60.0


def test_plot_axis_covers_the_history_and_its_percentiles():
    stats = FrameStats()
    for value in (16.6, 16.7, 16.6, 40.0):
        stats.add_frame(value)
    axis = stats.plot_axis()
    assert axis.low <= 16.6 and axis.high >= 40.0
    assert axis.values[0] == axis.low and axis.values[-1] == axis.high
    assert len(set(axis.labels)) == len(axis.labels)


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
