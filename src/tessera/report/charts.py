"""The report's figures. Each is a `Chart`: a PNG and the table of the numbers it shows.

Matplotlib runs on its Agg canvas through the object API (Figure + FigureCanvasAgg), never
pyplot, so nothing needs a display and no global figure state leaks between charts.
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass

from tessera.bench.schema import PASS_NAMES
from tessera.report.data import SHORT_TECHNIQUE, Series, config_order, short_name

DPI = 100
WIDTH_IN = 10.0
HEIGHT_IN = 4.8
PASS_COLORS = {"shadow": "#6b5b95", "main": "#88b04b", "overlay": "#f7cac9", "other": "#c0c0c0"}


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


def _grouped_bars(axes, series: list[Series], configs: list[str], values) -> None:
    """One group per configuration, one bar per series; missing results leave a gap."""
    count = max(1, len(series))
    width = 0.8 / count
    for i, s in enumerate(series):
        xs = [c + (i - (count - 1) / 2) * width for c in range(len(configs))]
        axes.bar(xs, [values(s, config) for config in configs], width, label=s.label)
    _config_axis(axes, configs)


def _config_axis(axes, configs: list[str]) -> None:
    names = [short_name(c) for c in configs]
    axes.set_xticks(range(len(configs)), names, rotation=30 if len(configs) > 6 or max(map(len, names), default=0) > 12 else 0)
    used = {part for config in configs for part in config.split("+")}
    future = [f"{short} {name}" for name, short in list(SHORT_TECHNIQUE.items())[4:] if name in used]  # issue 8's techniques
    axes.set_xlabel("configuration (D displacement, L lighting, S shadows, N normal maps" + "".join(f", {f}" for f in future) + ")")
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
    _grouped_bars(axes, series, configs, lambda s, c: _value(s, c, "fps"))
    axes.set_ylabel("frames per second (higher is better)")
    axes.set_title("Average FPS per configuration")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: _fmt(_value(s, c, "fps")),
                                              lambda s, c: _fmt(_value(s, c, "low1_fps")),
                                              lambda s, c: s.result(c)["timing"]])
    return Chart("fps", "FPS per configuration",
                 "Average frames per second over the measured run (frames / wall time), and the 1 %-low FPS "
                 "(frame rate over the slowest 1 % of frames).", _png(figure),
                 ["configuration", "device", "FPS", "1 %-low FPS", "timing"], rows)


def frames_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    _grouped_bars(axes, series, configs, lambda s, c: _value(s, c, "frames"))
    axes.set_ylabel("frames rendered in the run")
    axes.set_title("Frames in the measured run")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: str(s.result(c)["frames"]),
                                              lambda s, c: _fmt(_value(s, c, "duration_s"), 2)])
    return Chart("frames", "Frames in the run",
                 "Total frames rendered during each configuration's measured run (the thesis' frames-in-10-s figure).",
                 _png(figure), ["configuration", "device", "frames", "seconds"], rows)


def frame_time_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    count = max(1, len(series))
    width = 0.8 / count
    for i, s in enumerate(series):
        xs = [c + (i - (count - 1) / 2) * width for c in range(len(configs))]
        p50 = [_value(s, c, "frame_ms", "p50") for c in configs]
        p95 = [_value(s, c, "frame_ms", "p95") for c in configs]
        p99 = [_value(s, c, "frame_ms", "p99") for c in configs]
        bars = axes.bar(xs, p50, width, label=f"{s.label} p50")
        color = bars.patches[0].get_facecolor() if bars.patches else None
        axes.vlines(xs, p50, p99, colors="black", linewidth=1)
        axes.scatter(xs, p95, marker="_", s=120, color="black", zorder=3)
        axes.scatter(xs, p99, marker="v", s=25, color=color, edgecolors="black", zorder=3)
    _config_axis(axes, configs)
    axes.set_ylabel("frame time, ms (lower is better)")
    axes.set_title("Frame-time distribution: bar p50, tick p95, triangle p99")
    axes.legend(fontsize="small")
    keys = ("p50", "p95", "p99", "mean", "std", "max")
    rows = _per_series_rows(series, configs, [lambda s, c, k=k: _fmt(_value(s, c, "frame_ms", k), 2) for k in keys])
    return Chart("frame-times", "Frame-time distribution",
                 "Median (p50), 95th and 99th percentile frame times in milliseconds, linear interpolation "
                 "between closest ranks.", _png(figure),
                 ["configuration", "device", *(f"{k} ms" for k in keys)], rows)


def passes_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure(max(HEIGHT_IN, 2.6 * len(series) + 0.6))
    axes_list = figure.subplots(len(series), 1, squeeze=False)[:, 0]
    for axes, s in zip(axes_list, series):
        bottom = [0.0] * len(configs)
        for part in (*PASS_NAMES, "other"):
            heights = [_part_ms(s, c, part) for c in configs]
            axes.bar(range(len(configs)), heights, 0.6, bottom=bottom, label=part, color=PASS_COLORS[part])
            bottom = [b + (0.0 if math.isnan(h) else h) for b, h in zip(bottom, heights)]
        _config_axis(axes, configs)
        axes.set_ylabel("ms per frame")
        axes.set_title(f"{s.label} — per-pass time ({s.settings['timing']})", fontsize="medium")
        axes.legend(fontsize="small", ncols=4)
    columns = [lambda s, c, p=p: _fmt(_part_ms(s, c, p), 2) for p in (*PASS_NAMES, "other")]
    rows = _per_series_rows(series, configs, [*columns, lambda s, c: f"{s.result(c)['primitives']:,}",
                                              lambda s, c: _fmt(_value(s, c, "host_ms"), 2)])
    return Chart("passes", "Per-pass cost",
                 "Mean time per frame in each pass (shadow map, main scene, text overlay); 'other' is the rest of "
                 "the frame (presenting, the host between passes). gpu-timer: GPU time from timer queries; "
                 "cpu-finish: CPU time around glFinish. Primitives: generated per frame in the main pass. "
                 "Host: frame time not spent waiting for the GPU (Python and driver).", _png(figure),
                 ["configuration", "device", *(f"{p} ms" for p in (*PASS_NAMES, "other")), "primitives", "host ms"],
                 rows)


def _part_ms(s: Series, config: str, part: str) -> float:
    if part != "other":
        return _value(s, config, "passes_ms", part)
    total = _value(s, config, "frame_ms", "mean")
    passes = sum(_value(s, config, "passes_ms", p) for p in PASS_NAMES)
    return max(0.0, total - passes) if not math.isnan(total) else math.nan


def relative_cost_chart(series: list[Series], configs: list[str]) -> Chart:
    figure = _figure()
    axes = figure.subplots()
    _grouped_bars(axes, series, configs, lambda s, c: _value(s, c, "relative_cost"))
    axes.axhline(1.0, color="black", linewidth=0.8)
    axes.set_ylabel("mean frame time / base")
    axes.set_title("Cost relative to the base configuration")
    axes.legend(fontsize="small")
    rows = _per_series_rows(series, configs, [lambda s, c: _fmt(_value(s, c, "relative_cost"), 2),
                                              lambda s, c: _fmt(_value(s, c, "frame_ms", "mean"), 2)])
    return Chart("relative-cost", "Cost of each technique",
                 "Mean frame time divided by the base configuration's (the scene without the four techniques) "
                 "on the same device; — where the file has no base run.", _png(figure),
                 ["configuration", "device", "× base", "mean ms"], rows)
