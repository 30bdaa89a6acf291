"""The two halves of benchmarks/scale-run.sh's report.

    python benchmarks/scale_summary.py import MODEL   # import times of a model file
    python benchmarks/scale_summary.py frames OUT_DIR # medians of the bench rounds there

`import`: five loads of MODEL in this process (parse, attributes completed, validated:
tessera.assets.models.load_model), then the scene built from it and uploaded to a headless GL
context (open_scene + GpuScene), each timed with the wall clock; the first load is also shown
on its own (cold caches). `frames`: per scene file and configuration, the median over the
rounds of each round's median frame time, the primitives the main pass drew, and how many
triangles a frame drew per millisecond.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path


def import_times(model: Path) -> None:
    from tessera.assets.model_scene import open_scene
    from tessera.assets.models import load_model
    from tessera.gl.context import create_headless
    from tessera.gpu_scene import GpuScene

    loads = []
    for _ in range(5):
        start = time.perf_counter()
        mesh = load_model(model)
        loads.append(time.perf_counter() - start)
    context = create_headless()
    uploads = []
    for _ in range(3):
        start = time.perf_counter()
        scene = open_scene(model)
        gpu = GpuScene(context, scene)
        context.ctx.finish()
        uploads.append(time.perf_counter() - start)
        gpu.release()
    shared = mesh.shared.mesh.triangle_count if mesh.shared is not None else mesh.triangle_count
    print(f"{model.name}: {mesh.triangle_count} triangles ({shared} uploaded), {len(mesh.submeshes)} submeshes, "
          f"{len(mesh.materials)} materials; renderer {context.caps.renderer}")
    print(f"load_model: first {loads[0] * 1000:.0f} ms, median of 5 {statistics.median(loads) * 1000:.0f} ms "
          f"(min {min(loads) * 1000:.0f})")
    print(f"open_scene + GPU upload: median of 3 {statistics.median(uploads) * 1000:.0f} ms "
          f"(min {min(uploads) * 1000:.0f})")
    context.release()


def frame_medians(folder: Path) -> None:
    runs: dict[tuple[str, str], list[tuple[float, int]]] = {}
    device = ""
    for path in sorted(folder.glob("*-round*.json")):
        scene = path.stem.rsplit("-round", 1)[0]
        document = json.loads(path.read_text())
        device = document.get("device", {}).get("renderer", device)
        for result in document["results"]:
            runs.setdefault((scene, result["config"]), []).append((result["frame_ms"]["p50"], result["primitives"]))
    print(f"renderer: {device}; frame time: median over rounds of each round's median (cpu-finish)")
    print(f"{'scene':<14} {'config':<34} {'rounds':>6} {'frame ms':>9} {'main prims':>11} {'prims/ms':>9}")
    for (scene, config), values in sorted(runs.items()):
        frame = statistics.median(v[0] for v in values)
        prims = int(statistics.median(v[1] for v in values))
        print(f"{scene:<14} {config:<34} {len(values):>6} {frame:>9.1f} {prims:>11,} {prims / frame:>9.0f}")


if __name__ == "__main__":
    if len(sys.argv) != 3 or sys.argv[1] not in ("import", "frames"):
        print("usage: scale_summary.py import MODEL | frames OUT_DIR", file=sys.stderr)
        sys.exit(2)
    (import_times if sys.argv[1] == "import" else frame_medians)(Path(sys.argv[2]))
