"""benchmarks/gpu-run.sh, checked on llvmpipe at a tiny size (the same script a GPU machine runs at
1920x1080): every step ends ok, gpu-timer really is forced for its run, the timing methods are
compared side by side, and everything lands in the one folder it was given."""

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent.parent
SCRIPT = REPO / "benchmarks" / "gpu-run.sh"
QUICK = {"GPU_RUN_SIZE": "96x54", "GPU_RUN_QUALITY_SIZE": "64x36", "GPU_RUN_FRAMES": "4", "GPU_RUN_REPEAT": "2",
         "GPU_RUN_WARMUP": "0", "GPU_RUN_VIEWS": "1", "GPU_RUN_LODS": "parallax", "GPU_RUN_TESTS": "none"}


def gpu_run(folder: Path):
    bindir = Path(sys.executable).parent
    env = {**os.environ, **QUICK, "TESSERA": str(bindir / "tessera"), "PYTHON": sys.executable}
    return subprocess.run(["bash", str(SCRIPT), str(folder)], capture_output=True, text=True, env=env, timeout=300)


def test_quick_gpu_run_on_llvmpipe_fills_one_folder(tmp_path):
    folder = tmp_path / "run"
    done = gpu_run(folder)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr
    info = json.loads((folder / "info.json").read_text())
    assert info["driver"] and info["renderer"] in done.stdout  # `tessera info --json` is printed
    for timing in ("gpu-timer", "cpu-finish"):
        document = json.loads((folder / f"seed-{timing}.json").read_text())
        assert document["settings"]["timing"] == timing and document["settings"]["repeat"] == 2
        assert {r["timing"] for r in document["results"]} == {timing}
        assert (folder / f"seed-{timing}.csv").is_file()
    side = (folder / "timing-side-by-side.txt").read_text()
    assert "frame ms [gpu-timer]" in side and "main [cpu-finish]" in side and "displacement+lighting+shadows+normalmap" in side
    assert "per configuration:" in (folder / "compare-timing.txt").read_text()
    assert json.loads((folder / "quality-64x36.json").read_text())["schema"] == "tessera.quality/1"
    assert (folder / "report.html").is_file() and len(list((folder / "figures").glob("*.png"))) == 6
    summary = (folder / "summary.txt").read_text().splitlines()
    assert [line.split()[0] for line in summary[:-1]] == ["info", "seed-gpu-timer", "seed-cpu-finish", "compare-timing",
                                                         "timing-side-by-side", "quality-64x36", "report"]
    assert all(line.split()[1] == "ok" for line in summary[:-1]) and "within the 480s budget" in summary[-1]


def test_gpu_run_never_writes_into_a_folder_with_results(tmp_path):
    folder = tmp_path / "taken"
    folder.mkdir()
    (folder / "seed-gpu-timer.json").write_text("{}")
    done = gpu_run(folder)
    assert done.returncode == 2 and "exists and is not empty" in done.stderr
    assert (folder / "seed-gpu-timer.json").read_text() == "{}"
