"""`tessera bench` end to end on the real Renderer (llvmpipe), kept tiny: 160x90, a few frames.

Run in a subprocess: the command makes and releases its own GL context, which must not
disturb the session context the other GL tests share."""

import csv
import json
import subprocess
import sys

import pytest

from tessera.passes.registry import thesis_techniques
from tessera.bench.schema import FRAME_MS_KEYS, PASS_NAMES, validate_bench_json

FRAMES = 3
ROUNDS = 2
CONFIGS = "base,displacement+lighting,lighting+shadows"


def bench(*extra, timeout=240):
    return subprocess.run([sys.executable, "-m", "tessera", "bench", "--size", "160x90", "--warmup", "0",
                           "--quiet", *extra], capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bench")
    out, table = folder / "r.json", folder / "r.csv"
    # Shadow maps redrawn every frame (the thesis' measurement), so the shadow pass shows.
    done = bench("--configs", CONFIGS, "--frames", str(FRAMES), "--lod", "fixed:4", "--msaa", "0", "--no-shadow-cache",
                 "--repeat", str(ROUNDS), "--out", str(out), "--csv", str(table))
    assert done.returncode == 0, done.stderr
    return json.loads(out.read_text()), list(csv.DictReader(table.open())), done.stdout


def test_json_is_valid_and_every_field_is_filled(run):
    document, _, _ = run
    validate_bench_json(document, "r.json")
    assert document["settings"]["timing"] == "cpu-finish"  # llvmpipe: CPU clock around glFinish
    assert document["settings"]["vsync"] is False and document["settings"]["size"] == [160, 90]
    assert document["settings"]["shadow_cache"] is False
    assert document["settings"]["frames"] == FRAMES and document["settings"]["duration_s"] is None
    assert document["device"]["software"] is True and "llvmpipe" in document["device"]["renderer"]
    assert document["gl_debug"]["errors"] == 0
    assert [r["config"] for r in document["results"]] == CONFIGS.split(",")
    assert document["settings"]["repeat"] == ROUNDS and document["schema"] == "tessera.bench/2"
    busy = document["device"]["busy"]
    assert busy["own_cpu_s"] > 0 and busy["other_cpu_share"] is not None and busy["cpus"] >= 1
    assert "llvmpipe" in document["device"]["driver"]
    for result in document["results"]:
        assert result["frames"] == FRAMES * ROUNDS and result["timing"] == "cpu-finish"
        assert [r["frames"] for r in result["rounds"]] == [FRAMES] * ROUNDS
        p50s = sorted(r["frame_ms"]["p50"] for r in result["rounds"])
        across = result["across_rounds"]
        assert (across["ci_low_ms"], across["ci_high_ms"]) == (p50s[0], p50s[-1]) and across["ci_level"] == 0.5
        assert all(result["frame_ms"][k] > 0 for k in FRAME_MS_KEYS if k != "std")
        assert set(result["passes_ms"]) >= set(PASS_NAMES)
        assert result["passes_ms"]["main"] > 0 and result["primitives"] > 0
        assert result["relative_cost"] is not None and result["gl_debug"]["errors"] == 0
        assert 0 <= result["host_ms"] <= result["frame_ms"]["mean"]
        # fps and the frame times come from the same clock
        assert result["fps"] == pytest.approx(1000.0 / result["frame_ms"]["mean"], rel=1e-6)


def test_techniques_show_in_the_measurements(run):
    results = {r["config"]: r for r in run[0]["results"]}
    assert results["base"]["relative_cost"] == 1.0
    # fixed:4 tessellation turns each displaced triangle into 16; only displaced materials are
    # tessellated and culled patches emit nothing, so the whole scene grows less than that.
    assert results["displacement+lighting"]["primitives"] > 1.5 * results["base"]["primitives"]
    assert results["lighting+shadows"]["passes_ms"]["shadow"] > 10 * results["base"]["passes_ms"]["shadow"]
    assert results["lighting+shadows"]["primitives_by_pass"]["shadow"] > 0


def test_csv_and_table_carry_the_same_results(run):
    document, rows, stdout = run
    assert [row["config"] for row in rows] == CONFIGS.split(",")
    for row, result in zip(rows, document["results"]):
        assert float(row["fps"]) == pytest.approx(result["fps"], rel=1e-4)
        assert row["config"] in stdout
    assert "cpu-finish" in stdout and document["device"]["renderer"] in stdout
    assert "95% CI" in stdout and "(50.0%)" in stdout  # two rounds: min..max is a 50 % interval, and says so
    assert "machine during the run: other processes" in stdout
    for line in document["warnings"]:
        assert f"warning: {line}" in stdout


def test_bench_matrix_uses_the_renderer_registry():
    from tessera.passes.registry import names

    assert set(thesis_techniques()) <= set(names()) and "text" not in thesis_techniques()
    assert len(thesis_techniques()) == 4


def test_quality_rounds_give_each_setting_a_frame_time_interval(tmp_path):
    from tessera.report.data import QUALITY, Series
    from tessera.report.quality import quality_chart, validate_quality_json

    out = tmp_path / "q.json"
    done = bench("--quality", "--repeat", "3", "--size", "64x36", "--views", "1", "--lods", "parallax,fixed:4",
                 "--out", str(out))
    assert done.returncode == 0, done.stderr
    document = validate_quality_json(json.loads(out.read_text()), out)
    assert document["settings"]["rounds"] == 3
    for result in document["results"]:
        rounds = result["rounds"]
        assert [r["round"] for r in rounds] == [0, 1, 2] and all(r["frames"] == 2 for r in rounds)  # 1 view x 2 timed
        assert sorted(r["position"] for r in rounds) == [0, 0, 1] or sorted(r["position"] for r in rounds) == [0, 1, 1]
        means = sorted(r["frame_ms"]["mean"] for r in rounds)
        across = result["across_rounds"]
        assert across["statistic"] == "mean" and (across["ci_low_ms"], across["ci_high_ms"]) == (means[0], means[-1])
        assert result["frames"] == 6 and result["psnr_db"] > 0
    rows = quality_chart([Series("llvmpipe", out, document, QUALITY)]).rows
    assert all(row[6].endswith("(75.0%)") for row in rows)  # min..max of 3 rounds, its real confidence said
    assert "95% CI" in done.stdout


def test_quality_measures_auto_as_the_setting_it_picks_and_never_tables_it(gl, tmp_path):
    """`--lods auto,...`: the default measured as what the shipped table picks here (the same
    image, so the same PSNR, as that setting named outright), labelled with its choice, and
    left out of the choice a --lod-table run makes (it would pick itself)."""
    from tessera.passes.lod_choice import best_setting, choose

    picked = choose(gl.caps.renderer, gl.caps.software).lod  # the bench's process sees the same renderer
    out = tmp_path / "q.json"
    done = bench("--quality", "--size", "64x36", "--views", "1", "--lods", f"auto,{picked},fixed:4", "--out", str(out))
    assert done.returncode == 0, done.stderr
    results = {r["lod"]: r for r in json.loads(out.read_text())["results"]}
    assert results["auto"]["auto_chose"] == picked
    assert results["auto"]["psnr_db"] == results[picked]["psnr_db"]
    assert f"auto ({picked})" in done.stdout
    assert best_setting([{**results["auto"], "psnr_db": 99.0}, results["fixed:4"]]) == "fixed:4"
