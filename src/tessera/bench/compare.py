"""Two benchmark results, configuration by configuration: faster, slower, or no significant
difference (what `tessera compare` prints; pyperf's compare_to is the model).

Each configuration is judged by its rounds' median frame times (`rounds[].frame_ms.p50`), one
value per round, and the change is b / a estimated by Hodges-Lehmann with Lehmann's
distribution-free interval (tessera.bench.intervals.ratio_of_runs). A difference is significant
when that interval excludes 1; "faster by 20 %" means b's frame time is 20 % lower than a's.
"""

from __future__ import annotations

from dataclasses import dataclass

from tessera.bench.intervals import LEVEL, RatioEstimate, median, min_rounds_for, ratio_of_runs
from tessera.bench.stability import ROUND_STATISTIC

# Settings whose difference changes what is measured; printed so a reader knows what was compared.
COMPARED_SETTINGS = ("size", "lod", "shadow_lod", "normals", "msaa", "shadow_map_size", "pcf", "shadow_cache",
                     "shadow_casters", "relief_shadows", "texture_filter",
                     "view", "scene", "timing", "orbit", "frames", "duration_s", "warmup_s", "window")
COMPARED_DEVICE = ("renderer", "driver", "gl_version", "cpu")


@dataclass(frozen=True)
class ConfigComparison:
    config: str
    a_rounds: list[float]  # the round statistic of each round; empty when the file lacks the config
    b_rounds: list[float]
    estimate: RatioEstimate | None  # None when one side lacks the config

    @property
    def verdict(self) -> str:
        """faster | slower | same | too-few-rounds | only-a | only-b"""
        if not self.b_rounds:
            return "only-a"
        if not self.a_rounds:
            return "only-b"
        if self.estimate.interval is None:
            return "too-few-rounds"
        if not self.estimate.significant:
            return "same"
        return "faster" if self.estimate.interval.high < 1.0 else "slower"


def round_values(result: dict) -> list[float]:
    return [r["frame_ms"][ROUND_STATISTIC] for r in result["rounds"]]


def compare_documents(a: dict, b: dict, level: float = LEVEL) -> list[ConfigComparison]:
    """Every configuration of a (in its order), then those only b has."""
    a_results = {r["config"]: r for r in a["results"]}
    b_results = {r["config"]: r for r in b["results"]}
    names = [*a_results, *(name for name in b_results if name not in a_results)]
    comparisons = []
    for name in names:
        a_values = round_values(a_results[name]) if name in a_results else []
        b_values = round_values(b_results[name]) if name in b_results else []
        estimate = ratio_of_runs(a_values, b_values, level) if a_values and b_values else None
        comparisons.append(ConfigComparison(name, a_values, b_values, estimate))
    return comparisons


def describe(comparison: ConfigComparison, a_name: str, b_name: str, level: float = LEVEL) -> str:
    """The verdict in words, with the change in percent of a's frame time and its CI."""
    verdict = comparison.verdict
    if verdict == "only-a":
        return f"only in {a_name}"
    if verdict == "only-b":
        return f"only in {b_name}"
    estimate = comparison.estimate
    change = _percent(estimate.ratio)
    percent = f"{level:.0%}".replace("%", " %")
    if verdict == "too-few-rounds":
        return (f"too few rounds to tell ({len(comparison.a_rounds)} and {len(comparison.b_rounds)}; {percent} "
                f"needs {min_rounds_for(level)} in each, e.g. --repeat 6): {change} frame time")
    low, high = (_percent(v) for v in (estimate.interval.low, estimate.interval.high))
    if verdict == "same":
        return f"no significant difference ({change}, {percent} CI {low} to {high})"
    if verdict == "faster":
        return (f"faster by {(1 - estimate.ratio) * 100:.1f} % ({percent} CI {(1 - estimate.interval.high) * 100:.1f}"
                f"–{(1 - estimate.interval.low) * 100:.1f} %)")
    return (f"slower by {(estimate.ratio - 1) * 100:.1f} % ({percent} CI {(estimate.interval.low - 1) * 100:.1f}"
            f"–{(estimate.interval.high - 1) * 100:.1f} %)")


def _percent(ratio: float) -> str:
    return f"{(ratio - 1) * 100:+.1f} %"


def differing_settings(a: dict, b: dict) -> list[str]:
    """'msaa: 4 -> 0' for each setting or device fact the two runs do not share."""
    lines = []
    for section, keys in (("settings", COMPARED_SETTINGS), ("device", COMPARED_DEVICE)):
        for key in keys:
            left, right = a[section].get(key), b[section].get(key)
            if left != right:
                lines.append(f"{key}: {_show(left)} -> {_show(right)}")
    return lines


def _show(value) -> str:
    if isinstance(value, list):
        return "x".join(map(str, value))
    return "—" if value is None else str(value)


def median_or_none(values: list[float]) -> float | None:
    return median(values) if values else None
