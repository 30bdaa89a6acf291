"""What the report draws for a figure of a result: the median of its rounds' values and the
distribution-free CI of that median (tessera.bench.intervals), so every bar and point carries
its uncertainty. One round (a `--repeat 1` run, or a tessera.bench/1 file) has no interval and
is drawn without an error bar; the tables say so."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from tessera.bench.intervals import median, median_interval
from tessera.bench.stability import interval_text


@dataclass(frozen=True)
class Estimate:
    value: float  # nan when the result lacks the figure
    low: float | None = None
    high: float | None = None
    level: float | None = None
    rounds: int = 0

    def error(self) -> tuple[float, float]:
        """(below, above) for matplotlib's yerr; zero-length without an interval."""
        if self.low is None or math.isnan(self.value):
            return 0.0, 0.0
        return max(0.0, self.value - self.low), max(0.0, self.high - self.value)

    def ci_text(self, digits: int = 2) -> str:
        return interval_text(self.low, self.high, self.level, digits) if self.rounds > 1 else "— (1 round)"


NONE = Estimate(math.nan)


def estimate(result: dict | None, value_of: Callable[[dict], float | None]) -> Estimate:
    """Median over the result's rounds of `value_of(round)`, with its CI; NONE without the result."""
    if result is None:
        return NONE
    values = [v for v in (value_of(r) for r in result["rounds"]) if v is not None and math.isfinite(v)]
    if not values:
        return NONE
    interval = median_interval(values)
    if interval is None:
        return Estimate(median(values), rounds=len(values))
    return Estimate(median(values), interval.low, interval.high, interval.level, len(values))


def field(*keys) -> Callable[[dict], float | None]:
    """A round's value at result[keys[0]][keys[1]]…, or None where it is absent."""
    def value_of(round_result: dict) -> float | None:
        value = round_result
        for key in keys:
            if not isinstance(value, dict) or value.get(key) is None:
                return None
            value = value[key]
        return float(value)

    return value_of
