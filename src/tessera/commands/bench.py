"""`tessera bench`: time configurations of the techniques, write JSON/CSV, print a table."""

from __future__ import annotations

import argparse
from datetime import datetime, timezone
from pathlib import Path

from tessera.commands.args import add_render_arguments

HELP = "benchmark technique configurations (vsync off, warm-up, measured run) and write JSON/CSV"
DESCRIPTION = """Benchmark the scene with configurations of its techniques: by default the thesis' four
regimes of displacement, lighting, shadows and normal maps; `--configs all` times every subset of
those four, `--configs future` adds each technique measured on top of them (the registry's added
techniques, users' included: --configs in --help lists them) one at a time and all together, and a list may combine any techniques but text.

Per configuration: programs are compiled and assets uploaded first, then a warm-up (default 1 s,
at least one frame), then a measured run of --duration seconds or --frames frames while the
camera orbits (in real time by default, or --orbit-step seconds per frame). Vsync is off and the
text overlay is off. On a software rasterizer (llvmpipe) passes are timed with the CPU clock
around glFinish ("cpu-finish"); on hardware with GPU timer queries read without stalling
("gpu-timer"). Results: a table on stdout, --out JSON (schema tessera.bench/2), --csv.

--repeat N measures the whole configuration list N times, each round starting one configuration
later, and reports per configuration the median of the rounds' median frame times with a
distribution-free (order-statistic) confidence interval and the rounds' CV; warning lines follow
when the rounds scatter (CV > 5 %) or the machine was busy. `tessera compare` tells two such
runs apart.

  tessera bench --configs seed --duration 2 --size 640x360 --out r.json
  tessera bench --configs seed --repeat 6 --frames 60 --orbit-step 0.05 --out r.json
  tessera bench --configs all --out all.json --csv all.csv
  tessera bench --configs base,displacement+lighting --frames 300 --orbit-step 0.02
"""


def _seconds(text: str, *, allow_zero: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, not {text!r}") from None
    if not (value >= 0 if allow_zero else value > 0) or value == float("inf"):  # NaN fails both
        raise argparse.ArgumentTypeError(f"must be a {'non-negative' if allow_zero else 'positive'} "
                                         f"number of seconds, not {text!r}")
    return value


def _positive_float(text: str) -> float:
    return _seconds(text, allow_zero=False)


def _non_negative_float(text: str) -> float:
    return _seconds(text, allow_zero=True)


def _positive_int(text: str, unit: str = "frames") -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"must be a whole number of {unit} >= 1, not {text!r}")
    return int(text)


def _positive_rounds(text: str) -> int:
    return _positive_int(text, "rounds")


def add_arguments(parser) -> None:
    add_render_arguments(parser)
    for action in parser._actions:  # the techniques come from --configs here
        if action.dest == "techniques":
            action.help = argparse.SUPPRESS
    from tessera.bench.matrix import all_configs, future_configs, seed_configs
    from tessera.passes import registry

    added = registry.added_techniques()
    parser.add_argument("--configs", default="seed", metavar="LIST",
                        help=f"seed (the thesis' {len(seed_configs())} regimes, default), all (the {len(all_configs())} "
                             f"subsets of its four techniques), future (the {len(future_configs())} configurations "
                             f"adding {', '.join(added)}), or a list such as "
                             f"base,displacement+lighting,lighting+{added[0] if added else 'shadows'}")
    parser.add_argument("--duration", type=_positive_float, default=10.0, metavar="S",
                        help="measured seconds per configuration (default 10)")
    parser.add_argument("--frames", type=_positive_int, default=None, metavar="N",
                        help="measure N frames per configuration instead of --duration")
    parser.add_argument("--warmup", type=_non_negative_float, default=1.0, metavar="S",
                        help="warm-up seconds per configuration before measuring (default 1; at least one frame)")
    parser.add_argument("--repeat", type=_positive_rounds, default=1, metavar="N",
                        help="measure the whole configuration list N times, rotating its order each round, and "
                             "report each configuration's median with a 95 %% CI and CV (default 1; 6+ for a full "
                             "95 %% interval); with --quality: timing rounds over the LOD settings")
    parser.add_argument("--orbit-step", type=_positive_float, default=None, metavar="S",
                        help="advance the camera orbit S seconds per frame (default: with wall time, as the thesis)")
    parser.add_argument("--timing", choices=("auto", "cpu-finish", "gpu-timer"), default="auto",
                        help="auto (default): cpu-finish on software rasterizers, gpu-timer on hardware")
    parser.add_argument("--window", action="store_true", help="measure in a window (needs a display) instead of headless")
    parser.add_argument("--out", metavar="FILE.json", help="write the results as JSON (schema tessera.bench/2)")
    parser.add_argument("--csv", metavar="FILE.csv", help="write one CSV row per configuration")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.add_argument("--quality", action="store_true",
                        help="instead of timing configurations: PSNR/SSIM against a sub-pixel ground truth and the "
                             "frame time of each LOD setting (schema tessera.quality/1)")
    parser.add_argument("--lods", default=None, metavar="LIST",
                        help="with --quality: comma-separated LOD settings, auto among them (measured as what it picks on this device; default seed, parallax, parallax:2, screen:2..32, fixed:4, fixed:16)")
    parser.add_argument("--views", type=_positive_int, default=8, metavar="N",
                        help="with --quality: camera positions along the orbit (default 8)")
    parser.add_argument("--lod-table", default=None, metavar="FILE.json",
                        help="with --quality: put what `--lod auto` should pick on this device class into FILE.json "
                             "(the best PSNR within 1.3x the cheapest marched setting's frame time; the shipped table "
                             "is src/tessera/passes/lod_table.json)")
    parser.add_argument("--soak", type=_positive_float, default=None, metavar="SECONDS",
                        help="instead of timing: orbit SECONDS with techniques toggled and the target resized "
                             "periodically, and report memory, GL object counts and KHR_debug counts (schema tessera.soak/1)")


def run(args) -> int:
    from tessera.bench.matrix import parse_configs
    from tessera.bench.runner import BenchPlan
    from tessera.errors import TesseraError

    if args.techniques != "all":
        raise TesseraError("--techniques", "tessera bench chooses techniques per configuration; use --configs")
    if args.soak is not None:
        return run_soak(args)
    if args.quality:
        return run_quality_command(args)
    configs = parse_configs(args.configs)
    for path in (args.out, args.csv):
        _check_writable(path)
    plan = BenchPlan(configs, duration_s=None if args.frames else args.duration, frames=args.frames,
                     warmup_s=args.warmup, orbit_step_s=args.orbit_step, repeat=args.repeat)
    document = measure(args, plan)
    _write_outputs(args, document)
    _print_table(document)
    _print_warnings(document)
    if document["settings"].get("repeat_requested"):
        import sys

        print(f"tessera: interrupted after {document['settings']['repeat']} of {args.repeat} rounds; "
              "the complete rounds were kept" + (" and written" if args.out or args.csv else ""), file=sys.stderr)
        return 130
    errors = document["gl_debug"]["errors"]
    if errors:
        raise TesseraError("OpenGL", f"{errors} KHR_debug error(s) during the benchmark; the numbers are suspect"
                           + (" (results written)" if args.out or args.csv else ""))
    return 0


def run_quality_command(args) -> int:
    from tessera.bench.quality import DEFAULT_LODS, QualityPlan, run_quality
    from tessera.bench.schema import dumps
    from tessera.errors import TesseraError
    from tessera.io import write_text

    _check_writable(args.out)
    if args.lod_table:
        _check_writable(args.lod_table)
    lods = tuple(x.strip() for x in args.lods.split(",") if x.strip()) if args.lods else DEFAULT_LODS
    plan = QualityPlan(lods=lods, views=args.views, rounds=args.repeat)
    document = run_quality(args, plan, progress=None if args.quiet else _print_progress)
    if args.out:
        write_text(args.out, dumps(document))
    _print_quality_table(document)
    if args.lod_table:
        from pathlib import Path

        from tessera.passes.lod_choice import write_row

        klass, row = write_row(Path(args.lod_table), document)
        print(f"lod table {args.lod_table}: auto picks {row['lod']} on {klass} "
              f"({row['size'][0]}x{row['size'][1]}, {row['timing']}, {row['rule']})")
    if document["gl_debug"]["errors"]:
        raise TesseraError("OpenGL", f"{document['gl_debug']['errors']} KHR_debug error(s) during the quality run")
    return 0


def _print_progress(phase: str, fraction: float) -> None:
    import sys

    print(f"quality: {phase} ({fraction:.0%})", file=sys.stderr, flush=True)


def _print_quality_table(document: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    from tessera.bench.quality import lod_label
    from tessera.bench.stability import interval_text

    device, settings = document["device"], document["settings"]
    table = Table(title=f"LOD quality vs cost on {device['renderer']}, {settings['size'][0]}x{settings['size'][1]}, "
                        f"{settings['views']} views, frame time by {settings['timing']} "
                        f"(truth: {settings['truth']['lod']} on {4 ** settings['truth']['mesh_subdivision']}x subdivided meshes)")
    for column in ("lod", "PSNR dB", "SSIM", "primitives", "frame ms mean", "95% CI", "p50", "p95"):
        table.add_column(column, justify="right")
    for r in document["results"]:
        ms, across = r["frame_ms"], r["across_rounds"]
        table.add_row(lod_label(r), f"{r['psnr_db']:.2f}", f"{r['ssim']:.4f}", str(r["primitives"]),
                      f"{across['median_ms']:.1f}", interval_text(across["ci_low_ms"], across["ci_high_ms"], across["ci_level"], 1),
                      f"{ms['p50']:.1f}", f"{ms['p95']:.1f}")
    table.caption = ("frame ms mean: median over the rounds of each round's mean frame time; 95% CI: its distribution-free "
                     "interval (real confidence in brackets below 6 rounds; none for one round: --repeat N); p50, p95 pool "
                     "every round's frames")
    Console(width=max(160, Console().width)).print(table)  # never wrap the numbers (see _print_table)


def _check_writable(path: str | None) -> None:
    """Refuse a bad output path before a long run, not after it (optional outputs may be None)."""
    from tessera.io import check_writable

    if path:
        check_writable(path)

def measure(args, plan, *, progress: bool | None = None) -> dict:
    """Run the plan on a fresh context (headless or a window) and return the result document."""
    from tessera import __version__
    from tessera.bench.device import CpuUsage, device_info
    from tessera.bench.runner import Hooks, run_benchmark
    from tessera.bench.schema import build_document
    from tessera.bench.stability import warnings
    from tessera.commands.args import print_notes, scene_from_args, settings_from_args
    from tessera.gl.timing import choose_timer
    from tessera.gpu_materials import chosen_texture_filter
    from tessera.passes.lighting import dispatch_notes
    from tessera.renderer import Renderer

    base_settings = settings_from_args(args)
    scene = scene_from_args(args)
    surface = _Surface.open(args, base_settings.msaa, srgb=scene.color_pipeline == "linear")
    glcontext = surface.glcontext
    renderer = timer = None
    try:
        first = plan.configs[0].techniques
        renderer = Renderer(glcontext, scene, base_settings.with_changes(techniques=first))  # compiles + uploads
        print_notes(dispatch_notes(base_settings))
        timer = choose_timer(glcontext, args.timing)

        def apply_config(config):
            renderer.settings = base_settings.with_changes(techniques=config.techniques)  # compiles what is new

        def draw(t):
            renderer.render(surface.fbo, surface.size, t, timer=timer)
            glcontext.ctx.error  # noqa: B018 - clears GL's error flag (KHR_debug counted it), else moderngl raises on it later

        for config in plan.configs:  # compile every configuration's programs now: a broken one fails
            apply_config(config)     # before minutes of measuring, and no compile lands in a timing

        show = (not args.quiet) if progress is None else progress
        with _ProgressBar(plan, enabled=show) as bar:
            hooks = Hooks(apply_config=apply_config, draw=draw, present=surface.present,
                          debug_counts=glcontext.debug.counts, progress=bar.update)
            usage_start = CpuUsage.now()
            results = run_benchmark(plan, hooks, timer)
            busy = CpuUsage.now().busy_since(usage_start)
        lod = base_settings.lod_policy(glcontext.caps.renderer, glcontext.caps.software)  # `auto` resolved here
        settings = {
            "size": list(surface.size), "duration_s": plan.duration_s, "frames": plan.frames,
            "warmup_s": plan.warmup_s, "vsync": False, "lod": str(lod), "lod_chosen_by": lod.chosen_by or None,
            "shadow_lod": base_settings.shadow_lod or "camera", "shadow_casters": base_settings.shadow_casters,
            "relief_shadows": base_settings.relief_shadows,
            "normals": base_settings.normals, "msaa": surface.samples, "view": base_settings.view,
            "dispatch": base_settings.dispatch,
            "texture_filter": chosen_texture_filter(base_settings.texture_filter, glcontext.caps.software),
            "texture_filter_setting": base_settings.texture_filter, "shadow_map_size": base_settings.shadow_map_size, "pcf": base_settings.pcf,
            "shadow_cache": base_settings.shadow_cache, "timing": timer.method,
            "window": bool(args.window), "orbit": plan.orbit, "scene": args.scene or "default",
            "configs": [c.name for c in plan.configs], "repeat": len(results[0]["rounds"]), "round_order": "rotated",
        }
        if settings["repeat"] < plan.repeat:
            settings["repeat_requested"] = plan.repeat
        device = device_info(glcontext.caps, glcontext.kind)
        device["busy"] = busy
        if busy["load_average_start"] is not None:  # read now it would include the benchmark itself
            device["load_average"] = busy["load_average_start"]
        document = build_document(tessera_version=__version__,
                                  created=datetime.now(timezone.utc).isoformat(timespec="seconds"),
                                  device=device, settings=settings, results=results, gl_debug=glcontext.debug.counts())
        document["warnings"] = warnings(document)
        if settings["repeat"] < plan.repeat:
            document["warnings"].insert(0, f"interrupted: {settings['repeat']} of {plan.repeat} rounds complete; "
                                           "the partial round was dropped")
        return document
    finally:
        if timer is not None:
            timer.release()
        if renderer is not None:
            renderer.release()
        surface.close()


def run_soak(args) -> int:
    """`--soak`: headless; JSON to --out; exit 2 when KHR_debug reported errors."""
    from tessera import __version__
    from tessera.bench.device import device_info
    from tessera.bench.schema import dumps
    from tessera.bench.soak import SOAK_SCHEMA, SOAK_TECHNIQUES, Soak, SoakPlan
    from tessera.commands.args import scene_from_args, settings_from_args
    from tessera.errors import TesseraError
    from tessera.gl.context import create_headless
    from tessera.gl.targets import OffscreenTarget
    from tessera.gl.timing import choose_timer
    from tessera.io import write_text
    from tessera.renderer import Renderer

    if args.window:
        raise TesseraError("--soak", "the soak runs headless (it resizes an offscreen target); drop --window")
    _check_writable(args.out)
    base_settings = settings_from_args(args)
    scene = scene_from_args(args)
    plan = SoakPlan(args.soak, tuple(args.size))
    glcontext = create_headless(debug=True)
    renderer = soak = timer = None
    try:
        renderer = Renderer(glcontext, scene, base_settings)
        timer = choose_timer(glcontext, args.timing)
        soak = Soak(plan, renderer, base_settings, lambda size: OffscreenTarget(glcontext.ctx, size, base_settings.msaa,
                                                                                  name="soak", srgb=renderer.output_srgb),
                    glcontext, timer)
        result = soak.run()
        document = {"schema": SOAK_SCHEMA, "tessera_version": __version__,
                    "created": datetime.now(timezone.utc).isoformat(timespec="seconds"),
                    "device": device_info(glcontext.caps, glcontext.kind),
                    "settings": {"size": list(plan.size), "seconds": plan.seconds, "toggle_every_s": plan.toggle_every_s,
                                 "resize_every_s": plan.resize_every_s, "sizes": [list(s) for s in plan.sizes()],
                                 "lod": base_settings.lod, "msaa": base_settings.msaa, "timing": timer.method,
                                 "technique_cycle": [sorted(t) for t in SOAK_TECHNIQUES]},
                    **result}
    finally:
        if soak is not None:
            soak.release()
        if timer is not None:
            timer.release()
        if renderer is not None:
            renderer.release()
        glcontext.release()
    if args.out:
        write_text(args.out, dumps(document))
    start, end = document["gl_objects"]["start"], document["gl_objects"]["end"]
    grown = {k: end[k] - start[k] for k in start if end[k] != start[k]}
    print(f"soak: {document['frames']} frames in {document['duration_s']:.1f} s, {document['toggles']} toggles, "
          f"{document['resizes']} resizes; RSS {document['rss_start_mib']:.1f} -> {document['rss_end_mib']:.1f} MiB "
          f"(max {document['rss_max_mib']:.1f}); GL objects {'unchanged' if not grown else grown}; "
          f"KHR_debug errors {document['gl_debug']['errors']}, warnings {document['gl_debug']['warnings']}")
    if document["gl_debug"]["errors"]:
        raise TesseraError("OpenGL", f"{document['gl_debug']['errors']} KHR_debug error(s) during the soak")
    return 0


class _Surface:
    """Where frames go: an offscreen target on a headless context, or a window's back buffer."""

    def __init__(self, glcontext, fbo, size, samples, present, close):
        self.glcontext, self.fbo, self.size, self.samples = glcontext, fbo, tuple(size), samples
        self.present, self._close = present, close

    @classmethod
    def open(cls, args, msaa: int, srgb: bool = False) -> "_Surface":
        """`srgb`: the scene's linear colour pipeline encodes its image (a window's default
        framebuffer is not sRGB here, so it shows darker there; the work is the same)."""
        if args.window:
            return cls._window(args, msaa)
        from tessera.gl.context import create_headless
        from tessera.gl.targets import OffscreenTarget

        glcontext = create_headless(debug=True)
        target = OffscreenTarget(glcontext.ctx, args.size, msaa, name="bench", srgb=srgb)

        def close():
            glcontext.ctx.detect_framebuffer(0).use()  # moderngl must not keep the released target bound
            target.release()
            glcontext.release()

        return cls(glcontext, target.fbo, target.size, target.samples_used, lambda: None, close)

    @classmethod
    def _window(cls, args, msaa: int) -> "_Surface":
        from tessera.errors import TesseraError
        from tessera.gl.window import Window

        window = Window(args.size[0], args.size[1], "tessera bench", msaa=msaa, vsync=False)
        ctx = window.context.ctx

        def present():
            window.swap_and_poll()
            if window.should_close():
                raise TesseraError("bench", "the window was closed before the benchmark finished")

        from tessera.gl.targets import samples_of

        size = window.framebuffer_size()  # may differ from --size on HiDPI screens or tiling WMs
        return cls(window.context, ctx.screen, size, samples_of(ctx, ctx.screen), present, window.close)

    def close(self) -> None:
        self._close()


class _ProgressBar:
    """A rich progress bar on stderr: configuration, phase, and the time left."""

    def __init__(self, plan, enabled: bool):
        self.plan = plan
        self.enabled = enabled
        self.progress = None
        per_config = plan.warmup_s + (plan.duration_s or 0.0)
        self.timed = plan.frames is None  # with --frames the total time is unknown up front
        self.per_config = per_config if self.timed else 1.0

    def __enter__(self):
        if self.enabled:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.progress = Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                                     TimeRemainingColumn(), console=Console(stderr=True), transient=True)
            self.progress.__enter__()
            self.task = self.progress.add_task("starting", total=self.per_config * self.plan.steps)
        return self

    def update(self, step, config, phase, fraction) -> None:
        if self.progress is None:
            return
        if self.timed:
            warm = self.plan.warmup_s
            done = warm * fraction if phase == "warm-up" else warm + self.plan.duration_s * fraction
        else:
            done = 0.0 if phase == "warm-up" else fraction
        rounds = self.plan.repeat
        where = f"round {step // len(self.plan.configs) + 1}/{rounds} " if rounds > 1 else ""
        description = f"[{step + 1}/{self.plan.steps}] {where}{config.name} ({phase})"
        self.progress.update(self.task, completed=step * self.per_config + done, description=description)

    def __exit__(self, *exc):
        if self.progress is not None:
            self.progress.__exit__(*exc)
        return False


def _write_outputs(args, document: dict) -> None:
    from tessera.bench.schema import dumps, to_csv, validate_bench_json
    from tessera.io import write_text

    validate_bench_json(document, "benchmark result")  # what we write, others can read
    if args.out:
        write_text(args.out, dumps(document))
    if args.csv:
        write_text(args.csv, to_csv(document))


TIMING_EXPLAINED = {
    "cpu-finish": "CPU clock around glFinish per pass (software rasterizer: timer queries miss vertex/tessellation work)",
    "gpu-timer": "GPU timer queries per pass, read frames later without stalling",
}


def _print_table(document: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    from tessera.bench.stability import interval_text

    settings, device = document["settings"], document["device"]
    run = f"{settings['frames']} frames" if settings["frames"] else f"{settings['duration_s']:g} s"
    repeat = settings.get("repeat", 1)
    rounds = f"{repeat} rounds (order rotated each round) x " if repeat > 1 else ""
    title = (f"{device['renderer']} — {'x'.join(map(str, settings['size']))}, {rounds}{run} per configuration after "
             f"{settings['warmup_s']:g} s warm-up, vsync off, LOD {settings['lod']}, MSAA {settings['msaa']}, "
             f"{settings.get('dispatch', 'variants')} dispatch, "
             f"{'window' if settings['window'] else 'headless'}")
    table = Table(title=title, caption=f"times in ms; timing: {settings['timing']} = {TIMING_EXPLAINED[settings['timing']]}; "
                                       f"{ROUNDS_EXPLAINED if repeat > 1 else ONE_ROUND_EXPLAINED}; "
                                       "host = frame time not spent waiting for the GPU; prims = primitives per frame, main pass")
    for header in ("config", "frames", "FPS", "1% low", "p50", "95% CI", "CV", "p95", "p99", "shadow", "main", "overlay",
                   "prims", "×base", "host"):
        table.add_column(header, justify="left" if header == "config" else "right", no_wrap=True)
    for r in document["results"]:
        f, p, across = r["frame_ms"], r["passes_ms"], r["across_rounds"]
        cost = "—" if r["relative_cost"] is None else f"{r['relative_cost']:.2f}"
        table.add_row(r["config"], str(r["frames"]), f"{r['fps']:.1f}", f"{r['low1_fps']:.1f}", f"{across['median_ms']:.2f}",
                      interval_text(across["ci_low_ms"], across["ci_high_ms"], across["ci_level"]), "—" if across["cv"] is None else f"{across['cv']:.1%}",
                      f"{f['p95']:.2f}", f"{f['p99']:.2f}", f"{p['shadow']:.2f}", f"{p['main']:.2f}",
                      f"{p['overlay']:.2f}", f"{r['primitives']:,}", cost, f"{r['host_ms']:.2f}")
    # Never squeeze the numbers into an 80-column terminal or pipe: a wrapped line beats "34…".
    Console(width=max(200, Console().width)).print(table)


ROUNDS_EXPLAINED = ("p50 = median of the rounds' median frame times; 95% CI = distribution-free order-statistic "
                    "interval of that median (its real confidence in brackets where the rounds are too few for 95%: "
                    "5 rounds give min..max at 93.8%); CV = std/mean of the rounds' medians; the other columns pool "
                    "every round's frames")
ONE_ROUND_EXPLAINED = "one round: no CI or CV (use --repeat 6 for a 95% CI)"


def _print_warnings(document: dict) -> None:
    for line in document["warnings"]:
        print(f"warning: {line}")
    busy = document["device"].get("busy") or {}
    if busy.get("other_cpu_share") is not None:
        load = busy.get("load_average_start")
        print(f"machine during the run: other processes {busy['other_cpu_share']:.1%} of {busy['cpus']} CPUs' time"
              + (f", load average {load[0]:g} at the start" if load else "")
              + (f", CPU governor {document['device']['cpu_governor']}" if document["device"].get("cpu_governor") else ""))
