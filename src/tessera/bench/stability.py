"""How far a repeated run's numbers can be trusted: per-configuration figures across rounds, and
the warnings a result carries when its rounds disagree or the machine was busy.

The figure a configuration is judged by is its **median frame time per round** (the p50 of each
round's frames): a median shrugs off the odd stalled frame that a mean would carry, and one value
per round keeps the rounds — the independent unit — separate (see tessera.bench.intervals).
"""

from __future__ import annotations

from collections.abc import Sequence

from tessera.bench.intervals import LEVEL, coefficient_of_variation, median, median_interval

ROUND_STATISTIC = "p50"  # frame_ms key of each round that across_rounds summarises
CV_WARN = 0.05  # rounds that scatter more than 5 % (std / mean) cannot resolve a 5 % difference
# Other processes used more than this share of the CPUs tessera may run on: llvmpipe's worker
# threads compete with them directly, and on a GPU the submitting thread does.
OTHER_CPU_WARN = 0.10
LOAD_WARN_PER_CPU = 0.5  # 1-minute load average at the start, per CPU, above which a run is "busy"
GOOD_GOVERNORS = ("performance",)


def across_rounds(round_values: Sequence[float], level: float = LEVEL) -> dict:
    """Median of the rounds' values, its distribution-free CI and their CV (null for one round)."""
    interval = median_interval(round_values, level)
    cv = coefficient_of_variation(round_values)
    return {
        "statistic": ROUND_STATISTIC,
        "rounds": len(round_values),
        "median_ms": median(round_values),
        "ci_low_ms": None if interval is None else interval.low,
        "ci_high_ms": None if interval is None else interval.high,
        "ci_level": None if interval is None else interval.level,
        "ci_method": None if interval is None else interval.method,
        "cv": cv,
    }


def warnings(document: dict) -> list[str]:
    """One line per reason to distrust the numbers (empty when none)."""
    lines = [_cv_warning(r) for r in document["results"]]
    lines = [line for line in lines if line]
    lines.extend(busy_warnings(document["device"]))
    return lines


def _cv_warning(result: dict) -> str | None:
    cv = result.get("across_rounds", {}).get("cv")
    if cv is None or cv <= CV_WARN:
        return None
    return (f"{result['config']}: its {result['across_rounds']['rounds']} rounds scatter by CV {cv:.1%} "
            f"(> {CV_WARN:.0%}); differences below that are noise: quieten the machine or add rounds")


def busy_warnings(device: dict) -> list[str]:
    lines = []
    busy = device.get("busy") or {}
    share = busy.get("other_cpu_share")
    if share is not None and share > OTHER_CPU_WARN:
        lines.append(f"machine busy: other processes used {share:.0%} of the {busy['cpus']} CPUs' time during the run "
                     f"({busy['other_cpu_s']:.1f} CPU-s in {busy['wall_s']:.1f} s)")
    load = busy.get("load_average_start") or device.get("load_average")
    cpus = busy.get("cpus") or device.get("cpu_count") or 1
    if load and load[0] > LOAD_WARN_PER_CPU * cpus:
        lines.append(f"machine busy: 1-minute load average {load[0]:g} on {cpus} CPUs when the run started")
    governor = device.get("cpu_governor")
    if governor and governor not in GOOD_GOVERNORS:
        lines.append(f"CPU frequency governor is {governor!r}, not 'performance': clocks may change during the run")
    return lines


def interval_text(low: float | None, high: float | None, level: float | None, digits: int = 2) -> str:
    """'12.10–12.95', with the real confidence appended when it is below 95 % ('—' for none)."""
    if low is None or high is None:
        return "—"
    text = f"{low:.{digits}f}–{high:.{digits}f}"
    return text if level >= LEVEL - 1e-9 else f"{text} ({level:.1%})"
