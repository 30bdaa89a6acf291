"""The tessera.bench/2 document: the validator accepts what we write and refuses the rest, and
version 1 files (one round, before --repeat) still load, seen as one-round version 2 documents."""

import copy
import csv
import io
import json

import pytest

from tessera.bench import schema
from tessera.errors import TesseraError
from tessera.gl import timing


def _run_figures(i: int, p50: float, frames: int = 100) -> dict:
    """The figures of a result (or of one round) of configuration number i."""
    frame_ms = {"mean": 10.0 + i, "std": 1.0, "min": 8.0, "max": 20.0 + i, "p50": p50, "p95": 14.0 + i, "p99": 18.0 + i}
    return {"frames": frames, "duration_s": frames * (10.0 + i) / 1000.0, "fps": 100.0 / (1.0 + 0.1 * i),
            "low1_fps": 50.0, "frame_ms": frame_ms, "passes_ms": {"shadow": 0.0, "main": 8.0 + i, "overlay": 0.0},
            "primitives": 1000 * (i + 1), "host_ms": 0.5, "host_share": 0.05}


def sample_document(configs=("base", "lighting"), renderer="llvmpipe (LLVM 15.0.6, 256 bits)", rounds=3,
                    p50_scale=1.0) -> dict:
    """A version 2 document: round j of configuration i has a p50 of (10 + i + 0.1 j) x p50_scale."""
    from tessera.bench.stability import across_rounds

    results = []
    for i, name in enumerate(configs):
        round_list = [{"round": j, "position": (i - j) % len(configs), **_run_figures(i, (10.0 + i + 0.1 * j) * p50_scale),
                       "relative_cost": 1.0 + 0.1 * i, "gl_debug": {"errors": 0, "warnings": 0}} for j in range(rounds)]
        for r in round_list:
            r["frame_ms"]["max"] = max(r["frame_ms"]["max"], r["frame_ms"]["p99"], r["frame_ms"]["p50"])
            r["frame_ms"]["p95"] = max(r["frame_ms"]["p95"], r["frame_ms"]["p50"])
            r["frame_ms"]["p99"] = max(r["frame_ms"]["p99"], r["frame_ms"]["p95"])
        pooled = _run_figures(i, round_list[len(round_list) // 2]["frame_ms"]["p50"], frames=100 * rounds)
        pooled["frame_ms"] = dict(round_list[len(round_list) // 2]["frame_ms"])
        results.append({"config": name, "techniques": [] if name == "base" else name.split("+"), **pooled,
                        "primitives_by_pass": {"main": 1000 * (i + 1)}, "timing": "cpu-finish",
                        "relative_cost": 1.0 + 0.1 * i, "gl_debug": {"errors": 0, "warnings": 0},
                        "rounds": round_list, "across_rounds": across_rounds([r["frame_ms"]["p50"] for r in round_list])})
    device = {"vendor": "Mesa", "renderer": renderer, "gl_version": "4.5 (Core Profile) Mesa 22.3.6",
              "software": True, "cpu": "Test CPU", "cpu_count": 2, "os": "Linux", "python": "3.11.2",
              "packages": {"moderngl": "5.13.0"}, "load_average": [0.1, 0.2, 0.3],
              "busy": {"wall_s": 10.0, "cpus": 2, "own_cpu_s": 12.0, "other_cpu_s": 0.2, "other_cpu_share": 0.01,
                       "steal_s": 0.0, "load_average_start": [0.1, 0.2, 0.3], "load_average_end": [0.9, 0.4, 0.3]}}
    settings = {"size": [160, 90], "duration_s": None, "frames": 100, "warmup_s": 0.0, "vsync": False,
                "lod": "screen", "msaa": 0, "timing": "cpu-finish", "window": False, "orbit": "wall-clock",
                "repeat": rounds, "round_order": "rotated"}
    return schema.build_document(tessera_version="0.1.0", created="2026-01-01T00:00:00Z", device=device,
                                 settings=settings, results=results, gl_debug={"errors": 0, "warnings": 0})


def sample_v1_document(configs=("base", "lighting"), renderer="llvmpipe (LLVM 15.0.6, 256 bits)") -> dict:
    """What tessera wrote before --repeat: no rounds, no busy figures, no warnings."""
    document = sample_document(configs, renderer, rounds=1)
    document["schema"] = schema.SCHEMA_V1
    del document["warnings"], document["device"]["busy"]
    for key in ("repeat", "round_order"):
        del document["settings"][key]
    for result in document["results"]:
        del result["rounds"], result["across_rounds"]
    return document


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
    (lambda d: d.update(schema="tessera.bench/3"), "not one this tessera reads"),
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
    (lambda d: d["settings"].pop("repeat"), "settings.repeat is missing"),
    (lambda d: d["settings"].update(repeat=0), "settings.repeat must be at least 1"),
    (lambda d: d["results"][0]["rounds"].pop(), "rounds has 2 entries, settings.repeat says 3"),
    (lambda d: d["results"][0]["rounds"][1]["frame_ms"].pop("p50"), "results[0].rounds[1].frame_ms.p50 is missing"),
    (lambda d: d["results"][0]["rounds"][1].update(fps=0.0), "rounds[1].frames, duration_s and fps must be positive"),
    (lambda d: d["results"][1]["across_rounds"].update(ci_low_ms=99.0), "ci_low_ms <= median_ms <= ci_high_ms"),
    (lambda d: d["results"][1]["across_rounds"].update(ci_high_ms=None), "ci_low_ms <= median_ms"),
    (lambda d: d["results"][1]["across_rounds"].update(cv="low"), "across_rounds.cv has the wrong type"),
    (lambda d: d["device"].pop("busy"), "device.busy is missing"),
    (lambda d: d["device"]["busy"].update(other_cpu_share=float("inf")), "device.busy.other_cpu_share is not a finite"),
    (lambda d: d.update(warnings=[1]), "warnings must be a list of lines"),
])
def test_invalid_documents_are_refused_naming_the_field(change, words):
    with pytest.raises(TesseraError) as caught:
        schema.validate_bench_json(_broken(change), "r.json")
    message = caught.value.one_line()
    assert message.startswith("r.json: not a valid tessera.bench/2 result: ")
    assert words in message


def test_version_1_files_load_as_one_round_version_2_documents(tmp_path):
    path = tmp_path / "old.json"
    path.write_text(schema.dumps(sample_v1_document()))
    document = schema.load_bench_json(path)
    assert document["schema"] == schema.SCHEMA_V1 and document["settings"]["repeat"] == 1 and document["warnings"] == []
    for result in document["results"]:
        (only,) = result["rounds"]
        assert only["frame_ms"] == result["frame_ms"] and only["fps"] == result["fps"] and only["round"] == 0
        assert result["across_rounds"]["median_ms"] == result["frame_ms"]["p50"]
        assert result["across_rounds"]["ci_low_ms"] is None and result["across_rounds"]["cv"] is None
    assert "rounds" not in json.loads(path.read_text())["results"][0]  # the file is left as it was


def test_broken_version_1_files_are_named_as_version_1():
    document = sample_v1_document()
    document["results"][0].pop("fps")
    with pytest.raises(TesseraError, match=r"not a valid tessera.bench/1 result: results\[0\].fps is missing"):
        schema.validate_bench_json(document, "old.json")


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
    across = result["across_rounds"]
    assert int(row["rounds"]) == 3 and float(row["median_ms"]) == pytest.approx(across["median_ms"])
    assert float(row["ci_low_ms"]) == pytest.approx(across["ci_low_ms"]) and float(row["cv"]) == pytest.approx(across["cv"])


def test_validation_does_not_modify_the_document():
    document = sample_document()
    before = copy.deepcopy(document)
    schema.validate_bench_json(document)
    assert document == before
