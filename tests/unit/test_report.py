"""`tessera report`: charts and tables from result files, refusals of foreign input."""

import base64
import io
import json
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
    html = out.read_text().replace("<wbr>", "")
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
    from tessera.report.html import build_html

    noisy = sample_document(rounds=5)
    noisy["warnings"] = ["base: its 5 rounds scatter by CV 11.0% (> 5%)"]
    noisy["device"]["driver"] = "llvmpipe"
    path = tmp_path / "noisy.json"
    path.write_text(dumps(noisy))
    series = load_series([path])
    html = build_html(series, all_charts(series))
    assert '<h3>Warnings</h3><ul id="warnings"><li><b>' in html and "scatter by CV 11.0% (&gt; 5%)" in html
    table = devices_table(html)
    assert table["driver"] == ["llvmpipe"] and table["rounds"] == ["5"]
    assert table["other processes' CPU"] == ["1.0% of 2 CPUs"] and table["file"] == ["noisy.json"]


def devices_table(html: str, table_id: str = "devices-table") -> dict[str, list[str]]:
    """The devices table as {row header: one cell per file}; the header row under 'device'."""
    body = re.search(rf'<table id="{table_id}" class="devices">(.*?)</table>', html, re.S).group(1)
    def unescape(cell: str) -> str:
        from html import unescape as entities

        return entities(cell.replace("<wbr>", ""))

    head = re.search(r"<thead>(.*?)</thead>", body, re.S).group(1)
    rows = {"device": [unescape(c) for c in re.findall(r"<th>(.*?)</th>", head)[1:]]}
    for name, cells in re.findall(r"<tr><th>(.*?)</th>(.*?)</tr>", re.search(r"<tbody>(.*?)</tbody>", body, re.S).group(1)):
        rows[unescape(name)] = [unescape(c) for c in re.findall(r"<td>(.*?)</td>", cells)]
    return rows


def sample_quality_document(renderer="llvmpipe (LLVM 15.0.6, 256 bits)", size=(640, 360),
                            frame_ms=(28.3, 30.1, 100.6, 333.5, 370.1)) -> dict:
    """A tessera.quality/1 document: one result per LOD setting, at the given mean frame times."""
    lods = ["parallax", "parallax:2", "screen:5", "screen:2", "seed", "fixed:4", "screen:8"]
    results = [{"lod": lod, "psnr_db": 30.0 + i, "ssim": 0.95, "primitives": 1000 * (i + 1), "timing": "cpu-finish",
                "frame_ms": {"mean": ms, "p50": ms, "p95": ms * 1.1}, "frames": 16}
               for i, (lod, ms) in enumerate(zip(lods, frame_ms))]
    device = {"vendor": "Mesa", "renderer": renderer, "gl_version": "4.5 (Core Profile) Mesa 22.3.6", "software": True,
              "cpu": "Test CPU", "os": "Linux-6.18.44-fc-v1782-x86_64-with-glibc2.36", "load_average": [1.0, 1.0, 1.0]}
    settings = {"size": list(size), "views": 8, "repeats": 2, "normals": "gs", "msaa": 4, "shadow_lod": "screen:16",
                "timing": "cpu-finish"}
    return {"schema": "tessera.quality/1", "created": "2026-01-01T00:00:00Z", "device": device,
            "settings": settings, "results": results}


def write_quality_files(folder, count=2) -> list:
    paths = []
    for index, size in enumerate([(640, 360), (1280, 720), (320, 180)][:count]):
        paths.append(folder / f"quality-{size[0]}x{size[1]}.json")
        paths[-1].write_text(json.dumps(sample_quality_document(size=size)))
    return paths


def test_two_quality_files_are_counted_as_two_result_files(tmp_path, capsys):
    """It said "(1 charts, 0 result file(s))": quality files were not counted."""
    out = tmp_path / "report.html"
    assert main(["report", *map(str, write_quality_files(tmp_path)), "-o", str(out)]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out} (1 chart from 2 quality files)"
    html = out.read_text()
    assert re.search(r'<p id="summary">1 chart from 2 quality files, generated by', html)
    table = devices_table(html)
    assert table["file"] == ["quality-640x360.json", "quality-1280x720.json"]
    assert table["kind"] == ["quality against cost"] * 2 and table["size"] == ["640x360", "1280x720"]


def test_benchmark_and_quality_files_are_counted_apart(two_devices, tmp_path, capsys):
    out = tmp_path / "report.html"
    assert main(["report", *map(str, two_devices), *map(str, write_quality_files(tmp_path, 1)), "-o", str(out)]) == 0
    sentence = f"{len(CHART_SLUGS) + 1} charts from 2 benchmark files and 1 quality file"
    assert capsys.readouterr().out.strip() == f"wrote {out} ({sentence})"
    html = out.read_text()
    assert f'<p id="summary">{sentence}, generated by' in html
    labels = devices_table(html)["device"]
    assert len(set(labels)) == 3, "one label per file, benchmark and quality alike"


def test_more_files_than_fit_across_start_another_devices_table(tmp_path):
    from tessera.report.html import DEVICE_COLUMNS, build_html

    paths = []
    for index in range(DEVICE_COLUMNS + 2):
        paths.append(tmp_path / f"run{index}.json")
        paths[-1].write_text(dumps(sample_document()))
    series = load_series(paths)
    html = build_html(series, [])
    assert len(devices_table(html)["file"]) == DEVICE_COLUMNS
    assert devices_table(html, "devices-table-2")["file"] == [f"run{i}.json" for i in range(DEVICE_COLUMNS, DEVICE_COLUMNS + 2)]


@pytest.mark.parametrize("frame_ms", [
    (28.3, 30.1, 100.6, 333.5, 1013.2),  # two decades: 50 100 200 500 1,000
    (14.2, 15.0, 15.9, 16.8, 17.5),  # within a decade: matplotlib labelled it 1.6×10¹
    (0.41, 0.43, 0.45, 0.47, 0.5),
])
def test_the_quality_charts_log_axis_has_plain_number_labels(tmp_path, frame_ms):
    from tessera.report.data import QUALITY, Series, label_series
    from tessera.report.quality import quality_figure

    series = label_series([Series("", tmp_path / "q.json", sample_quality_document(frame_ms=frame_ms), QUALITY)])
    figure, rows = quality_figure(series)
    figure.canvas.draw()
    axes = figure.axes[0]
    low, high = axes.get_xlim()
    shown = [(tick.get_loc(), tick.label1.get_text()) for tick in axes.xaxis.get_major_ticks()
             if low <= tick.get_loc() <= high and tick.label1.get_visible()]
    labels = [text for _, text in shown]
    assert len(labels) >= 3 and all(re.fullmatch(r"\d{1,3}(,\d{3})*(\.\d+)?", text) for text in labels), labels
    assert all(float(text.replace(",", "")) == pytest.approx(loc) for loc, text in shown)
    assert not any(tick.label1.get_text() for tick in axes.xaxis.get_minor_ticks()), "minor ticks unlabelled"
    assert low < min(frame_ms) and high > max(frame_ms)
    assert rows[0][4] == "1,000"  # primitives with thousands separators


def test_every_caption_sentence_reads_as_a_sentence(two_devices, tmp_path):
    """A caption said "...on the same device; — where the file has no base run."."""
    from tessera.report.data import QUALITY, Series
    from tessera.report.quality import quality_chart

    charts = all_charts(load_series(two_devices))
    charts.append(quality_chart([Series("q", tmp_path / "q.json", sample_quality_document(), QUALITY)]))
    for chart in charts:
        for sentence in re.split(r"(?<=\.)\s+", chart.caption.strip()):
            assert re.match(r"[A-Z0-9'(]|[a-z][\w-]*: ", sentence), (chart.slug, sentence)  # or a term defined


def test_quality_files_without_rounds_chart_as_one_round():
    from pathlib import Path

    from tessera.report.data import QUALITY, Series
    from tessera.report.quality import quality_chart, validate_quality_json

    path = Path(__file__).resolve().parent.parent.parent / "benchmarks" / "results" / "quality-llvmpipe-640x360.json"
    document = validate_quality_json(json.loads(path.read_text()), path)
    rows = quality_chart([Series("llvmpipe", path, document, QUALITY)]).rows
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

