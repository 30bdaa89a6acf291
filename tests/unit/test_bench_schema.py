"""The tessera.bench/1 document: the validator accepts what we write and refuses the rest."""

import copy
import csv
import io
import json

import pytest

from tessera.bench import schema
from tessera.errors import TesseraError
from tessera.gl import timing


def sample_document(configs=("base", "lighting"), renderer="llvmpipe (LLVM 15.0.6, 256 bits)") -> dict:
    results = []
    for i, name in enumerate(configs):
        frame_ms = {"mean": 10.0 + i, "std": 1.0, "min": 8.0, "max": 20.0 + i, "p50": 10.0, "p95": 14.0, "p99": 18.0}
        results.append({"config": name, "techniques": [] if name == "base" else name.split("+"), "frames": 100,
                        "duration_s": 1.0 + 0.1 * i, "fps": 100.0 / (1.0 + 0.1 * i), "low1_fps": 50.0,
                        "frame_ms": frame_ms, "passes_ms": {"shadow": 0.0, "main": 8.0 + i, "overlay": 0.0},
                        "primitives": 1000 * (i + 1), "primitives_by_pass": {"main": 1000 * (i + 1)},
                        "timing": "cpu-finish", "relative_cost": 1.0 + 0.1 * i, "host_ms": 0.5, "host_share": 0.05,
                        "gl_debug": {"errors": 0, "warnings": 0}})
    device = {"vendor": "Mesa", "renderer": renderer, "gl_version": "4.5 (Core Profile) Mesa 22.3.6",
              "software": True, "cpu": "Test CPU", "os": "Linux", "python": "3.11.2", "packages": {"moderngl": "5.13.0"}}
    settings = {"size": [160, 90], "duration_s": None, "frames": 100, "warmup_s": 0.0, "vsync": False,
                "lod": "screen", "msaa": 0, "timing": "cpu-finish", "window": False, "orbit": "wall-clock"}
    return schema.build_document(tessera_version="0.1.0", created="2026-01-01T00:00:00Z", device=device,
                                 settings=settings, results=results, gl_debug={"errors": 0, "warnings": 0})


def test_sample_document_is_valid_and_round_trips(tmp_path):
    document = sample_document()
    assert schema.validate_bench_json(document) is document
    path = tmp_path / "r.json"
    path.write_text(schema.dumps(document))
    assert schema.load_bench_json(path) == document


def test_timing_method_names_agree_with_the_timers():
    assert schema.TIMING_METHODS == timing.TIMING_METHODS
    assert {timing.CpuFinishTimer.method, timing.GpuTimerRing.method} == set(schema.TIMING_METHODS)


def _broken(change):
    document = sample_document()
    change(document)
    return document


@pytest.mark.parametrize("change, words", [
    (lambda d: d.pop("schema"), 'no "schema" field'),
    (lambda d: d.update(schema="tessera.bench/2"), "not the one this tessera reads"),
    (lambda d: d.update(schema="other.tool/1"), "not a tessera benchmark result"),
    (lambda d: d["device"].pop("renderer"), "device.renderer is missing"),
    (lambda d: d["settings"].update(size=[640]), "settings.size"),
    (lambda d: d["settings"].update(timing="stopwatch"), "settings.timing"),
    (lambda d: d.update(results=[]), "results is empty"),
    (lambda d: d["results"][1].pop("low1_fps"), "results[1].low1_fps is missing"),
    (lambda d: d["results"][0]["frame_ms"].pop("p99"), "results[0].frame_ms.p99 is missing"),
    (lambda d: d["results"][0]["frame_ms"].update(p95=99.0), "min <= p50 <= p95"),
    (lambda d: d["results"][0]["passes_ms"].pop("shadow"), "passes_ms.shadow is missing"),
    (lambda d: d["results"][0].update(frames=True), "results[0].frames has the wrong type"),
    (lambda d: d["results"][0].update(fps="fast"), "results[0].fps has the wrong type"),
    (lambda d: d["results"][0].update(fps=float("nan")), "not a finite number"),
    (lambda d: d["results"][0].update(frames=0), "frames must be at least 1"),
    (lambda d: d["results"][1].update(config="base"), "appears twice"),
    (lambda d: d["results"].append(3), "results[2] must be an object"),
])
def test_invalid_documents_are_refused_naming_the_field(change, words):
    with pytest.raises(TesseraError) as caught:
        schema.validate_bench_json(_broken(change), "r.json")
    message = caught.value.one_line()
    assert message.startswith("r.json: not a valid tessera.bench/1 result: ")
    assert words in message


def test_foreign_and_broken_files_are_one_line_errors(tmp_path):
    cases = {"list.json": "[1, 2]", "trunc.json": schema.dumps(sample_document())[:200],
             "nan.json": '{"schema": NaN}', "glmark.json": json.dumps({"score": 42})}
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "binary.json").write_bytes(b"\xff\xfe\x00garbage")
    for name in [*cases, "binary.json", "missing.json"]:
        with pytest.raises(TesseraError) as caught:
            schema.load_bench_json(tmp_path / name)
        assert str(tmp_path / name) in caught.value.one_line()


def test_dumps_refuses_non_finite_numbers():
    document = sample_document()
    document["results"][0]["fps"] = float("inf")
    with pytest.raises(ValueError):
        schema.dumps(document)


def test_csv_has_one_row_per_configuration_with_the_json_numbers():
    document = sample_document(("base", "lighting", "displacement+lighting"))
    document["results"][0]["relative_cost"] = None
    lines = list(csv.reader(io.StringIO(schema.to_csv(document))))
    assert lines[0] == list(schema.CSV_COLUMNS)
    assert len(lines) == 4
    row = dict(zip(schema.CSV_COLUMNS, lines[3]))
    assert row["device"] == document["device"]["renderer"]  # quoted: the name holds a comma
    result = document["results"][2]
    assert row["config"] == "displacement+lighting" and row["techniques"] == "displacement lighting"
    assert float(row["fps"]) == pytest.approx(result["fps"], rel=1e-5)
    assert float(row["frame_ms_p99"]) == result["frame_ms"]["p99"]
    assert dict(zip(schema.CSV_COLUMNS, lines[1]))["relative_cost"] == ""


def test_validation_does_not_modify_the_document():
    document = sample_document()
    before = copy.deepcopy(document)
    schema.validate_bench_json(document)
    assert document == before
