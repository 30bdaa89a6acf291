"""The quality-per-cost figure from `tessera bench --quality` files: PSNR against frame time,
one point per LOD setting, one series per file (device)."""

from __future__ import annotations

import math
from pathlib import Path

from tessera.bench.quality import QUALITY_SCHEMA, lod_label
from tessera.errors import TesseraError
from tessera.passes.displacement import lod_kind
from tessera.report.charts import ERROR_STYLE, Chart, _figure, _png
from tessera.report.data import Series
from tessera.report.rounds import Estimate, estimate, field
from tessera.ticks import log_ticks

RESULT_KEYS = ("lod", "psnr_db", "ssim", "primitives", "frame_ms", "timing")


def validate_quality_json(obj, path: Path) -> dict:
    if not isinstance(obj, dict) or obj.get("schema") != QUALITY_SCHEMA:
        raise TesseraError(path, f"not a {QUALITY_SCHEMA} file")
    results = obj.get("results")
    if not isinstance(results, list) or not results:
        raise TesseraError(path, "results: expected a non-empty list")
    for index, result in enumerate(results):
        missing = [k for k in RESULT_KEYS if not isinstance(result, dict) or k not in result]
        if missing:
            raise TesseraError(path, f"results[{index}]: missing {missing[0]!r}")
        if not isinstance(result["frame_ms"], dict) or not isinstance(result["frame_ms"].get("mean"), (int, float)):
            raise TesseraError(path, f"results[{index}].frame_ms.mean: expected a number")
        if not isinstance(result["psnr_db"], (int, float)):
            raise TesseraError(path, f"results[{index}].psnr_db: expected a number")
        _check_rounds(result.get("rounds", []), path, index)
    for key in ("device", "settings"):
        if not isinstance(obj.get(key), dict):
            raise TesseraError(path, f"{key}: expected an object")
    return obj


def _check_rounds(rounds, path: Path, index: int) -> None:
    """Optional timing rounds (`bench --quality --repeat N`): each needs its mean frame time."""
    if not isinstance(rounds, list):
        raise TesseraError(path, f"results[{index}].rounds: expected a list")
    for j, round_result in enumerate(rounds):
        frame_ms = round_result.get("frame_ms") if isinstance(round_result, dict) else None
        mean = frame_ms.get("mean") if isinstance(frame_ms, dict) else None
        if not isinstance(mean, (int, float)) or isinstance(mean, bool) or not math.isfinite(mean):
            raise TesseraError(path, f"results[{index}].rounds[{j}].frame_ms.mean: expected a number")


def frame_time(result: dict) -> Estimate:
    """The point's x: the median of the rounds' mean frame times with its CI, or the one mean."""
    if result.get("rounds"):
        return estimate(result, field("frame_ms", "mean"))
    return Estimate(float(result["frame_ms"]["mean"]), rounds=1)


# Marker per LOD kind: the screen policy's settings are one curve (joined by their pixel
# target); the others are single points that a line between them would misrepresent.
KIND_MARKERS = {"screen": "o", "seed": "s", "fixed": "^", "parallax": "D"}


# The log axis reaches this share of its data's span (in decades) beyond each end, at least
# MIN_MARGIN_DECADES, so no point (nor its error bar) sits on the frame.
MARGIN_SHARE = 0.05
MIN_MARGIN_DECADES = 0.02


def quality_chart(series: list[Series]) -> Chart:
    figure, rows = quality_figure(series)
    caption = ("Each point is one LOD setting: image quality (higher is better) against frame time (left is cheaper). "
               "The line joins the screen policy's pixel targets; squares: the thesis' rule (seed), triangles: fixed "
               "levels, diamonds: parallax. Ground truth: every tessellated edge at most one pixel, on pre-subdivided meshes. "
               "Frame time: the median over the timing rounds (bench --quality --repeat N) of each round's mean, with "
               "a horizontal error bar for its distribution-free CI (order statistics; its real confidence in the table "
               "below 6 rounds); a one-round file has none. PSNR and SSIM are deterministic: measured once.")
    headers = ["device", "LOD", "PSNR dB", "SSIM", "primitives", "frame ms mean", "95 % CI", "p50 (all frames)",
               "p95 (all frames)", "timing"]
    return Chart("quality-vs-time", "Quality against cost per LOD setting", caption, _png(figure), headers, rows)


def quality_figure(series: list[Series]):
    """The figure (one curve per quality file) and the rows of its table."""
    figure = _figure()
    axes = figure.add_subplot()
    rows, extent = [], []
    for s in series:
        settings = s.settings
        points = sorted(s.document["results"], key=lambda r: frame_time(r).value)
        name = f"{s.label} ({settings['size'][0]}x{settings['size'][1]}, normals {settings.get('normals', '?')}, shadow LOD {settings.get('shadow_lod') or 'as camera'}, {settings['timing']})"
        screen = [r for r in points if lod_kind(r["lod"]) == "screen"]
        line = axes.plot([frame_time(r).value for r in screen], [_finite(r["psnr_db"]) for r in screen],
                         marker=KIND_MARKERS["screen"], label=name)[0]
        for r in points:
            x, y = frame_time(r), _finite(r["psnr_db"])
            if lod_kind(r["lod"]) != "screen":
                axes.plot([x.value], [y], linestyle="none", marker=KIND_MARKERS.get(lod_kind(r["lod"]), "x"),
                          color=line.get_color(), markersize=7)
            below, above = x.error()
            if x.low is not None:  # one round: no interval (a zero-length bar would still draw its caps)
                axes.errorbar([x.value], [y], xerr=[[below], [above]], fmt="none", **ERROR_STYLE)
            axes.annotate(lod_label(r), (x.value, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
            extent += [x.value - below, x.value + above]
            rows.append([s.label, lod_label(r), f"{r['psnr_db']:.2f}", f"{r['ssim']:.4f}", f"{r['primitives']:,}",
                         f"{x.value:.1f}", x.ci_text(1), f"{r['frame_ms']['p50']:.1f}", f"{r['frame_ms']['p95']:.1f}",
                         r["timing"]])
    positive = [v for v in extent if math.isfinite(v) and v > 0]
    _plain_log_axis(axes, min(positive, default=1.0), max(positive, default=10.0))
    axes.set_xlabel("mean frame time, ms (log scale)")
    axes.set_ylabel("PSNR against the ground truth, dB")
    axes.grid(True, which="both", alpha=0.3)
    # Below the plot, not on it: a legend inside covered points of the 640x360 and 1280x720 curves.
    figure.legend(loc="outside lower center", fontsize=8)
    return figure, rows


def _plain_log_axis(axes, low: float, high: float) -> None:
    """A log x axis labelled with plain numbers (matplotlib writes 1.6×10¹ within a decade)."""
    from matplotlib.ticker import NullFormatter

    margin = max(MIN_MARGIN_DECADES, MARGIN_SHARE * (math.log10(high) - math.log10(low)))
    low, high = low / 10 ** margin, high * 10 ** margin
    axes.set_xscale("log")
    axes.set_xlim(low, high)
    ticks = log_ticks(low, high)
    axes.set_xticks(ticks.values, ticks.labels)
    axes.xaxis.set_minor_formatter(NullFormatter())


def _finite(value: float) -> float:
    return value if math.isfinite(value) else float("nan")
