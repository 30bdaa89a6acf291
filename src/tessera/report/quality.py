"""The quality-per-cost figure from `tessera bench --quality` files: PSNR against frame time,
one point per LOD setting, one series per file (device)."""

from __future__ import annotations

import math
from pathlib import Path

from tessera.bench.quality import QUALITY_SCHEMA
from tessera.errors import TesseraError
from tessera.passes.displacement import lod_kind
from tessera.report.charts import Chart, _figure, _png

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
    for key in ("device", "settings"):
        if not isinstance(obj.get(key), dict):
            raise TesseraError(path, f"{key}: expected an object")
    return obj


# Marker per LOD kind: the screen policy's settings are one curve (joined by their pixel
# target); the others are single points that a line between them would misrepresent.
KIND_MARKERS = {"screen": "o", "seed": "s", "fixed": "^", "parallax": "D"}


def quality_chart(documents: list[tuple[str, dict]]) -> Chart:
    figure = _figure()
    axes = figure.add_subplot()
    rows = []
    for label, document in documents:
        settings = document["settings"]
        points = sorted(document["results"], key=lambda r: r["frame_ms"]["mean"])
        series = f"{label} ({settings['size'][0]}x{settings['size'][1]}, normals {settings.get('normals', '?')}, shadow LOD {settings.get('shadow_lod') or 'as camera'}, {settings['timing']})"
        screen = [r for r in points if lod_kind(r["lod"]) == "screen"]
        line = axes.plot([r["frame_ms"]["mean"] for r in screen], [_finite(r["psnr_db"]) for r in screen],
                         marker=KIND_MARKERS["screen"], label=series)[0]
        for r in points:
            x, y = r["frame_ms"]["mean"], _finite(r["psnr_db"])
            if lod_kind(r["lod"]) != "screen":
                axes.plot([x], [y], linestyle="none", marker=KIND_MARKERS.get(lod_kind(r["lod"]), "x"),
                          color=line.get_color(), markersize=7)
            axes.annotate(r["lod"], (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
            rows.append([label, r["lod"], f"{r['psnr_db']:.2f}", f"{r['ssim']:.4f}", str(r["primitives"]),
                         f"{r['frame_ms']['mean']:.1f}", f"{r['frame_ms']['p50']:.1f}", f"{r['frame_ms']['p95']:.1f}", r["timing"]])
    axes.set_xscale("log")
    axes.set_xlabel("mean frame time, ms (log scale)")
    axes.set_ylabel("PSNR against the ground truth, dB")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(loc="best", fontsize=8)
    caption = ("Each point is one LOD setting: image quality (higher is better) against frame time (left is cheaper). "
               "The line joins the screen policy's pixel targets; squares: the thesis' rule (seed), triangles: fixed "
               "levels, diamonds: parallax. Ground truth: every tessellated edge at most one pixel, on pre-subdivided meshes.")
    headers = ["device", "LOD", "PSNR dB", "SSIM", "primitives", "frame ms mean", "p50", "p95", "timing"]
    return Chart("quality-vs-time", "Quality against cost per LOD setting", caption, _png(figure), headers, rows)


def _finite(value: float) -> float:
    return value if math.isfinite(value) else float("nan")
