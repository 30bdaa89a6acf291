"""The report's figures. Each is a `Chart`: a PNG and the table of the numbers it shows.

Matplotlib runs on its Agg canvas through the object API (Figure + FigureCanvasAgg), never
pyplot, so nothing needs a display and no global figure state leaks between charts.

Every bar and point is the median of its result's rounds (`tessera bench --repeat`) with an
error bar for the distribution-free CI of that median (tessera.report.rounds); a one-round
result has no error bar, and its table row says "1 round".
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

from tessera.bench.schema import PASS_NAMES
from tessera.report.data import Series, config_order, short_name, techniques_in
from tessera.report.rounds import Estimate, estimate, field

DPI = 100
WIDTH_IN = 10.0
HEIGHT_IN = 4.8
PASS_COLORS = {"shadow": "#6b5b95", "main": "#88b04b", "overlay": "#f7cac9", "other": "#c0c0c0"}
ERROR_STYLE = {"ecolor": "black", "elinewidth": 1, "capsize": 3}
CI_CAPTION = (" Error bars: the distribution-free confidence interval of the median across the run's rounds "
              "(order statistics; 95 %, or min..max with its real confidence, stated in the table, below 6 rounds); "
              "a one-round result has none.")


@dataclass
class Chart:
    slug: str
    title: str
    caption: str
    png: bytes
    headers: list[str]
    rows: list[list[str]]


def all_charts(series: list[Series]) -> list[Chart]:
    configs = config_order(series)
    return [fps_chart(series, configs), frames_chart(series, configs), frame_time_chart(series, configs),
            passes_chart(series, configs), relative_cost_chart(series, configs)]


def _value(series: Series, config: str, *keys) -> float:
    result = series.result(config)
    for key in keys:
        if result is None:
            return math.nan
        result = result.get(key)
    return math.nan if result is None else float(result)


def _figure(height_in: float = HEIGHT_IN):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(WIDTH_IN, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _png(figure) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    return buffer.getvalue()


def _estimate(series: Series, config: str, *keys) -> Estimate:
    return estimate(series.result(config), field(*keys))


def _bar_positions(index: int, count: int, configs: list[str]) -> list[float]:
    width = 0.8 / count
    return [c + (index - (count - 1) / 2) * width for c in range(len(configs))]


def _yerr(estimates: list[Estimate]) -> list[list[float]]:
    below, above = zip(*(e.error() for e in estimates)) if estimates else ((), ())
    return [list(below), list(above)]


def _grouped_bars(axes, series: list[Series], configs: list[str], values) -> None:
    """One group per configuration, one bar per series with its CI; missing results leave a gap.
    `values(series, config)` gives an Estimate."""
    count = max(1, len(series))
    for i, s in enumerate(series):
        estimates = [values(s, config) for config in configs]
        axes.bar(_bar_positions(i, count, configs), [e.value for e in estimates], 0.8 / count, label=s.label,
                 yerr=_yerr(estimates), error_kw=ERROR_STYLE)
    _config_axis(axes, configs)


def _config_axis(axes, configs: list[str]) -> None:
    names = [short_name(c) for c in configs]
    axes.set_xticks(range(len(configs)), names, rotation=30 if len(configs) > 6 or max(map(len, names), default=0) > 12 else 0)
    legend = ", ".join(f"{short_name(name)} {name}" for name in techniques_in(configs) if short_name(name).lower() != name)
    axes.set_xlabel(f"configuration ({legend})" if legend else "configuration")
    axes.grid(axis="y", alpha=0.3)


def _fmt(value: float, digits: int | None = None) -> str:
    """Numbers for the tables; by default 1 decimal, 2 below 10 and 3 below 1 (0.13 FPS is not 0.1)."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if digits is None:
        digits = 3 if abs(value) < 1 else 2 if abs(value) < 10 else 1
    return f"{value:,.{digits}f}"


def _per_series_rows(series, configs, columns) -> list[list[str]]:
    rows = []
    for config in configs:
        for s in series:
            if s.result(config) is not None:
                rows.append([config, s.label, *(fmt(s, config) for fmt in columns)])
    return rows


def fps_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    _grouped_bars(axes, series, configs, lambda s, c: _estimate(s, c, "fps"))
    axes.set_ylabel("frames per second (higher is better)")
    axes.set_title("Average FPS per configuration (median of rounds, with CI)")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: _fmt(_estimate(s, c, "fps").value),
                                              lambda s, c: _ci(_estimate(s, c, "fps"), 1),
                                              lambda s, c: _fmt(_value(s, c, "fps")),
                                              lambda s, c: _fmt(_value(s, c, "low1_fps")),
                                              lambda s, c: str(len(s.result(c)["rounds"])),
                                              lambda s, c: s.result(c)["timing"]])
    return Chart("fps", "FPS per configuration",
                 "Average frames per second (frames / wall time) of each round; bars: the median over the rounds. "
                 "'all frames': frames / wall time pooled over every round; 1 %-low FPS: the frame rate over the "
                 "slowest 1 % of all frames." + CI_CAPTION, _png(figure),
                 ["configuration", "device", "FPS (median of rounds)", "95 % CI", "FPS (all frames)", "1 %-low FPS",
                  "rounds", "timing"], rows)


def frames_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    _grouped_bars(axes, series, configs, lambda s, c: _estimate(s, c, "frames"))
    axes.set_ylabel("frames rendered in a round")
    axes.set_title("Frames in the measured run (median of rounds, with CI)")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: _fmt(_estimate(s, c, "frames").value, 0),
                                              lambda s, c: _ci(_estimate(s, c, "frames"), 0),
                                              lambda s, c: _fmt(_estimate(s, c, "duration_s").value, 2),
                                              lambda s, c: str(len(s.result(c)["rounds"]))])
    return Chart("frames", "Frames in the run",
                 "Frames rendered during each configuration's measured run, per round (the thesis' frames-in-10-s "
                 "figure; constant with --frames)." + CI_CAPTION,
                 _png(figure), ["configuration", "device", "frames per round", "95 % CI", "seconds per round", "rounds"],
                 rows)


def frame_time_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    count = max(1, len(series))
    width = 0.8 / count
    for i, s in enumerate(series):
        xs = _bar_positions(i, count, configs)
        p50, p95, p99 = ([_estimate(s, c, "frame_ms", k) for c in configs] for k in ("p50", "p95", "p99"))
        bars = axes.bar(xs, [e.value for e in p50], width, label=f"{s.label} p50", yerr=_yerr(p50), error_kw=ERROR_STYLE)
        color = bars.patches[0].get_facecolor() if bars.patches else None
        # the tail markers sit a little right of the bar's centre so their CIs do not hide the p50's
        tail_xs = [x + width * 0.25 for x in xs]
        axes.vlines(tail_xs, [e.value for e in p50], [e.value for e in p99], colors="grey", linewidth=0.8)
        axes.errorbar(tail_xs, [e.value for e in p95], yerr=_yerr(p95), fmt="_", markersize=10, color="black",
                      elinewidth=0.8, capsize=2, zorder=3)
        axes.errorbar(tail_xs, [e.value for e in p99], yerr=_yerr(p99), fmt="v", markersize=5, color=color,
                      markeredgecolor="black", ecolor="black", elinewidth=0.8, capsize=2, zorder=3)
    _config_axis(axes, configs)
    axes.set_ylabel("frame time, ms (lower is better)")
    axes.set_title("Frame-time distribution: bar p50, tick p95, triangle p99 (medians of rounds, with CIs)")
    axes.legend(fontsize="small")
    keys = ("p50", "p95", "p99", "mean", "std", "max")
    columns = [lambda s, c: _fmt(_estimate(s, c, "frame_ms", "p50").value, 2),
               lambda s, c: _ci(_estimate(s, c, "frame_ms", "p50"), 2),
               *(lambda s, c, k=k: _fmt(_estimate(s, c, "frame_ms", k).value, 2) for k in keys[1:]),
               lambda s, c: _cv(s, c)]
    rows = _per_series_rows(series, configs, columns)
    return Chart("frame-times", "Frame-time distribution",
                 "Median (p50), 95th and 99th percentile frame times in milliseconds of each round (linear "
                 "interpolation between closest ranks); bars and markers: their medians over the rounds, the "
                 "table's p50 CI and CV are those `tessera bench` prints." + CI_CAPTION, _png(figure),
                 ["configuration", "device", "p50 ms", "p50 95 % CI", *(f"{k} ms" for k in keys[1:]), "CV of p50"],
                 rows)


def passes_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure(max(HEIGHT_IN, 2.6 * len(series) + 0.6))
    axes_list = figure.subplots(len(series), 1, squeeze=False)[:, 0]
    parts = (*PASS_NAMES, "other")
    for axes, s in zip(axes_list, series):
        bottom = [0.0] * len(configs)
        for k, part in enumerate(parts):
            estimates = [_part_ms(s, c, part) for c in configs]
            heights = [e.value for e in estimates]
            axes.bar(range(len(configs)), heights, 0.6, bottom=bottom, label=part, color=PASS_COLORS[part])
            bottom = [b + (0.0 if math.isnan(h) else h) for b, h in zip(bottom, heights)]
            # each segment's CI at its top edge, spread across the bar so the parts' bars do not overlap
            xs = [c + 0.2 * (k - (len(parts) - 1) / 2) for c in range(len(configs))]
            axes.errorbar(xs, bottom, yerr=_yerr(estimates), fmt="none", **ERROR_STYLE)
        _config_axis(axes, configs)
        axes.set_ylabel("ms per frame")
        axes.set_title(f"{s.label} — per-pass time ({s.settings['timing']})", fontsize="medium")
        axes.legend(fontsize="small", ncols=4)
    columns = [lambda s, c, p=p: _fmt(_part_ms(s, c, p).value, 2) for p in parts]
    rows = _per_series_rows(series, configs, [*columns, lambda s, c: _ci(_part_ms(s, c, "main"), 2),
                                              lambda s, c: f"{s.result(c)['primitives']:,}",
                                              lambda s, c: _fmt(_estimate(s, c, "host_ms").value, 2)])
    return Chart("passes", "Per-pass cost",
                 "Mean time per frame in each pass (shadow map, main scene, text overlay); 'other' is the rest of "
                 "the frame (presenting, the host between passes). gpu-timer: GPU time from timer queries; "
                 "cpu-finish: CPU time around glFinish. Primitives: generated per frame in the main pass. "
                 "Host: frame time not spent waiting for the GPU (Python and driver). Each segment is the median "
                 "over the rounds of that part's mean, its error bar drawn at the segment's top." + CI_CAPTION,
                 _png(figure),
                 ["configuration", "device", *(f"{p} ms" for p in parts), "main 95 % CI", "primitives", "host ms"],
                 rows)


def _part_ms(s: Series, config: str, part: str) -> Estimate:
    if part != "other":
        return _estimate(s, config, "passes_ms", part)
    return estimate(s.result(config), _other_ms)


def _other_ms(round_result: dict) -> float | None:
    """The frame time no pass accounts for (presenting, the host between passes), in one round."""
    passes = round_result.get("passes_ms") or {}
    if not all(isinstance(passes.get(p), (int, float)) for p in PASS_NAMES):
        return None
    return max(0.0, round_result["frame_ms"]["mean"] - sum(passes[p] for p in PASS_NAMES))


def relative_cost_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    _grouped_bars(axes, series, configs, lambda s, c: _estimate(s, c, "relative_cost"))
    axes.axhline(1.0, color="black", linewidth=0.8)
    axes.set_ylabel("mean frame time / base")
    axes.set_title("Cost relative to the base configuration (median of rounds, with CI)")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: _fmt(_estimate(s, c, "relative_cost").value, 2),
                                              lambda s, c: _ci(_estimate(s, c, "relative_cost"), 2),
                                              lambda s, c: _fmt(_value(s, c, "relative_cost"), 2),
                                              lambda s, c: _fmt(_value(s, c, "frame_ms", "mean"), 2)])
    return Chart("relative-cost", "Cost of each technique",
                 "Mean frame time divided by the base configuration's (the scene without the four techniques) "
                 "in the same round on the same device, so what the machine did to a round cancels; bars: the "
                 "median over the rounds. 'all frames': pooled over every round. A dash (—) marks a file without a base run."
                 + CI_CAPTION, _png(figure),
                 ["configuration", "device", "× base (median of rounds)", "95 % CI", "× base (all frames)", "mean ms"],
                 rows)


def _ci(value: Estimate, digits: int) -> str:
    return value.ci_text(digits) if not math.isnan(value.value) else "—"


def _cv(series: Series, config: str) -> str:
    cv = series.result(config)["across_rounds"]["cv"]
    return "— (1 round)" if cv is None else f"{cv:.1%}"
