"""Axis ticks (tessera.ticks): distinct, rounded, plain numbers, covering the data — for the
degenerate ranges the viewer's plot meets first (one frame, a flat history) too."""

import math
import re

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tessera.ticks import linear_ticks, log_ticks, nice_step

PLAIN = re.compile(r"-?\d{1,3}(,\d{3})*(\.\d+)?")


def is_nice(step: float) -> bool:
    # rel_tol as for "evenly spaced": a step read back as the difference of two ticks near 6e5
    # carries ~1e-10 of rounding (0.04999999993 for 0.05), which is not a different step.
    mantissa = step / 10.0 ** math.floor(math.log10(step) + 1e-6)
    return any(math.isclose(mantissa, m, rel_tol=1e-6) for m in (1.0, 2.0, 5.0))


def test_one_value_repeated_gets_distinct_rounded_ticks_around_it():
    """The viewer's first frames: every sample 603.548 ms. implot labelled six ticks "603.548"."""
    ticks = linear_ticks(603.548, 603.548)
    assert len(set(ticks.labels)) == len(ticks.labels) >= 3
    assert ticks.labels == ("560", "580", "600", "620", "640")
    assert ticks.low < 603.548 < ticks.high


def test_a_tiny_spread_is_widened_to_the_minimum_span():
    ticks = linear_ticks(16.66, 16.67, min_span=1.7)
    assert ticks.labels == ("15.5", "16.0", "16.5", "17.0", "17.5", "18.0")


@pytest.mark.parametrize("low, high, expected", [
    (0.0, 0.0, ("-0.5", "0.0", "0.5")),
    (0.0, 100.0, ("0", "50", "100")),
    (12.0, 31.0, ("10", "15", "20", "25", "30", "35")),
    (0.013, 0.017, ("0.013", "0.014", "0.015", "0.016", "0.017")),
    (-3.0, 3.0, ("-4", "-2", "0", "2", "4")),
    (1800.0, 2400.0, ("1,800", "2,000", "2,200", "2,400")),
])
def test_linear_ticks(low, high, expected):
    assert linear_ticks(low, high).labels == expected


@given(st.floats(-1e6, 1e6), st.floats(0, 1e5), st.integers(2, 8))
def test_linear_ticks_are_distinct_nice_and_cover_the_data(low, spread, intervals):
    high = low + spread
    ticks = linear_ticks(low, high, intervals)
    slack = 1e-6 * (ticks.high - ticks.low)  # floating-point noise in low / step is not a step
    assert ticks.low <= low + slack and ticks.high >= high - slack
    assert len(ticks.values) >= 2 and len(set(ticks.labels)) == len(ticks.labels)
    assert all(PLAIN.fullmatch(label) for label in ticks.labels), ticks.labels
    steps = [b - a for a, b in zip(ticks.values, ticks.values[1:])]
    assert all(math.isclose(s, steps[0], rel_tol=1e-6) for s in steps), "evenly spaced"
    assert is_nice(steps[0])
    assert len(ticks.values) <= intervals + 3


@pytest.mark.parametrize("low, high, expected", [
    (28.0, 1100.0, ("50", "100", "200", "500", "1,000")),
    (1.0, 1e4, ("1", "10", "100", "1,000", "10,000")),
    (14.0, 18.0, ("14", "15", "16", "17", "18")),  # matplotlib wrote 1.6×10¹ here
    (0.03, 0.4, ("0.05", "0.1", "0.2")),
    (11.0, 40.0, ("20", "30")),
])
def test_log_ticks_are_plain_numbers(low, high, expected):
    ticks = log_ticks(low, high)
    assert ticks.labels[:len(expected)] == expected or ticks.labels == expected
    assert all(low <= v <= high for v in ticks.values)
    assert not any("×" in label or "e" in label or "^" in label for label in ticks.labels)


def test_nice_step():
    assert [nice_step(s, 4) for s in (1.0, 7.0, 60.0, 0.3)] == [0.5, 2.0, 20.0, 0.1]
