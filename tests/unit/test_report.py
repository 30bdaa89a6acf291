"""`tessera report`: charts and tables from result files, refusals of foreign input."""

import base64
import json
import io
import re

import pytest
from PIL import Image

from tessera.bench.schema import dumps
from tessera.cli import main
from tessera.report.charts import all_charts
from tessera.report.data import load_series, short_name

from test_bench_schema import sample_document

CHART_SLUGS = ["fps", "frames", "frame-times", "passes", "relative-cost"]


@pytest.fixture
def two_devices(tmp_path):
    llvmpipe = sample_document(("base", "lighting", "displacement+lighting+shadows+normalmap"))
    nvidia = sample_document(("base", "lighting"), renderer="NVIDIA GeForce RTX 3080/PCIe/SSE2")
    nvidia["settings"]["timing"] = "gpu-timer"
    nvidia["results"][1]["fps"] = 1234.5
    paths = [tmp_path / "llvmpipe.json", tmp_path / "nvidia.json"]
    for path, document in zip(paths, (llvmpipe, nvidia)):
        path.write_text(dumps(document))
    return paths


def test_report_writes_html_with_embedded_charts_and_pngs(two_devices, tmp_path, capsys):
    out, png_dir = tmp_path / "report.html", tmp_path / "figures" / "bench"
    assert main(["report", *map(str, two_devices), "-o", str(out), "--png", str(png_dir)]) == 0
    html = out.read_text()
    images = re.findall(r'<img alt="[^"]*" src="data:image/png;base64,([A-Za-z0-9+/=]+)">', html)
    assert len(images) == len(CHART_SLUGS)
    for data in images:
        image = Image.open(io.BytesIO(base64.b64decode(data)))
        assert image.format == "PNG" and image.size[0] >= 800
    assert sorted(p.name for p in png_dir.iterdir()) == sorted(f"{s}.png" for s in CHART_SLUGS)
    assert "http" not in html.replace("http-equiv", "")  # self-contained: no external resources
    assert "<script" not in html
    for slug in CHART_SLUGS:
        assert f'<table id="{slug}-table">' in html
    assert "1,234.5" in html  # the numbers under the chart are the file's numbers
    assert "NVIDIA GeForce RTX 3080/PCIe/SSE2" in html and "llvmpipe (LLVM 15.0.6, 256 bits)" in html
    assert "wrote" in capsys.readouterr().out


def test_tables_list_each_configuration_per_device(two_devices):
    series = load_series(two_devices)
    charts = {c.slug: c for c in all_charts(series)}
    fps_rows = charts["fps"].rows
    assert [(r[0], r[1].split()[0]) for r in fps_rows] == [
        ("base", "llvmpipe"), ("base", "NVIDIA"), ("lighting", "llvmpipe"), ("lighting", "NVIDIA"),
        ("displacement+lighting+shadows+normalmap", "llvmpipe")]
    assert charts["frame-times"].headers[2:6] == ["p50 ms", "p50 95 % CI", "p95 ms", "p99 ms"]
    passes = charts["passes"].rows[0]
    assert passes[2:6] == ["0.00", "8.00", "0.00", "2.00"]  # shadow, main, overlay, other = mean - passes


def test_every_figure_is_the_median_of_rounds_with_its_interval(tmp_path):
    """sample_document's 3 rounds have p50s 10.0, 10.1, 10.2 (config 0): median 10.1, min..max at 75 %."""
    path = tmp_path / "r.json"
    path.write_text(dumps(sample_document(("base", "lighting"), rounds=3)))
    charts = {c.slug: c for c in all_charts(load_series([path]))}
    base = charts["frame-times"].rows[0]
    assert base[2:4] == ["10.10", "10.00–10.20 (75.0%)"] and base[-1] == "1.0%"
    for slug in ("fps", "frames", "relative-cost"):
        assert all(re.fullmatch(r"[\d.,]+–[\d.,]+( \(75.0%\))?", row[3]) for row in charts[slug].rows), slug
    assert "Error bars" in charts["fps"].caption


def test_one_round_files_have_no_interval_and_say_so(tmp_path):
    from test_bench_schema import sample_v1_document

    path = tmp_path / "old.json"
    path.write_text(dumps(sample_v1_document()))
    charts = {c.slug: c for c in all_charts(load_series([path]))}
    assert charts["fps"].rows[0][3] == "— (1 round)" and charts["frame-times"].rows[0][-1] == "— (1 round)"


def test_error_bars_span_the_interval():
    from tessera.report.rounds import estimate, field

    result = sample_document(("base",), rounds=6)["results"][0]
    e = estimate(result, field("frame_ms", "p50"))
    assert (e.low, e.value, e.high, e.rounds) == (10.0, pytest.approx(10.25), pytest.approx(10.5), 6)
    assert e.error() == (pytest.approx(0.25), pytest.approx(0.25)) and e.level == pytest.approx(1 - 2 / 64)
    assert estimate(None, field("fps")).error() == (0.0, 0.0)


def test_same_device_twice_gets_distinct_labels(tmp_path):
    paths = []
    for name in ("run1.json", "run2.json"):
        paths.append(tmp_path / name)
        paths[-1].write_text(dumps(sample_document()))
    labels = [s.label for s in load_series(paths)]
    assert len(set(labels)) == 2 and all("run" in label for label in labels)


def test_short_names_for_chart_axes():
    assert short_name("base") == "base"
    assert short_name("displacement+lighting+shadows+normalmap") == "D+L+S+N"


@pytest.mark.parametrize("content, words", [
    ('{"score": 1}', 'no "schema" field'),
    ("not json at all", "not valid JSON at line 1"),
    ('{"schema": "tessera.soak/1"}', "not a tessera benchmark result"),
    ('{"schema": "tessera.quality/1"}', "results: expected a non-empty list"),
])
def test_foreign_input_is_exit_2_with_one_line(tmp_path, capsys, content, words):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    out = tmp_path / "report.html"
    out.write_text("the user's earlier report")
    assert main(["report", str(bad), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and words in err and "Traceback" not in err
    assert out.read_text() == "the user's earlier report"  # nothing overwritten on failure


def test_missing_file_and_unwritable_output(two_devices, tmp_path, capsys):
    assert main(["report", str(tmp_path / "nope.json")]) == 2
    assert "nope.json: no such file" in capsys.readouterr().err
    assert main(["report", str(two_devices[0]), "-o", str(tmp_path / "no" / "such" / "r.html")]) == 2
    assert "does not exist" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["report", str(two_devices[0]), "-o", str(tmp_path / "r.html"), "--png", str(blocker)]) == 2
    assert "not a folder" in capsys.readouterr().err


def test_devices_table_and_warnings_say_how_far_to_trust_each_file(tmp_path):
    from html import unescape

    from tessera.report.html import build_html

    noisy = sample_document(rounds=5)
    noisy["warnings"] = ["base: its 5 rounds scatter by CV 11.0% (> 5%)"]
    noisy["device"]["driver"] = "llvmpipe"
    path = tmp_path / "noisy.json"
    path.write_text(dumps(noisy))
    series = load_series([path])
    html = build_html(series, all_charts(series))
    assert '<h3>Warnings</h3><ul id="warnings"><li><b>' in html and "scatter by CV 11.0% (&gt; 5%)" in html
    table = re.search(r'<table id="devices-table">(.*?)</table>', html, re.S).group(1)
    rows = (re.findall(r"<td>(.*?)</td>", row) for row in re.findall(r"<tr>(.*?)</tr>", table))
    facts = {unescape(cells[0]): unescape(cells[1]) for cells in rows if cells}
    assert facts["driver"] == "llvmpipe" and facts["rounds"] == "5" and facts["other processes' CPU"] == "1.0% of 2 CPUs"
    assert facts["file"] == "noisy.json"


def test_quality_files_without_rounds_chart_as_one_round():
    from pathlib import Path

    from tessera.report.quality import quality_chart, validate_quality_json

    path = Path(__file__).resolve().parent.parent.parent / "benchmarks" / "results" / "quality-llvmpipe-640x360.json"
    document = validate_quality_json(json.loads(path.read_text()), path)
    rows = quality_chart([("llvmpipe", document)]).rows
    assert rows and all(row[6] == "— (1 round)" for row in rows)
    assert {row[5] for row in rows} == {f"{r['frame_ms']['mean']:.1f}" for r in document["results"]}


@pytest.mark.parametrize("rounds, words", [("x", "rounds: expected a list"), ([{"frame_ms": {}}], "rounds[0].frame_ms.mean")])
def test_quality_rounds_are_checked(rounds, words):
    from pathlib import Path

    from tessera.errors import TesseraError
    from tessera.report.quality import validate_quality_json

    document = {"schema": "tessera.quality/1", "device": {}, "settings": {},
                "results": [{"lod": "seed", "psnr_db": 30.0, "ssim": 0.9, "primitives": 1, "timing": "cpu-finish",
                             "frame_ms": {"mean": 1.0, "p50": 1.0, "p95": 1.0}, "rounds": rounds}]}
    with pytest.raises(TesseraError, match=re.escape(words)):
        validate_quality_json(document, Path("q.json"))


def test_quality_only_report_counts_its_files(tmp_path, capsys):
    from pathlib import Path

    results = Path(__file__).resolve().parent.parent.parent / "benchmarks" / "results"
    out = tmp_path / "q.html"
    assert main(["report", str(results / "quality-llvmpipe-640x360.json"), str(results / "quality-llvmpipe-1280x720.json"),
                 "-o", str(out)]) == 0
    assert capsys.readouterr().out == f"wrote {out} (1 chart from 2 quality files)\n"


def test_log_axis_ticks_read_as_plain_numbers():
    from tessera.report.quality import _plain_tick

    assert [_plain_tick(v, None) for v in (10, 20, 50, 100, 1000, 0.5, 16, 30, 700)] == \
        ["10", "20", "50", "100", "1000", "0.5", "", "", ""]
