"""`tessera bench --quality`: image quality and cost of each LOD setting, measured together.

For a set of camera positions along the orbit, a ground truth is rendered with geometric detail
finer than a pixel: displaced meshes pre-subdivided (each triangle split 4^n-fold) and then
tessellated at the maximum level. Each LOD setting renders the same views with the same
techniques; we record mean PSNR and SSIM against the ground truth, primitives per frame, and
frame times measured like `tessera bench` (wall clock per frame, with the renderer's timing
method for the passes: cpu-finish on a software rasterizer, gpu-timer on hardware).

With `rounds` > 1 (`--quality --repeat N`) the timing is repeated: round r times every LOD
setting again, the list rotated to start at setting r (as `tessera bench --repeat` rotates its
configurations), so each setting's frame time gets one value per round and the report a CI.
PSNR and SSIM are measured once, in the first round: the images are deterministic.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from tessera.bench.stability import across_rounds
from tessera.bench.stats import frame_time_summary
from tessera.passes import registry

QUALITY_SCHEMA = "tessera.quality/1"
DEFAULT_LODS = ("seed", "parallax", "parallax:2", "screen:2", "screen:4", "screen:8", "screen:16", "screen:32", "fixed:4", "fixed:16")
# The ground truth: every tessellated edge at most one pixel long, on meshes pre-subdivided so
# that the GL level cap (64 per base edge) never limits it. Cheaper than fixed:64 everywhere
# and exact where it matters: detail beyond a pixel cannot change the image.
TRUTH_LOD = "screen:1"
QUALITY_TECHNIQUES = frozenset(registry.thesis_techniques())  # the thesis' four


@dataclass(frozen=True)
class QualityPlan:
    lods: tuple[str, ...] = DEFAULT_LODS
    views: int = 8  # camera positions spread over one orbit
    repeats: int = 2  # timed frames per view and setting (after one untimed frame)
    truth_subdivision: int = 2  # 16 triangles per base triangle before tessellation
    period_s: float = 24.0  # the scene camera's orbit period
    rounds: int = 1  # timing rounds over every setting (order rotated each round)

    def round_order(self, round_index: int) -> list[str]:
        shift = round_index % len(self.lods)
        return [*self.lods[shift:], *self.lods[:shift]]

    def view_times(self) -> list[float]:
        return [self.period_s * i / self.views for i in range(self.views)]


def psnr(actual: np.ndarray, expected: np.ndarray) -> float:
    """Peak signal-to-noise ratio in dB over all channels (8-bit peak 255); inf when equal."""
    mse = float(np.mean((actual.astype(np.float64) - expected.astype(np.float64)) ** 2))
    return math.inf if mse == 0.0 else 10.0 * math.log10(255.0 ** 2 / mse)


def _box_mean(image: np.ndarray, radius: int) -> np.ndarray:
    """Mean over a (2r+1)^2 window with edge clamping, via an integral image."""
    padded = np.pad(image, radius + 1, mode="edge")
    integral = padded.cumsum(0).cumsum(1)
    k = 2 * radius + 1
    total = integral[k:, k:] - integral[:-k, k:] - integral[k:, :-k] + integral[:-k, :-k]
    return total[: image.shape[0], : image.shape[1]] / (k * k)


def ssim(actual: np.ndarray, expected: np.ndarray, radius: int = 3) -> float:
    """Mean SSIM of the luma, 7x7 box windows (Wang et al. 2004 constants)."""
    weights = np.array([0.299, 0.587, 0.114])
    x = actual.astype(np.float64) @ weights
    y = expected.astype(np.float64) @ weights
    c1, c2 = (0.01 * 255) ** 2, (0.03 * 255) ** 2
    mx, my = _box_mean(x, radius), _box_mean(y, radius)
    vx = _box_mean(x * x, radius) - mx * mx
    vy = _box_mean(y * y, radius) - my * my
    cov = _box_mean(x * y, radius) - mx * my
    value = ((2 * mx * my + c1) * (2 * cov + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2))
    return float(value.mean())


@dataclass
class ViewRenderer:
    """Renders one frame at orbit time t into an offscreen target, timed like the benchmark."""

    glcontext: object
    renderer: object
    target: object
    timer: object
    frame_ms: list = field(default_factory=list)

    def image(self, t: float, timed: bool) -> np.ndarray:
        start = time.perf_counter()
        self.renderer.render(self.target.fbo, self.target.size, t, timer=self.timer)
        self.glcontext.ctx.finish()  # the frame is complete before the clock stops (and before readback)
        if timed:
            self.frame_ms.append((time.perf_counter() - start) * 1000.0)
        return self.target.read_rgb()


def time_views(view: ViewRenderer, times: list[float], repeats: int, untimed=None) -> None:
    """Per view one untimed frame (handed to `untimed(index, image)`), then `repeats` timed ones."""
    view.frame_ms.clear()
    view.timer.drain()
    for index, t in enumerate(times):
        image = view.image(t, timed=False)  # untimed: the first frame of a view pays for nothing new
        if untimed is not None:
            untimed(index, image)
        for _ in range(repeats):
            view.image(t, timed=True)


def measure_setting(view: ViewRenderer, times: list[float], truths: list[np.ndarray], repeats: int) -> dict:
    psnrs, ssims = [], []

    def score(index: int, image: np.ndarray) -> None:
        psnrs.append(psnr(image, truths[index]))
        ssims.append(ssim(image, truths[index]))

    time_views(view, times, repeats, score)
    records = view.timer.drain()
    primitives = [sum(r.primitives.values()) if isinstance(r.primitives, dict) else r.primitives for r in records]
    summary = frame_time_summary(view.frame_ms)
    finite = [p for p in psnrs if math.isfinite(p)]
    return {
        "psnr_db": round(float(np.mean(finite)) if finite else math.inf, 3),
        "psnr_db_per_view": [round(p, 3) for p in psnrs],
        "ssim": round(float(np.mean(ssims)), 5),
        "primitives": int(np.median(primitives)) if primitives else None,
        "frame_ms": {"mean": summary["mean"], "p50": summary["p50"], "p95": summary["p95"]},
        "frames": len(view.frame_ms),
        "timing": view.timer.method,
    }


def _round_summary(round_index: int, position: int, frame_ms: list[float]) -> dict:
    summary = frame_time_summary(frame_ms)
    return {"round": round_index, "position": position, "frames": len(frame_ms),
            "frame_ms": {"mean": summary["mean"], "p50": summary["p50"], "p95": summary["p95"]}}


def measure_rounds(view: ViewRenderer, renderer, settings, plan: "QualityPlan", times, truths, progress=None) -> list[dict]:
    """Every LOD setting: quality and timing in round 0, timing again in each later round."""
    results = {lod: {"lod": lod} for lod in plan.lods}
    frames: dict[str, list[float]] = {lod: [] for lod in plan.lods}
    rounds: dict[str, list[dict]] = {lod: [] for lod in plan.lods}
    steps = plan.rounds * len(plan.lods)
    for round_index in range(plan.rounds):
        for position, lod in enumerate(plan.round_order(round_index)):
            renderer.settings = settings.with_changes(lod=lod)
            if round_index == 0:
                results[lod].update(measure_setting(view, times, truths, plan.repeats))
            else:
                time_views(view, times, plan.repeats)
                view.timer.drain()
            frames[lod].extend(view.frame_ms)
            rounds[lod].append(_round_summary(round_index, position, view.frame_ms))
            if progress:
                progress(lod if plan.rounds == 1 else f"round {round_index + 1}/{plan.rounds} {lod}",
                         (round_index * len(plan.lods) + position + 1) / steps)
    for lod, result in results.items():
        pooled = frame_time_summary(frames[lod])
        result["frame_ms"] = {"mean": pooled["mean"], "p50": pooled["p50"], "p95": pooled["p95"]}
        result["frames"] = len(frames[lod])
        result["rounds"] = rounds[lod]
        result["across_rounds"] = across_rounds([r["frame_ms"]["mean"] for r in rounds[lod]])
        result["across_rounds"]["statistic"] = "mean"
    return [results[lod] for lod in plan.lods]


@dataclass
class QualityRig:
    """What a benchmark script comparing settings against the truth holds (benchmarks/
    shadow_casters.py, lod_sweep.py): the scene with the thesis' four techniques, its view times
    along the orbit, a headless context, an offscreen target of `size` and the renderer's timer."""

    scene: object
    settings: object
    times: list
    glcontext: object
    target: object
    timer: object

    @staticmethod
    def open(scene_file: str | None, size: str, views: int) -> "QualityRig":
        import argparse

        from tessera.commands.args import scene_from_args
        from tessera.gl.context import create_headless
        from tessera.gl.targets import OffscreenTarget
        from tessera.gl.timing import choose_timer
        from tessera.renderer import RenderSettings

        scene = scene_from_args(argparse.Namespace(file=None, scene=scene_file))
        settings = RenderSettings(techniques=QUALITY_TECHNIQUES)
        times = [scene.camera.period_s * i / views for i in range(views)]
        glcontext = create_headless()
        target = OffscreenTarget(glcontext.ctx, tuple(int(v) for v in size.split("x")), settings.msaa,
                                 srgb=scene.color_pipeline == "linear")
        return QualityRig(scene, settings, times, glcontext, target, choose_timer(glcontext, "auto"))

    def release(self) -> None:
        self.timer.release()
        self.target.release()
        self.glcontext.release()


def render_truths(glcontext, scene, settings, target, timer, times: list[float], subdivision: int = QualityPlan.truth_subdivision,
                  progress=None) -> list[np.ndarray]:
    """The ground truth's image of each view time (TRUTH_LOD on meshes subdivided `subdivision`
    times). Geometry-shader face normals of sub-pixel triangles are the displaced surface's own
    normals, so the truth is the same whichever normals path the settings compare."""
    from tessera.renderer import Renderer

    truth_renderer = Renderer(glcontext, scene, settings.with_changes(lod=TRUTH_LOD, shadow_lod=None, normals="gs"),
                              mesh_subdivision=subdivision)
    truth_view = ViewRenderer(glcontext, truth_renderer, target, timer)
    truths = []
    for i, t in enumerate(times):
        truths.append(truth_view.image(t, timed=False))
        if progress:
            progress("ground truth", (i + 1) / len(times))
    truth_renderer.release()
    timer.drain()
    return truths


def lod_label(result: dict) -> str:
    """A quality row's setting as tables print it: `auto (contour:32)` for the default."""
    chose = result.get("auto_chose")
    return f"{result['lod']} ({chose})" if chose else result["lod"]


def name_auto_choice(results: list[dict], caps) -> None:
    """An `auto` row says which setting it measured (`auto_chose`, e.g. contour:32) and why (the
    shipped table's row for this device class, or the conservative choice where none is measured)."""
    from tessera.passes.lod_choice import AUTO, choose

    choice = choose(caps.renderer, caps.software)
    for result in results:
        if result["lod"] == AUTO:
            result["auto_chose"] = choice.lod
            result["auto_reason"] = choice.describe()


def run_quality(args, plan: QualityPlan, progress=None) -> dict:
    """Render truth and every LOD setting for the plan's views; return the tessera.quality/1 document."""
    from datetime import datetime, timezone

    from tessera import __version__
    from tessera.bench.device import device_info
    from tessera.commands.args import scene_from_args, settings_from_args
    from tessera.gl.context import create_headless
    from tessera.gl.targets import OffscreenTarget
    from tessera.gl.timing import choose_timer
    from tessera.gpu_materials import chosen_texture_filter
    from tessera.passes.displacement import parse_lod
    from tessera.passes.lod_choice import AUTO
    from tessera.renderer import Renderer

    for lod in plan.lods:
        if lod != AUTO:  # the default: measured as what it resolves to on this device
            parse_lod(lod, "--lods")  # refuse a bad list before minutes of rendering
    scene = scene_from_args(args)
    settings = settings_from_args(args, scene).with_changes(techniques=QUALITY_TECHNIQUES)
    times = [scene.camera.period_s * i / plan.views for i in range(plan.views)]
    glcontext = create_headless()
    target = timer = None
    try:
        target = OffscreenTarget(glcontext.ctx, args.size, settings.msaa, srgb=scene.color_pipeline == "linear")
        timer = choose_timer(glcontext, getattr(args, "timing", "auto"))
        truths = render_truths(glcontext, scene, settings, target, timer, times, plan.truth_subdivision, progress)
        renderer = Renderer(glcontext, scene, settings)
        view = ViewRenderer(glcontext, renderer, target, timer)
        results = measure_rounds(view, renderer, settings, plan, times, truths, progress)
        renderer.release()
        name_auto_choice(results, glcontext.caps)
        return {
            "schema": QUALITY_SCHEMA, "tessera_version": __version__,
            "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "device": device_info(glcontext.caps, glcontext.kind),
            "settings": {"size": list(target.size), "views": plan.views, "view_times_s": times, "repeats": plan.repeats,
                         "rounds": plan.rounds, "round_order": "rotated",
                         "techniques": sorted(QUALITY_TECHNIQUES), "normals": settings.normals, "msaa": target.samples_used,
                         "shadow_lod": settings.shadow_lod, "shadow_casters": settings.shadow_casters,
                         "relief_shadows": settings.relief_shadows,
                         "shadow_map_size": settings.shadow_map_size,
                         "shadow_cache": settings.shadow_cache,
                         "texture_filter": chosen_texture_filter(settings.texture_filter, glcontext.caps.software),
                         "truth": {"lod": TRUTH_LOD, "mesh_subdivision": plan.truth_subdivision},
                         "timing": timer.method, "scene": args.scene or "default"},
            "results": results,
            "gl_debug": glcontext.debug.counts(),
        }
    finally:
        if timer is not None:
            timer.release()
        if target is not None:
            target.release()
        glcontext.release()
