"""Statistics of a benchmark run, checked on data whose answers are known by hand."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tessera.bench import stats

times = st.lists(st.floats(min_value=0.01, max_value=1000.0, allow_nan=False), min_size=1, max_size=400)


def test_percentiles_of_one_to_hundred_one_interpolate_linearly():
    values = list(range(1, 102))  # 1..101: rank (n-1)*q/100 lands exactly on q+1
    assert stats.percentile(values, 50) == 51
    assert stats.percentile(values, 95) == 96
    assert stats.percentile(values, 99) == 100


def test_percentile_between_ranks_is_interpolated():
    # n = 4: p50 rank 1.5 -> halfway between 20 and 30; p95 rank 2.85 -> 30 + 0.85 * 10
    assert stats.percentile([40, 10, 30, 20], 50) == pytest.approx(25.0)
    assert stats.percentile([40, 10, 30, 20], 95) == pytest.approx(38.5)
    assert stats.percentile([7.0], 99) == 7.0


@given(times, st.floats(min_value=0, max_value=100))
def test_percentile_is_numpy_linear_method(values, q):
    assert stats.percentile(values, q) == pytest.approx(float(np.percentile(values, q, method="linear")), rel=1e-9)


def test_summary_of_known_frames():
    summary = stats.frame_time_summary([10.0, 20.0, 30.0, 40.0])
    assert summary["mean"] == 25.0
    assert summary["std"] == pytest.approx(math.sqrt(500.0 / 3.0))  # sample std, n - 1
    assert (summary["min"], summary["max"]) == (10.0, 40.0)
    assert summary["p50"] == 25.0
    assert stats.frame_time_summary([5.0])["std"] == 0.0


def test_one_percent_low_of_hundred_frames_is_the_slowest_frame():
    frames = [10.0] * 99 + [50.0]
    assert stats.low_fps(frames) == pytest.approx(20.0)  # 1000 / 50 ms


def test_one_percent_low_averages_the_slowest_share():
    frames = [10.0] * 198 + [40.0, 60.0]  # 200 frames: the slowest 2 take 100 ms together
    assert stats.low_fps(frames) == pytest.approx(20.0)
    frames = [10.0] * 200 + [40.0, 60.0, 20.0]  # 203 frames -> ceil(2.03) = 3 slowest: 120 ms
    assert stats.low_fps(frames) == pytest.approx(25.0)


def test_one_percent_low_of_few_frames_uses_at_least_one():
    assert stats.low_fps([8.0, 12.0, 16.0]) == pytest.approx(62.5)


@settings(max_examples=200)
@given(times)
def test_one_percent_low_never_exceeds_mean_fps_or_the_p99_rate(values):
    low = stats.low_fps(values)
    assert low <= 1000.0 / stats.mean(values) * (1 + 1e-9)
    assert low <= 1000.0 / stats.percentile(values, 99) * (1 + 1e-9)


def test_fps_is_frames_over_time():
    assert stats.fps(300, 10.0) == 30.0
    with pytest.raises(AssertionError):
        stats.fps(1, 0.0)


def test_mean_by_name_counts_missing_passes_as_zero():
    rows = [{"shadow": 2.0, "main": 4.0}, {"main": 6.0}]
    assert stats.mean_by_name(rows, ("shadow", "main", "overlay")) == {"shadow": 1.0, "main": 5.0, "overlay": 0.0}


def test_summarize_run_is_consistent():
    frame_ms = [10.0, 10.0, 20.0, 40.0]
    summary = stats.summarize_run(frame_ms, 0.08, [{"main": 8.0}] * 4, [{"main": 100, "shadow": 50}] * 4,
                                  [1.0, 1.0, 2.0, 4.0], ("shadow", "main", "overlay"))
    assert summary["frames"] == 4
    assert summary["fps"] == pytest.approx(50.0)
    assert summary["fps"] == pytest.approx(1000.0 / summary["frame_ms"]["mean"])
    assert summary["low1_fps"] == pytest.approx(25.0)
    assert summary["passes_ms"] == {"shadow": 0.0, "main": 8.0, "overlay": 0.0}
    assert summary["primitives"] == 100
    assert summary["primitives_by_pass"] == {"main": 100, "shadow": 50}
    assert summary["host_ms"] == 2.0
    assert summary["host_share"] == pytest.approx(0.1)


def test_relative_cost_against_base():
    results = [{"config": "lighting", "frame_ms": {"mean": 15.0}}, {"config": "base", "frame_ms": {"mean": 10.0}}]
    stats.add_relative_costs(results, "base")
    assert [r["relative_cost"] for r in results] == [1.5, 1.0]
    lone = [{"config": "lighting", "frame_ms": {"mean": 15.0}}]
    stats.add_relative_costs(lone, "base")
    assert lone[0]["relative_cost"] is None
