"""Axis ticks a reader takes in at a glance: 1, 2 or 5 times a power of ten, written as plain
numbers with as many decimals as the step needs, never more.

Shared by the viewer's frame-time plot (implot) and the report's log axes (matplotlib), because
their own tick choosers fail in the cases tessera meets: implot labels a flat history (the
first frames, or a vsync-locked run) with one value repeated at every tick ("603.548" six
times), and matplotlib writes "1.6×10¹" on a log axis spanning less than a decade.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

NICE_MULTIPLES = (1.0, 2.0, 5.0, 10.0)
# Each tried in turn on a log axis until at least MIN_LOG_TICKS fall inside the range.
LOG_SUBDIVISIONS = ((1,), (1, 2, 5), (1, 2, 3, 5, 7), tuple(range(1, 10)))
MIN_LOG_TICKS = 3


@dataclass(frozen=True)
class Ticks:
    low: float  # the axis limits: whole steps, at or beyond the data
    high: float
    values: tuple[float, ...]
    labels: tuple[str, ...]


def nice_step(span: float, intervals: int) -> float:
    """The smallest 1/2/5 x 10^k step that cuts `span` into at most `intervals` pieces."""
    raw = span / max(1, intervals)
    power = 10.0 ** math.floor(math.log10(raw))
    return next(m * power for m in NICE_MULTIPLES if m * power >= raw * (1 - 1e-9))


def decimals_for(step: float) -> int:
    """Decimals that tell ticks `step` apart: 0 for 20, 1 for 0.5, 2 for 0.05."""
    return max(0, -math.floor(math.log10(step) + 1e-9))


def plain(value: float, decimals: int) -> str:
    text = f"{value:,.{decimals}f}"
    return text[1:] if text.startswith("-") and float(text.replace(",", "")) == 0 else text  # no "-0"


def linear_ticks(low: float, high: float, intervals: int = 4, min_span: float = 0.0) -> Ticks:
    """Limits and ticks covering [low, high]. A range narrower than `min_span` (or empty: one
    value, a flat history) is widened around its middle first, so the ticks stay distinct and
    the data does not fill the axis with noise."""
    assert math.isfinite(low) and math.isfinite(high), (low, high)
    low, high = min(low, high), max(low, high)
    middle = (low + high) / 2
    span = max(high - low, min_span)
    if span <= max(abs(middle) * 1e-9, 1e-12):  # nothing to spread over: one value
        span = abs(middle) * 0.1 or 1.0
    low, high = min(low, middle - span / 2), max(high, middle + span / 2)
    step = nice_step(high - low, intervals)
    first, last = math.floor(low / step + 1e-9), math.ceil(high / step - 1e-9)
    values = tuple(k * step for k in range(first, last + 1))
    digits = decimals_for(step)
    return Ticks(values[0], values[-1], values, tuple(plain(v, digits) for v in values))


def log_ticks(low: float, high: float) -> Ticks:
    """Ticks for a log axis over [low, high] (both > 0), the limits left as given: whole
    decades when the range spans several, 1-2-5 within fewer, a linear 1-2-5 step when even
    every integer multiple gives fewer than three (a range narrower than a factor of ~2)."""
    assert 0 < low <= high and math.isfinite(high), (low, high)
    decades = range(math.floor(math.log10(low)), math.ceil(math.log10(high)) + 1)
    for multiples in LOG_SUBDIVISIONS:
        found = [(m * 10.0 ** e, e) for e in decades for m in multiples if low <= m * 10.0 ** e <= high * (1 + 1e-9)]
        if len(found) >= MIN_LOG_TICKS:
            return Ticks(low, high, tuple(v for v, _ in found), tuple(plain(v, max(0, -e)) for v, e in found))
    linear = linear_ticks(low, high)
    inside = [(v, t) for v, t in zip(linear.values, linear.labels) if low <= v <= high * (1 + 1e-9)]
    return Ticks(low, high, tuple(v for v, _ in inside), tuple(t for _, t in inside))
