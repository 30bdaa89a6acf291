"""Statistics of a measured run: pure functions from per-frame samples to published figures.

Definitions (also in docs/benchmark.md; tests/unit/test_stats.py checks them on known data):

* frame time of frame i = wall-clock interval from the end of frame i-1 to the end of frame i
  (the first measured frame starts at the start of the measured run), so the frame times of a
  run add up to its duration and `fps == 1000 / frame_ms.mean` exactly.
* fps = frames / measured wall time.
* percentiles: linear interpolation between closest ranks (Hyndman & Fan type 7; numpy's
  default "linear", Excel's PERCENTILE.INC): rank h = (n - 1) * q / 100 on the sorted times.
* std: sample standard deviation (n - 1 in the denominator); 0 for a single frame.
* 1 %-low FPS: the frame rate over the slowest 1 % of frames, i.e. their count divided by their
  total time, with at least one frame (k = max(1, ceil(n / 100))). For 100 frames it is 1000 / the
  slowest frame time; it is never above 1000 / p99.
* relative cost: mean frame time of a configuration / mean frame time of "base" (so base is
  1.0 and 2.5 means the techniques make a frame 2.5x as expensive); None without a base run.
  Each round's relative cost divides by the base of the same round.

Figures across repeated rounds (median, CI, CV) are in tessera.bench.stability and intervals.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

PERCENTILES = (50, 95, 99)
LOW_SHARE = 0.01


def percentile(values: Sequence[float], q: float) -> float:
    assert values, "percentile of no values"
    assert 0.0 <= q <= 100.0, q
    ordered = sorted(values)
    rank = (len(ordered) - 1) * q / 100.0
    lower = math.floor(rank)
    upper = min(lower + 1, len(ordered) - 1)
    return ordered[lower] + (rank - lower) * (ordered[upper] - ordered[lower])


def mean(values: Sequence[float]) -> float:
    assert values, "mean of no values"
    return math.fsum(values) / len(values)


def sample_std(values: Sequence[float]) -> float:
    if len(values) < 2:
        return 0.0
    centre = mean(values)
    return math.sqrt(math.fsum((v - centre) ** 2 for v in values) / (len(values) - 1))


def frame_time_summary(frame_ms: Sequence[float]) -> dict[str, float]:
    summary = {"mean": mean(frame_ms), "std": sample_std(frame_ms), "min": min(frame_ms), "max": max(frame_ms)}
    for q in PERCENTILES:
        summary[f"p{q}"] = percentile(frame_ms, q)
    return summary


def fps(frames: int, seconds: float) -> float:
    assert seconds > 0.0, seconds
    return frames / seconds


def low_fps(frame_ms: Sequence[float], share: float = LOW_SHARE) -> float:
    """Frame rate over the slowest `share` of frames (count / their total time)."""
    assert frame_ms, "low fps of no frames"
    count = max(1, math.ceil(len(frame_ms) * share - 1e-9))
    slowest = sorted(frame_ms, reverse=True)[:count]
    return 1000.0 * count / math.fsum(slowest)


def mean_by_name(samples: Iterable[Mapping[str, float]], names: Sequence[str]) -> dict[str, float]:
    """Per-name mean over frames; a name absent from a frame counts as 0 there (the pass did not run)."""
    rows = list(samples)
    if not rows:
        return {name: 0.0 for name in names}
    return {name: math.fsum(row.get(name, 0.0) for row in rows) / len(rows) for name in names}


def relative_cost(frame_ms_mean: float, base_mean: float | None) -> float | None:
    if base_mean is None or base_mean <= 0.0:
        return None
    return frame_ms_mean / base_mean


def summarize_run(frame_ms: Sequence[float], seconds: float, passes: Sequence[Mapping[str, float]],
                  primitives: Sequence[Mapping[str, int]], host_ms: Sequence[float],
                  pass_names: Sequence[str], primitive_pass: str = "main") -> dict:
    """The published figures of one configuration's measured run (without relative cost)."""
    summary = frame_time_summary(frame_ms)
    host_mean = mean(host_ms) if host_ms else 0.0
    return {
        "frames": len(frame_ms),
        "duration_s": seconds,
        "fps": fps(len(frame_ms), seconds),
        "low1_fps": low_fps(frame_ms),
        "frame_ms": summary,
        "passes_ms": mean_by_name(passes, pass_names),
        "primitives": round(mean_by_name(primitives, [primitive_pass])[primitive_pass]),
        "primitives_by_pass": {k: round(v) for k, v in mean_by_name(primitives, _names(primitives)).items()},
        "host_ms": host_mean,
        "host_share": host_mean / summary["mean"] if summary["mean"] > 0 else 0.0,
    }


def _names(rows: Sequence[Mapping]) -> list[str]:
    names: list[str] = []
    for row in rows:
        names.extend(k for k in row if k not in names)
    return names


def add_relative_costs(results: list[dict], base_name: str) -> None:
    """Pooled relative costs, and per round against the base of the *same* round (when results
    have rounds): the pairing cancels what the machine did to that round as a whole."""
    base = next((r for r in results if r["config"] == base_name), None)
    base_mean = base["frame_ms"]["mean"] if base else None
    base_rounds = {r["round"]: r["frame_ms"]["mean"] for r in base.get("rounds", ())} if base else {}
    for result in results:
        result["relative_cost"] = relative_cost(result["frame_ms"]["mean"], base_mean)
        for round_result in result.get("rounds", ()):
            round_result["relative_cost"] = relative_cost(round_result["frame_ms"]["mean"],
                                                          base_rounds.get(round_result["round"]))
